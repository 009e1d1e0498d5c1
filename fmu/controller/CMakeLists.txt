# The two controller FMUs (DESIGN §5-6): dist/controller.fmu (eq. 14) and dist/controller_gj.fmu
# (generalized-Jacobian baseline). Both share the task error, the pseudo-inverse and the port
# table, so their port sets are identical by construction.

# Law pieces without FMI: unit-tested directly (tests/cpp/controller).
add_library(freefloat_controller_law STATIC src/task_error.cpp src/pseudo_inverse.cpp)
target_include_directories(freefloat_controller_law PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(freefloat_controller_law PUBLIC Eigen3::Eigen)
set_target_properties(freefloat_controller_law PROPERTIES
  POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

freefloat_add_fmu(NAME controller
  SOURCES src/controller_model.cpp src/controller_description.cpp src/controller_checks.cpp
          src/controller_state.cpp
  LIBS freefloat_controller_law FreeFloat::robot_fmi
  DOCS README.md
  JOINTS 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24)
freefloat_add_fmu(NAME controller_gj
  SOURCES src/controller_gj_model.cpp src/controller_gj_description.cpp
          src/controller_description.cpp src/controller_checks.cpp src/controller_state.cpp
  LIBS freefloat_controller_law FreeFloat::robot_fmi
  DOCS README.md
  JOINTS 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24)
