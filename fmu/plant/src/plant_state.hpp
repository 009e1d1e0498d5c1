// The plant's whole instance state as one plain struct (FMU state get/set/serialize is a copy).
#pragma once

#include <freefloat/dynamics/api.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>

namespace ff::plant {

/// Capacity of the joint arrays; the instance's count is robot.nj (its table's robot.joints).
constexpr int kMaxJoints = ff::dyn::kMaxJoints;

/// Values of the `actuation` enumeration parameter (DESIGN §4).
enum Actuation : int { kAcceleration = 1, kTorque = 2, kServo = 3 };
/// Values of the `limits.mode` enumeration parameter: what the joint torque limits do.
enum LimitsMode : int { kIgnore = 1, kSaturate = 2 };

/// Layout of the continuous state vector x of an arm of n joints (see README, "State").
namespace ix {
constexpr int kBasePos = 0;                           ///< base position p_b, world (3)
constexpr int kBaseQuat = 3;                          ///< base attitude Q_b (w, x, y, z) (4)
constexpr int kJointPos = 7;                          ///< joint angles q (n)
constexpr int jointVel(int n) { return 7 + n; }       ///< joint rates qd (n)
constexpr int momentum(int n) { return 7 + 2 * n; }   ///< total spatial momentum h (6)
constexpr int servoRef(int n) { return 13 + 2 * n; }  ///< qd_ref (n, servo mode only)
constexpr int sizeNoServo(int n) { return 13 + 2 * n; }
constexpr int sizeServo(int n) { return 13 + 3 * n; }
constexpr int kMaxSize = sizeServo(kMaxJoints);  ///< capacity of x
}  // namespace ix

struct PlantState {
  // ---- parameters
  ff::dyn::RobotParams robot;
  ff::fmi::Ee2Params ee2;  ///< a second end-effector (outputs ee2.*), joint 0 = none
  ff::dyn::TargetParams target;
  double q0[kMaxJoints];
  double qd0[kMaxJoints];
  double baseTwist0[6];
  double baseR0[3];
  double baseQuat0[4];
  int actuation = kAcceleration;
  double servoGain = 0.0;
  double rtol = 0.0;
  double atol = 0.0;
  // ---- joint limits (URDF <limit>): torque saturation, counts of steps beyond the limits
  int limitsMode = kIgnore;
  double effort[kMaxJoints];
  double lower[kMaxJoints];
  double upper[kMaxJoints];
  // ---- capture (DESIGN §17): parameters, inputs and what a capture leaves
  int capture = 0;  ///< Boolean: start with an empty hand, grasp the target on command
  double captureTolR = 0.0, captureTolAngle = 0.0, captureTolV = 0.0;
  /// Boolean in meaning (> 0.5: true), Real in type: masters that transfer only Real values
  /// (ours, DESIGN §8) connect them. Likewise `captured` (0 or 1).
  double grasp = 0.0;
  double handleR[3];
  double handleQuat[4];
  double handleTwist[6];
  double captured = 0.0;
  int graspBefore = 0;         ///< grasp at the last step: a refused command is counted once
  double captureMisses = 0.0;  ///< a count, Real so that the masters record it
  double captureTime = 0.0;
  double captureImpulse[6];
  double eeMhR[9];  ///< handle in the end-effector frame at the capture (column-major R)
  double eeMhP[3];
  double payloadPi[10];  ///< the target about the ee origin, ee axes, after the capture
  double heldR[3], heldQuat[4], heldTwist[6];  ///< outputs: the held handle, world
  // ---- inputs
  double qddCmd[kMaxJoints];
  double tau[kMaxJoints];
  double baseWrench[6];
  // ---- continuous state (ix layout) and solver bookkeeping
  double x[ix::kMaxSize];
  int nx = 0;           ///< 0 before exitInitialization
  int rhsEvals = 0;     ///< cumulative right-hand-side evaluations (incl. Jacobian ones)
  int solverSteps = 0;  ///< cumulative CVODE internal steps
  // ---- outputs
  double q[kMaxJoints];
  double qd[kMaxJoints];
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
  double ee2R[3], ee2Quat[4], ee2Twist[6];  ///< the second end-effector (robot.ee2.joint)
  int clippedSteps = 0;   ///< steps in which a joint torque exceeded its effort limit
  int positionSteps = 0;  ///< steps that ended with a joint beyond its position limits
};

}  // namespace ff::plant
