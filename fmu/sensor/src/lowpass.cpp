#include "lowpass.hpp"

#include <Eigen/Core>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

namespace ff::sensor {

Lowpass discretize(int order, double cutoffHz, double h) {
  Lowpass f;
  f.order = order;
  if (order == 0) return f;
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double w = kTwoPi * cutoffHz;
  if (order == 1) {
    // x' = w (u - x): Phi = e^{-w h}, Gam = 1 - e^{-w h} (expm1 keeps it exact for w h << 1).
    f.phi[0][0] = std::exp(-w * h);
    f.gam[0] = -std::expm1(-w * h);
    f.phi[1][1] = 0.0;
    return f;
  }
  // x = (y, y'/w): x1' = w x2, x2' = w (u - x1) - 2 zeta w x2. Scaling y' by 1/w balances
  // the matrix (norm ~ w h instead of w^2 h), which keeps the exponential's rounding at a few
  // ulps.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -1.0;
  M(1, 1) = -2.0 * kZeta;
  M(1, 2) = 1.0;
  const Eigen::Matrix3d E = (M * (w * h)).exp();  // Pade with scaling and squaring
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) f.phi[i][j] = E(i, j);
    f.gam[i] = E(i, 2);
  }
  return f;
}

}  // namespace ff::sensor
