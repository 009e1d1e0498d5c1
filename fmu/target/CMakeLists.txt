# dist/target.fmu: the target spacecraft, a torque-free rigid body with a handle (DESIGN §17).
# The rigid body is a static library of its own so that the C++ tests exercise it without the
# FMI layer; its attitude is stepped with ARKODE's Verner 8(5)6 Butcher table.
add_library(freefloat_target_core STATIC src/rigid_body.cpp)
set_target_properties(freefloat_target_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(freefloat_target_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(freefloat_target_core PUBLIC freefloat_dynamics FreeFloat::cvode)

freefloat_add_fmu(NAME target
  SOURCES src/target_model.cpp src/target_description.cpp src/target_checks.cpp
  LIBS freefloat_target_core FreeFloat::robot_fmi
  DOCS README.md)
