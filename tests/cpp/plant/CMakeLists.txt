# Unit tests of the plant's equations, CVODE wrapper and parameter checks.
add_executable(test_plant
  test_cvode_integrator.cpp
  test_plant_dynamics.cpp
  test_plant_checks.cpp
  test_integrated_state.cpp)
target_link_libraries(test_plant PRIVATE freefloat_plant_core GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_plant)
