add_subdirectory(dynamics)
add_subdirectory(plant)
add_subdirectory(models)
