// Task-space error of the operational-space controllers (chapter §3.1, DESIGN §6).
//
// World quantities in, end-effector body quantities out. Both controller FMUs share this code,
// so their e_p, e_o, eta, deta and s outputs are the same function of the same inputs.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ff::ctrl {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

/// What the task error needs; quaternions must already be unit (world <- end-effector).
struct TaskInputs {
  Vec3 p = Vec3::Zero();         ///< end-effector position, world
  Quat Q = Quat::Identity();     ///< end-effector attitude
  Vec6 nu = Vec6::Zero();        ///< end-effector body twist (R^T pdot, R^T omega)
  Vec3 pd = Vec3::Zero();        ///< desired position, world
  Quat Qd = Quat::Identity();    ///< desired attitude
  Vec6 refTwist = Vec6::Zero();  ///< (pdot_d, omega_d), world
  Vec6 refAcc = Vec6::Zero();    ///< (pddot_d, omegadot_d), world
};

struct TaskReference {
  Vec3 ep = Vec3::Zero();    ///< e_p = p_d - p, world
  Vec3 eo = Vec3::Zero();    ///< e_o = xi eps_d - xi_d eps - eps_d x eps, world
  Vec3 dep = Vec3::Zero();   ///< d/dt e_p, world
  Vec3 deo = Vec3::Zero();   ///< d/dt e_o (analytic), world
  Vec6 eta = Vec6::Zero();   ///< reference velocity, body
  Vec6 deta = Vec6::Zero();  ///< d/dt of the body components of eta
  Vec6 s = Vec6::Zero();     ///< eta - nu, body
};

/// Orientation error e_o = vec(Q_d Q^*) and its time derivative for world angular velocities
/// omega (actual) and omega_d (desired). Q_d's sign is chosen so that the scalar part of
/// Q_d Q^* is >= 0 (shortest rotation; the double cover must not flip the feedback).
struct OrientationError {
  Vec3 eo = Vec3::Zero();
  Vec3 deo = Vec3::Zero();
  double xi = 1.0;  ///< scalar part of the error quaternion, >= 0
};
OrientationError orientationError(const Quat& Q, const Quat& Qd, const Vec3& omega,
                                  const Vec3& omegaD);

/// e_p, e_o, eta, deta, s of DESIGN §6 with the diagonal gain Kv (position, then orientation).
TaskReference taskReference(const TaskInputs& in, const Vec6& Kv);

}  // namespace ff::ctrl
