// Desired end-effector trajectories as closed-form functions of time (DESIGN §7, issue 4).
// Pure Eigen, no FMI: every shape returns the pose and its analytic first and second time
// derivatives, all in world coordinates.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ff::traj {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

/// The quintic time law sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 of DESIGN §7 and its time
/// derivatives, tau = t / duration clipped to [0, 1]: zero velocity and acceleration at both ends.
struct TimeLaw {
  double s = 0.0;    ///< sigma
  double ds = 0.0;   ///< d sigma / dt (1/s)
  double dds = 0.0;  ///< d2 sigma / dt2 (1/s2)
};
/// t is measured from the start of the motion; duration > 0.
TimeLaw quintic(double t, double duration);

/// One reference sample: pose, twist (pdot, omega) and acceleration (pddot, omegadot), world.
struct Sample {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();  ///< world <- end-effector
  Vec3 v = Vec3::Zero();
  Vec3 w = Vec3::Zero();
  Vec3 a = Vec3::Zero();
  Vec3 dw = Vec3::Zero();
};

/// Table 4: p = p0 + u A (1 - cos th) / 2, th = 2 pi n sigma(t / T); attitude held at q0.
struct Table4 {
  Vec3 p0 = Vec3::Zero();
  Quat q0 = Quat::Identity();
  Vec3 u = Vec3::UnitX();  ///< unit direction
  double A = 0.0;          ///< m
  double n = 0.0;          ///< number of out-and-back cycles
  double T = 1.0;          ///< s
};
Sample table4(const Table4& c, double t);

/// Point-to-point minimum-jerk move from (p0, q0) to (p1, q1) in `duration`: straight line for
/// the position, geodesic rotation about one fixed axis for the attitude, both on sigma(t).
struct MinJerk {
  Vec3 p0 = Vec3::Zero(), p1 = Vec3::Zero();
  Quat q0 = Quat::Identity(), q1 = Quat::Identity();  ///< unit
  double duration = 1.0;
};
Sample minJerk(const MinJerk& c, double t);

/// A circle through p0 in the plane normal to `normal`; its centre is p0 + radius * e1, e1 the
/// unit in-plane direction from p0 to the centre. The angle runs phi = 2 pi turns sigma(t/T),
/// counter-clockwise about `normal`; attitude held at q0.
struct Circle {
  Vec3 p0 = Vec3::Zero();
  Quat q0 = Quat::Identity();
  Vec3 e1 = Vec3::UnitX();  ///< unit, orthogonal to e3
  Vec3 e3 = Vec3::UnitZ();  ///< unit plane normal
  double radius = 0.0;      ///< m
  double turns = 1.0;
  double duration = 1.0;  ///< s
};
Sample circle(const Circle& c, double t);

}  // namespace ff::traj
