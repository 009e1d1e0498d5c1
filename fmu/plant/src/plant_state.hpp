// The plant's whole instance state as one plain struct (FMU state get/set/serialize is a copy).
#pragma once

#include <freefloat/dynamics/api.hpp>

namespace ff::plant {

constexpr int kJoints = ff::dyn::RobotParams::kJoints;

/// Values of the `actuation` enumeration parameter (DESIGN §4).
enum Actuation : int { kAcceleration = 1, kTorque = 2, kServo = 3 };
/// Values of the `limits.mode` enumeration parameter: what the joint torque limits do.
enum LimitsMode : int { kIgnore = 1, kSaturate = 2 };

/// Layout of the continuous state vector x (see README, "State").
namespace ix {
constexpr int kBasePos = 0;    ///< base position p_b, world (3)
constexpr int kBaseQuat = 3;   ///< base attitude Q_b (w, x, y, z), world <- base (4)
constexpr int kJointPos = 7;   ///< joint angles q (7)
constexpr int kJointVel = 14;  ///< joint rates qd (7)
constexpr int kMomentum = 21;  ///< total spatial momentum h, world axes, about the origin (6)
constexpr int kServoRef = 27;  ///< servo velocity reference qd_ref (7, servo mode only)
constexpr int kSizeNoServo = 27;
constexpr int kSizeServo = 34;
}  // namespace ix

struct PlantState {
  // ---- parameters
  ff::dyn::RobotParams robot;
  ff::dyn::TargetParams target;
  double q0[kJoints];
  double qd0[kJoints];
  double baseTwist0[6];
  double baseR0[3];
  double baseQuat0[4];
  int actuation = kAcceleration;
  double servoGain = 0.0;
  double rtol = 0.0;
  double atol = 0.0;
  // ---- joint limits (URDF <limit>): torque saturation, counts of steps beyond the limits
  int limitsMode = kIgnore;
  double effort[kJoints];
  double lower[kJoints];
  double upper[kJoints];
  // ---- inputs
  double qddCmd[kJoints];
  double tau[kJoints];
  double baseWrench[6];
  // ---- continuous state (ix layout) and solver bookkeeping
  double x[ix::kSizeServo];
  int nx = 0;           ///< 0 before exitInitialization
  int rhsEvals = 0;     ///< cumulative right-hand-side evaluations (incl. Jacobian ones)
  int solverSteps = 0;  ///< cumulative CVODE internal steps
  // ---- outputs
  double q[kJoints];
  double qd[kJoints];
  double eeR[3];
  double eeQuat[4];
  double eeTwist[6];
  double eeAcc[6];
  double baseR[3];
  double baseQuat[4];
  double baseTwist[6];
  double ftWrench[6];
  double momentum[6];
  double kineticEnergy = 0.0;
  int clippedSteps = 0;   ///< steps in which a joint torque exceeded its effort limit
  int positionSteps = 0;  ///< steps that ended with a joint beyond its position limits
};

}  // namespace ff::plant
