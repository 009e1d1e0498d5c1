// Per-component units of arrays that Declarer::real declares with one unit: a 6-vector of
// (linear, angular) parts, and the 10 inertia parameters pi of a body (DESIGN §3 order).
#pragma once

#include <array>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// The 6 scalars from value reference `first` on: `lin` for the first 3, `ang` for the last 3.
template <class State>
void splitUnits(Declarer<State>& d, unsigned first, const char* lin, const char* ang) {
  auto& vars = d.description().variables;
  for (unsigned i = 0; i < 6; ++i) vars[first + i].unit = i < 3 ? lin : ang;
}

/// The 10 scalars from value reference `first` on, as pi = (m, h_x, h_y, h_z, I_xx, I_yy, I_zz,
/// I_xy, I_yz, I_xz): kg, kg.m (first moments), kg.m2 (inertias).
template <class State>
void piUnits(Declarer<State>& d, unsigned first) {
  static constexpr std::array<const char*, 10> kUnits{"kg",    "kg.m",  "kg.m",  "kg.m",  "kg.m2",
                                                      "kg.m2", "kg.m2", "kg.m2", "kg.m2", "kg.m2"};
  auto& vars = d.description().variables;
  for (unsigned i = 0; i < 10; ++i) vars[first + i].unit = kUnits[i];
}

}  // namespace ff::fmi
