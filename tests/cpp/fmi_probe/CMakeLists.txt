# The FMI layer's test FMU (DIST OFF: <build>/fmus/fmi_probe.fmu) and the layer's C++ tests.
# They link FreeFloat::fmi alone: the layer needs nothing robot-specific.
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

add_executable(test_parameter_file test_parameter_file.cpp)
target_link_libraries(test_parameter_file PRIVATE freefloat_fmi_generator FreeFloat::fmi
                      GTest::gtest_main)
gtest_discover_tests(test_parameter_file)
