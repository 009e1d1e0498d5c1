# dist/trajectory.fmu: the desired end-effector trajectory (DESIGN §5, §7). Eigen only.
freefloat_add_fmu(NAME trajectory
  SOURCES src/trajectory_model.cpp src/trajectory_description.cpp src/trajectory_checks.cpp
          src/shapes.cpp src/approach.cpp
  LIBS FreeFloat::robot_fmi Eigen3::Eigen
  DOCS README.md)
