# The robot-specific FMI helpers (fmu/robot_fmi): the shared robot parameter block.
include(GoogleTest)
add_executable(test_robot_parameters test_robot_parameters.cpp)
target_link_libraries(test_robot_parameters PRIVATE FreeFloat::robot_fmi GTest::gtest_main)
# table.hpp (validation of a table) is the layer's internal header
target_include_directories(test_robot_parameters PRIVATE ${PROJECT_SOURCE_DIR}/fmu/common/src)
gtest_discover_tests(test_robot_parameters)
