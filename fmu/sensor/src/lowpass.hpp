// Low-pass filters of the sensor FMU, discretized exactly for a step with the input held (zero-
// order hold): x(t + h) = Phi x(t) + Gam u, Phi = e^{A h}, Gam = int_0^h e^{A t} dt B, both read
// from the exponential of the augmented matrix h [[A, B], [0, 0]]. Not Euler: the response at
// the step points is the continuous filter's, for any cutoff and step.
#pragma once

namespace ff::sensor {

/// One filter discretized for one step h. State x = (y, ydot / w); y = x[0] is the output.
///   order 0: no filter (y = u);
///   order 1: Y/U = w / (s + w), w = 2 pi cutoff;
///   order 2: Y/U = w^2 / (s^2 + 2 zeta w s + w^2), zeta = 1/sqrt(2) (Butterworth).
/// Both have unit DC gain, so a constant input passes unchanged in steady state.
struct Lowpass {
  int order = 0;
  // Named, so that no padding byte sits in the FMU state: a Lowpass built on the stack and
  // copied into the state would carry indeterminate padding into the serialized state and
  // its checksum.
  int reserved = 0;
  double phi[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
  double gam[2] = {0.0, 0.0};
};

/// Butterworth damping of the order-2 filter.
constexpr double kZeta = 0.70710678118654752440;

/// The filter of `order` (0, 1, 2) with `cutoffHz` (> 0 unless order 0) for the step h (> 0).
Lowpass discretize(int order, double cutoffHz, double h);

/// One held step of one channel: x <- Phi x + Gam u.
inline void advance(const Lowpass& f, double u, double* x) {
  if (f.order == 0) return;
  const double y = f.phi[0][0] * x[0] + f.phi[0][1] * x[1] + f.gam[0] * u;
  const double yd = f.phi[1][0] * x[0] + f.phi[1][1] * x[1] + f.gam[1] * u;
  x[0] = y;
  x[1] = yd;
}

/// The state in steady state at the constant input u: (u, 0).
inline void settle(double u, double* x) {
  x[0] = u;
  x[1] = 0.0;
}

}  // namespace ff::sensor
