// Which components of the plant state CVODE integrates in each actuation mode.
//
// In acceleration mode the joint acceleration is the (held) input, so over a step of the
// communication grid the joints are known in closed form from the step start:
//   q(t_k + s) = q_k + qd_k s + qdd s^2 / 2,   qd(t_k + s) = qd_k + qdd s.
// CVODE then integrates only the base pose and the momentum (13 components); the joints are
// exact and do not take part in its error control. In torque and servo modes it integrates all.
#pragma once

#include "plant_state.hpp"

namespace ff::plant {

inline int integratedSize(int actuation, int n) {
  if (actuation == kAcceleration) return 7 + 6;
  return actuation == kServo ? ix::sizeServo(n) : ix::sizeNoServo(n);
}

/// z <- the integrated components of the full state x.
inline void packState(int actuation, int n, const double* x, double* z) {
  if (actuation != kAcceleration) {
    for (int i = 0; i < integratedSize(actuation, n); ++i) z[i] = x[i];
    return;
  }
  for (int i = 0; i < 7; ++i) z[i] = x[ix::kBasePos + i];  // base position and quaternion
  for (int i = 0; i < 6; ++i) z[7 + i] = x[ix::momentum(n) + i];
}

/// x <- the full state at s after the step start xStart: the integrated components from z and,
/// in acceleration mode, the joints in closed form with the held qdd.
inline void unpackState(int actuation, int n, const double* z, const double* xStart,
                        const double* qdd, double s, double* x) {
  if (actuation != kAcceleration) {
    for (int i = 0; i < integratedSize(actuation, n); ++i) x[i] = z[i];
    return;
  }
  for (int i = 0; i < 7; ++i) x[ix::kBasePos + i] = z[i];
  for (int i = 0; i < 6; ++i) x[ix::momentum(n) + i] = z[7 + i];
  for (int i = 0; i < n; ++i) {
    const double q = xStart[ix::kJointPos + i], qd = xStart[ix::jointVel(n) + i];
    x[ix::kJointPos + i] = q + s * (qd + 0.5 * s * qdd[i]);
    x[ix::jointVel(n) + i] = qd + s * qdd[i];
  }
}

}  // namespace ff::plant
