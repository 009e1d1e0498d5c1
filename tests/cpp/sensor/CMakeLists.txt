# Unit tests of the sensor's filters and noise generator.
add_executable(test_sensor test_gaussian_rng.cpp test_lowpass.cpp)
target_link_libraries(test_sensor PRIVATE freefloat_sensor_core GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_sensor)
