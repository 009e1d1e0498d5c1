# The dynamics core: an Eigen-only static library (PIC, so that it links into the FMU shared
# objects). No FMI in here.
add_library(freefloat_dynamics STATIC
  src/spatial.cpp
  src/inertia.cpp
  src/model.cpp
  src/data.cpp
  src/kinematics.cpp
  src/crba.cpp
  src/coriolis.cpp
  src/rnea.cpp
  src/jacobian.cpp
  src/forward_dynamics.cpp
  src/momentum.cpp
  src/inverted_chain.cpp)
add_library(FreeFloat::dynamics ALIAS freefloat_dynamics)
set_target_properties(freefloat_dynamics PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(freefloat_dynamics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(freefloat_dynamics PUBLIC Eigen3::Eigen)
target_compile_features(freefloat_dynamics PUBLIC cxx_std_17)
