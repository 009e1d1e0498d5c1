// The approach to a moving handle (DESIGN §17), no FMI: a reference that leaves the start pose
// and closes on the handle at a bounded relative speed, matching the handle's velocity as it
// arrives (rendezvous).
//
//   v_d = σ(t) (v_h + sat(λ e_p, v_max)),   e_p = p_h − p_d
//   ω_d = σ(t) (ω_h + sat(λ e_o, ω_max)),   e_o = rotation vector of Q_h Q_d⁻¹ (world)
//
// sat(x, m) = x min(1, m / |x|); σ is the quintic time law of DESIGN §7 over `ramp` seconds,
// so that the reference leaves the start pose at rest. Near the handle the closing term decays
// as exp(−λ t): the reference meets the handle with the handle's velocity.
#pragma once

#include "shapes.hpp"

namespace ff::traj {

/// The handle's pose and twist (world: velocity of its origin, angular velocity) and their
/// rates of change (the backward difference of the last two communication points; zero at
/// the first).
struct Handle {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 v = Vec3::Zero(), w = Vec3::Zero();
  Vec3 a = Vec3::Zero(), dw = Vec3::Zero();
};

struct Approach {
  double gain = 0.5;   ///< λ, 1/s
  double vMax = 0.05;  ///< m/s, bound of the closing speed
  double wMax = 0.05;  ///< rad/s, bound of the closing angular speed
  double ramp = 2.0;   ///< s
};

/// The reference at time t (from the start of the approach) for the reference pose (pd, qd)
/// reached so far: pose, twist and acceleration (the closing term's rate in the unsaturated
/// regime, zero in the saturated one where only its direction turns, to first order).
Sample approach(const Approach& c, const Handle& h, const Vec3& pd, const Quat& qd, double t);

/// The pose error of the reference from the handle: distance (m) and angle (rad).
struct PoseError {
  double r = 0.0, angle = 0.0;
};
PoseError poseError(const Handle& h, const Vec3& pd, const Quat& qd);

/// The reference pose after a step of dt with the twist of `s` held (the exponential map).
void advance(const Sample& s, double dt, Vec3& pd, Quat& qd);

/// The detumble after the capture: from the pose (p, q) and twist (v, w) of the reference at
/// the capture, the twist brought to rest on the quintic law over `duration` with its direction
/// held, v_d = v (1 − σ), ω_d = ω (1 − σ); the pose is their integral in closed form (the
/// angular velocity keeps its axis, so the attitude turns about it: q_d = exp(ω G) q). The
/// peak acceleration is 1.875 |v| / duration (σ̇ peaks at 1.875 / duration).
struct Detumble {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 v = Vec3::Zero(), w = Vec3::Zero();
  double duration = 0.0;  ///< s; 0: at rest already
};
/// The shortest duration that keeps the linear acceleration within aMax (m/s2) and the angular
/// one within alphaMax (rad/s2).
double detumbleDuration(const Vec3& v, const Vec3& w, double aMax, double alphaMax);
/// The reference at time t from the capture (constant at the rest pose from `duration` on).
Sample detumble(const Detumble& c, double t);

}  // namespace ff::traj
