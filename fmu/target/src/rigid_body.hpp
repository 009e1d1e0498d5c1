// The target as one free rigid body (DESIGN §17), no FMI: its constant data, the torque-free
// attitude ODE and the poses and twists of its frames. Torque-free: the CoM moves at constant
// velocity (exact), the angular momentum about the CoM, L (world axes), is constant; the
// attitude Q (world <- body) alone is integrated, with the body rates from L at every stage,
//   Q' = 1/2 Q (x) (0, w_b),   w_b = I_c^-1 R(Q)^T L   (Euler's equations follow from it),
// so L is conserved to rounding and the energy 1/2 w.L to the integrator's tolerance.
#pragma once

#include <freefloat/dynamics/api.hpp>
#include <vector>

namespace ff::target {

using ff::dyn::Mat3;
using ff::dyn::Quat;
using ff::dyn::SE3;
using ff::dyn::Vec3;
using ff::dyn::Vec6;

/// The body's constant data.
struct Body {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();        ///< CoM in the body frame
  Mat3 Ic = Mat3::Identity();     ///< inertia about the CoM, body axes
  Mat3 IcInv = Mat3::Identity();  ///< its inverse (set with setInertia)
  double IcMin = 1.0;             ///< its smallest principal moment (set with setInertia)
  SE3 bMh;                        ///< handle frame in the body frame
  void setInertia(const Mat3& I);
};

/// The motion state: CoM position and velocity (world), attitude (world <- body), angular
/// momentum about the CoM (world axes).
struct Motion {
  Vec3 c = Vec3::Zero(), vc = Vec3::Zero();
  Quat Q = Quat::Identity();
  Vec3 L = Vec3::Zero();
};

/// Pose and twist of one frame: origin position, attitude, linear velocity of the origin and
/// angular velocity, all world.
struct FrameMotion {
  Vec3 r = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 v = Vec3::Zero(), w = Vec3::Zero();
};

/// Angular velocity, world: w = R I_c^-1 R^T L.
Vec3 angularVelocity(const Body& b, const Motion& m);
/// The body frame's and the handle frame's pose and twist.
FrameMotion bodyFrame(const Body& b, const Motion& m);
FrameMotion handleFrame(const Body& b, const Motion& m);
/// Spatial momentum (linear, angular about the world origin; world axes) and kinetic energy.
Vec6 momentum(const Body& b, const Motion& m);
double kineticEnergy(const Body& b, const Motion& m);
/// The motion whose body frame has pose (r, q) and twist (v, w) (world).
Motion fromBodyFrame(const Body& b, const FrameMotion& f);
/// The motion whose handle frame has this pose and twist (what the plant holds).
Motion fromHandleFrame(const Body& b, const FrameMotion& f);

/// The attitude ODE above: Q' for the attitude Q (normalized inside), IcInv the inverse of
/// the inertia about the CoM (body axes).
Eigen::Vector4d attitudeRate(const Mat3& IcInv, const Vec3& L, const Eigen::Vector4d& Q);

/// An explicit Runge-Kutta method from one of ARKODE's Butcher tables (copied once), stepped
/// here: one step of a 4-component ODE is 8 stages of a few dozen flops, where resetting and
/// evolving ARKODE's ERKStep for it cost as much again as the rest of the target's step.
class ExplicitRk {
 public:
  explicit ExplicitRk(const char* table);  ///< e.g. "ARKODE_VERNER_8_5_6"
  int order() const { return order_; }
  /// One step of dt of attitudeRate from Q.
  Eigen::Vector4d step(const Mat3& IcInv, const Vec3& L, const Eigen::Vector4d& Q, double dt) const;

 private:
  int stages_ = 0, order_ = 0;
  std::vector<double> a_, b_;  ///< A row-major (stages x stages), b
};

/// Equal explicit steps over h that keep the turn per step below rtol^(1/7): an order-6 step
/// errs by about C turn^7, and on this ODE C is of order one, not the 1/7! of a plain rotation
/// (the body rates turn with the attitude; tests/cpp/target measures it). The rate is bounded
/// by |L| / (smallest principal moment), its largest value on the motion.
long stepsFor(const Body& b, const Motion& m, double h, double rtol);

/// The method: ARKODE's Verner 8(5)6 (8 stages, order 6), fixed steps.
inline constexpr const char* kErkTable = "ARKODE_VERNER_8_5_6";

/// The most explicit steps one advance() may take: 1e5 is 1 s of a 100 rad/s spin, or a 20 s
/// step at 5 rad/s (DESIGN §4's budget of the plant's steps, for the same reason: an absurd
/// but finite input must fail in milliseconds, not run for hours).
inline constexpr long kMaxSteps = 100000;

/// Advances m over h: the CoM exactly, the attitude by stepsFor() equal steps of rk.
/// Returns the steps taken. Throws std::runtime_error naming the steps needed if more than
/// kMaxSteps.
long advance(const Body& b, Motion& m, double h, double rtol, const ExplicitRk& rk);

}  // namespace ff::target
