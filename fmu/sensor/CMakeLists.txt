# dist/sensor.fmu: measured F/T wrench, twist and acceleration from the plant's true ones
# (DESIGN §5, §11). The filters are a static library of their own so that the C++ tests
# exercise them without the FMI layer; the order-2 filter uses Eigen's MatrixFunctions module.
add_library(freefloat_sensor_core STATIC src/lowpass.cpp)
set_target_properties(freefloat_sensor_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(freefloat_sensor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(freefloat_sensor_core PUBLIC Eigen3::Eigen)

freefloat_add_fmu(NAME sensor
  SOURCES src/sensor_model.cpp src/sensor_description.cpp src/sensor_checks.cpp
  LIBS freefloat_sensor_core FreeFloat::robot_fmi
  DOCS README.md)
