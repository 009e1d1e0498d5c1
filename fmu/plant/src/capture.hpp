// The capture's mechanics (DESIGN §17), no FMI: how far the handle is from the end-effector,
// the impulsive weld of the two and the target lumped into the end-effector afterwards.
#pragma once

#include <Eigen/Core>
#include <freefloat/dynamics/api.hpp>

#include "plant_state.hpp"

namespace ff::plant {

/// How far the handle frame is from the end-effector frame: distance of the origins (m), angle
/// of the relative rotation (rad), differences of the origins' velocities (m/s) and of the
/// angular velocities (rad/s).
struct GraspError {
  double r = 0.0, angle = 0.0, v = 0.0, w = 0.0;
};
/// oMee, nu: the end-effector's placement and body twist; oMh, vh, wh: the handle's placement,
/// origin velocity and angular velocity (world).
GraspError graspError(const ff::dyn::SE3& oMee, const ff::dyn::Vec6& nu, const ff::dyn::SE3& oMh,
                      const ff::dyn::Vec3& vh, const ff::dyn::Vec3& wh);

/// The post-impact velocities of a perfectly inelastic weld and its impulse: the constrained
/// impulse equations
///   [M  Gᵀ] [V⁺]   [M V⁻]
///   [G  0 ] [Λ ] = [0   ],   M = diag(Mc, Mt),  V = (v_c, v_t),  G = [J, −Ad(eeMh)]
/// over the chaser's 6 + n velocities v_c (mass matrix Mc, end-effector body Jacobian J) and the
/// target's body twist v_t at the handle (spatial inertia Mt there). G V = 0 says the two frames
/// move as one. Λ is the impulse the end-effector gives the target, end-effector axes.
struct Weld {
  Eigen::VectorXd vc;  ///< chaser velocities after (v_b, qd)
  ff::dyn::Vec6 vt;    ///< target body twist at the handle after
  ff::dyn::Vec6 impulse;
};
Weld weld(const ff::dyn::MatX& Mc, const ff::dyn::Mat6X& J, const ff::dyn::VecX& vc,
          const ff::dyn::Mat6& Mt, const ff::dyn::SE3& eeMh, const ff::dyn::Vec6& vt);

/// The target's inertia parameters about the end-effector origin, end-effector axes, from its
/// mass, CoM and inertia about the CoM in the handle frame (TargetParams) and the handle's
/// placement in the end-effector frame.
ff::dyn::Vec10 payloadAtEe(const ff::dyn::TargetParams& target, const ff::dyn::SE3& eeMh);

/// No capture yet: not captured, no misses, the held handle frame at the end-effector.
void resetCapture(PlantState& s);

}  // namespace ff::plant
