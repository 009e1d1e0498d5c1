add_subdirectory(dynamics)
add_subdirectory(plant)
add_subdirectory(robot_fmi)
add_subdirectory(sensor)
