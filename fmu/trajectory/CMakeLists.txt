# dist/trajectory.fmu: the desired end-effector trajectory (DESIGN §5, §7). Eigen only.
if(NOT COMMAND freefloat_add_fmu)
  message(STATUS "FreeFloat: trajectory FMU skipped (the FMI layer's freefloat_add_fmu is absent)")
  return()
endif()
freefloat_add_fmu(NAME trajectory
  SOURCES src/trajectory_model.cpp src/shapes.cpp src/checks.cpp
  LIBS Eigen3::Eigen)
