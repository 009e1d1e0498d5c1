# dist/adaptation.fmu: the target-parameter update laws (DESIGN §5, §6). The composite law uses
# Eigen's unsupported MatrixFunctions module (part of the Debian Eigen package).
freefloat_add_fmu(NAME adaptation
  SOURCES src/adaptation_model.cpp src/adaptation_description.cpp src/adaptation_checks.cpp
          src/laws.cpp
  LIBS FreeFloat::robot_fmi Eigen3::Eigen
  DOCS README.md)
