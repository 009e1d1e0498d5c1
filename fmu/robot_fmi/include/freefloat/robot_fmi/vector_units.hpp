// Per-element units of the robot's vectors, for Declared::units() at declaration: a 6-vector
// of (linear, angular) parts, and the 10 inertia parameters pi of a body (DESIGN §3 order).
#pragma once

#include <string>
#include <vector>

namespace ff::fmi {

/// Units of a (linear, angular) 6-vector: `lin` for elements 1..3, `ang` for 4..6.
inline std::vector<std::string> linearAngular(const std::string& lin, const std::string& ang) {
  return {lin, lin, lin, ang, ang, ang};
}

/// Units of pi = (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz): kg, kg.m (first
/// moments), kg.m2 (inertias).
inline std::vector<std::string> piUnits() {
  return {"kg", "kg.m", "kg.m", "kg.m", "kg.m2", "kg.m2", "kg.m2", "kg.m2", "kg.m2", "kg.m2"};
}

}  // namespace ff::fmi
