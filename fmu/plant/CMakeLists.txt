# dist/plant.fmu: the free-floating robot with its grasped target, integrated by CVODE
# (DESIGN §2, §4, §5). The equations and the solver wrapper are a static library of their own
# so that the C++ tests exercise them without the FMI layer.
add_library(freefloat_plant_core STATIC
  src/plant_dynamics.cpp
  src/cvode_integrator.cpp
  src/erk_integrator.cpp
  src/plant_checks.cpp
  src/capture.cpp)
set_target_properties(freefloat_plant_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(freefloat_plant_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(freefloat_plant_core PUBLIC freefloat_dynamics FreeFloat::fmi FreeFloat::cvode
                      FreeFloat::robot_fmi)

freefloat_add_fmu(NAME plant
  SOURCES src/plant_model.cpp src/plant_description.cpp src/plant_me.cpp src/plant_capture.cpp
  LIBS freefloat_plant_core FreeFloat::robot_fmi
  DOCS README.md
  JOINTS 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24)
# dist/me/plant.fmu: the same model as FMI 2.0 Model Exchange (DESIGN §19, src/plant_me.cpp).
freefloat_add_me_fmu(NAME plant LIBS freefloat_plant_core FreeFloat::robot_fmi DOCS README.md)
