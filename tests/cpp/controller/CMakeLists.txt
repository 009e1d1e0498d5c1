# Unit tests of the controllers' law pieces without FMI (fmu/controller: task error,
# pseudo-inverse).
include(GoogleTest)
add_executable(test_controller_law test_task_error.cpp test_pseudo_inverse.cpp)
target_link_libraries(test_controller_law PRIVATE freefloat_controller_law GTest::gtest_main)
gtest_discover_tests(test_controller_law)
