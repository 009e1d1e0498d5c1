# The FMI layer's test FMU (DIST OFF: <build>/fmus/fmi_probe.fmu) and the layer's C++ tests.
# Added from fmu/common/CMakeLists.txt; the guard makes a second add_subdirectory harmless.
if(TARGET fmu_fmi_probe)
  return()
endif()

freefloat_add_fmu(NAME fmi_probe SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/probe.cpp DIST OFF)

include(GoogleTest)
add_executable(test_fmi_table test_fmi_table.cpp)
target_link_libraries(test_fmi_table PRIVATE freefloat_fmi_generator FreeFloat::fmi
                      GTest::gtest_main)
gtest_discover_tests(test_fmi_table)

# The shared robot parameter block needs the dynamics library (RobotParams' constructor).
if(TARGET freefloat_dynamics)
  add_executable(test_robot_parameters test_robot_parameters.cpp)
  target_link_libraries(test_robot_parameters PRIVATE FreeFloat::fmi freefloat_dynamics
                        GTest::gtest_main)
  target_include_directories(test_robot_parameters PRIVATE ${PROJECT_SOURCE_DIR}/fmu/common/src)
  gtest_discover_tests(test_robot_parameters)
endif()
