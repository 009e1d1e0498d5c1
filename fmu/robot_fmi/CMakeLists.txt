# FMI helpers that know the FreeFloat robot (header-only), between the generic FMI layer
# (fmu/common, which depends on nothing robot-specific) and the FMUs:
#   robot_parameters.hpp  the robot.* and target.* parameter blocks of plant and controllers,
#                         declared from the dynamics core's RobotParams / TargetParams;
#   vector_units.hpp      units of the (linear, angular) 6-vectors and of the inertia
#                         parameters pi (DESIGN §3).
add_library(freefloat_robot_fmi INTERFACE)
add_library(FreeFloat::robot_fmi ALIAS freefloat_robot_fmi)
target_include_directories(freefloat_robot_fmi INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(freefloat_robot_fmi INTERFACE FreeFloat::fmi FreeFloat::dynamics)
