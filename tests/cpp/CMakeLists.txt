add_subdirectory(dynamics)
add_subdirectory(plant)
add_subdirectory(models)
add_subdirectory(sensor)
