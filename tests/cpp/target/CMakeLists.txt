# Unit tests of the target's rigid body (fmu/target/src/rigid_body.*).
add_executable(test_target test_rigid_body.cpp)
target_link_libraries(test_target PRIVATE freefloat_target_core GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_target)
