// The plant's variable table (DESIGN §5): the one source of modelDescription.xml.
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>

#include "plant_model.hpp"

namespace ff::plant {
namespace {

using ff::fmi::Causality;
using ff::fmi::linearAngular;
using ff::fmi::Variability;
using S = PlantState;
using A4 = std::array<double, 4>;
using A3 = std::array<double, 3>;

void declareInputs(ff::fmi::Declarer<S>& d, int n) {
  d.real("qdd_cmd", &S::qddCmd, n)
      .input()
      .unit("rad/s2")
      .description(
          "Joint acceleration command (acceleration mode: imposed; servo mode: integrated to "
          "the velocity reference)");
  d.real("tau", &S::tau, n)
      .input()
      .unit("N.m")
      .description(
          "Joint torques (torque mode; feed-forward added to the servo torque in servo mode)");
  d.real("base_wrench", &S::baseWrench)
      .input()
      .units(linearAngular("N", "N.m"))
      .description(
          "External wrench on the base (force, torque), base frame, about the base origin");
}

void declareOutputs(ff::fmi::Declarer<S>& d, int n) {
  d.real("q", &S::q, n).output().unit("rad").description("Joint angles");
  d.displayUnit("q", "deg");
  d.real("qd", &S::qd, n).output().unit("rad/s").description("Joint rates");
  d.real("ee.r", &S::eeR).output().unit("m").description("End-effector position, world");
  d.real("ee.quat", &S::eeQuat)
      .output()
      .description(
          "End-effector attitude quaternion (w, x, y, z), world <- end-effector; sign kept "
          "continuous in time");
  const auto twist = linearAngular("m/s", "rad/s");
  d.real("ee.twist", &S::eeTwist)
      .output()
      .units(twist)
      .description("End-effector body twist nu = (R_e^T dp_e/dt, R_e^T w_e)");
  d.real("ee.acc", &S::eeAcc)
      .output()
      .units(linearAngular("m/s2", "rad/s2"))
      .description("Time derivative of the end-effector body twist components");
  d.real("base.r", &S::baseR)
      .output()
      .unit("m")
      .description("Base position (CoM frame origin), world");
  d.real("base.quat", &S::baseQuat)
      .output()
      .description("Base attitude quaternion (w, x, y, z), world <- base");
  d.real("base.twist", &S::baseTwist)
      .output()
      .units(twist)
      .description("Base twist (linear velocity of the base origin, angular velocity), base frame");
  d.real("ft.wrench", &S::ftWrench)
      .output()
      .units(linearAngular("N", "N.m"))
      .description(
          "Wrist F/T sensor: wrench the end-effector applies to the target (force, torque), "
          "end-effector axes, true value (sensor.fmu measures it)");
  d.real("momentum", &S::momentum)
      .output()
      .units(linearAngular("kg.m/s", "kg.m2/s"))
      .description("Total spatial momentum (linear, angular about the world origin), world axes");
  d.real("kinetic_energy", &S::kineticEnergy)
      .output()
      .unit("J")
      .description("Total kinetic energy");
  d.real("ee2.r", &S::ee2R)
      .output()
      .unit("m")
      .description("Second end-effector position, world (robot.ee2.joint 0: zero)");
  d.real("ee2.quat", &S::ee2Quat)
      .output()
      .description("Second end-effector attitude (w, x, y, z), world <- ee2; sign kept continuous");
  d.real("ee2.twist", &S::ee2Twist)
      .output()
      .units(twist)
      .description("Second end-effector body twist (R_2^T dp_2/dt, R_2^T w_2)");
}

void declareInitialState(ff::fmi::Declarer<S>& d, int n) {
  const auto q0 = ff::dyn::defaultQ0();
  d.real("q0", &S::q0, n)
      .parameter()
      .unit("rad")
      .description("Initial joint angles")
      .starts(q0.data());
  d.displayUnit("q0", "deg");
  d.real("qd0", &S::qd0, n).parameter().unit("rad/s").description("Initial joint rates");
  d.real("base.twist0", &S::baseTwist0)
      .parameter()
      .units(linearAngular("m/s", "rad/s"))
      .description("Initial base twist, base frame");
  d.real("base.r0", &S::baseR0)
      .parameter()
      .unit("m")
      .description("Initial base position, world")
      .start(A3{});
  d.real("base.quat0", &S::baseQuat0)
      .parameter()
      .description("Initial base attitude (w, x, y, z), world <- base; normalized, must be nonzero")
      .start(A4{1, 0, 0, 0});
}

void declareSettings(ff::fmi::Declarer<S>& d) {
  d.enumType({"Actuation",
              "How the joints are driven",
              {{"acceleration", "joint accelerations imposed (chapter Remark 1)"},
               {"torque", "joint torques and base wrench, full forward dynamics"},
               {"servo", "joint velocity servo on the integrated acceleration command"}}});
  d.enumeration("actuation", &S::actuation, "Actuation")
      .parameter()
      .description("Actuation mode")
      .start(kAcceleration);
  // The same setting as an Integer, for importers that skip Enumeration variables (libcosim):
  // both variables are the one State field, so either sets it.
  d.integer("actuation_code", &S::actuation)
      .parameter()
      .description(
          "Actuation mode as an Integer (same setting as actuation): 1 = acceleration, "
          "2 = torque, 3 = servo")
      .start(kAcceleration);
  d.real("servo.gain", &S::servoGain)
      .parameter()
      .variability(Variability::Tunable)
      .unit("N.m.s/rad")
      .description("Velocity servo gain K: tau = K (qd_ref - qd)")
      .start(1000.0);
  d.real("rtol", &S::rtol).parameter().description("CVODE relative tolerance").start(1e-13);
  d.real("atol", &S::atol)
      .parameter()
      .description("CVODE absolute tolerance (all states)")
      .start(1e-13);
  d.integer("solver.rhs_evals", &S::rhsEvals)
      .causality(Causality::Local)
      .variability(Variability::Discrete)
      .description("Cumulative right-hand-side evaluations of CVODE (incl. Jacobian ones)");
  d.integer("solver.steps", &S::solverSteps)
      .causality(Causality::Local)
      .variability(Variability::Discrete)
      .description("Cumulative internal CVODE steps");
}

// The chapter gives no joint limits: these defaults are those of robots/chapter.urdf (ours,
// wide enough that the Table 4 motion never reaches them; a test checks the two agree).
constexpr double kEffortDefault = 200.0;
constexpr double kPositionDefault = 6.283185307179586;  // 2 pi

void declareLimits(ff::fmi::Declarer<S>& d, int n) {
  d.enumType({"LimitsMode",
              "What the joint torque limits do in the torque and servo modes",
              {{"ignore", "torques as commanded; limits.clipped_steps counts the steps beyond"},
               {"saturate", "each joint torque clipped at +-limits.effort"}}});
  d.enumeration("limits.mode", &S::limitsMode, "LimitsMode")
      .parameter()
      .description("Joint torque limits")
      .start(kIgnore);
  d.integer("limits.mode_code", &S::limitsMode)
      .parameter()
      .description(
          "Joint torque limits as an Integer (same setting as limits.mode): 1 = ignore, "
          "2 = saturate")
      .start(kIgnore);
  d.real("limits.effort", &S::effort, n)
      .parameter()
      .unit("N.m")
      .description("Joint torque limits (URDF effort), > 0")
      .start(kEffortDefault);
  d.real("limits.lower", &S::lower, n)
      .parameter()
      .unit("rad")
      .description("Lower joint position limits (URDF lower)")
      .start(-kPositionDefault);
  d.displayUnit("limits.lower", "deg");
  d.real("limits.upper", &S::upper, n)
      .parameter()
      .unit("rad")
      .description("Upper joint position limits (URDF upper)")
      .start(kPositionDefault);
  d.displayUnit("limits.upper", "deg");
  d.integer("limits.clipped_steps", &S::clippedSteps)
      .output()
      .variability(Variability::Discrete)
      .description(
          "Communication steps in which a joint torque exceeded its limit (torque and servo "
          "modes; clipped when limits.mode = saturate)");
  d.integer("limits.position_steps", &S::positionSteps)
      .output()
      .variability(Variability::Discrete)
      .description("Communication steps that ended with a joint beyond its position limits");
}

// DESIGN §17. The tolerances of the capture test: what a gripper closing on a handle takes in
// (ours; the chapter has no capture).
void declareCapture(ff::fmi::Declarer<S>& d) {
  d.boolean("capture", &S::capture)
      .parameter()
      .description("Capture mode: start with an empty hand, weld the target's handle on grasp")
      .start(0.0);
  d.real("capture.tol_r", &S::captureTolR)
      .parameter()
      .unit("m")
      .description("Capture: largest distance of the handle from the end-effector")
      .start(0.02);
  d.real("capture.tol_angle", &S::captureTolAngle)
      .parameter()
      .unit("rad")
      .displayUnit("deg")
      .description("Capture: largest angle between the handle and end-effector axes")
      .start(5.0 * M_PI / 180.0);
  d.real("capture.tol_v", &S::captureTolV)
      .parameter()
      .description(
          "Capture: largest difference of the velocities (m/s) and angular velocities (rad/s)")
      .start(0.05);
  // grasp and captured are Boolean in meaning, Real in type (DESIGN §17: the masters that
  // transfer Real values only connect them).
  d.real("grasp", &S::grasp)
      .input()
      .variability(Variability::Discrete)
      .description(
          "Capture: grasp command (1 = close, 0 = open; > 0.5 counts as 1), tested at each "
          "communication point while 1")
      .start(0.0);
  d.real("handle.r", &S::handleR)
      .input()
      .unit("m")
      .description("Capture: the target's handle position, world")
      .start(0.0);
  d.real("handle.quat", &S::handleQuat)
      .input()
      .description("Capture: the handle's attitude (w, x, y, z), world <- handle")
      .start(A4{1, 0, 0, 0});
  d.real("handle.twist", &S::handleTwist)
      .input()
      .units(linearAngular("m/s", "rad/s"))
      .description("Capture: the handle's twist (origin velocity, angular velocity), world")
      .start(0.0);
  d.real("captured", &S::captured)
      .output()
      .variability(Variability::Discrete)
      .description("Capture: 1 once the target is held, 0 before");
  d.real("capture.time", &S::captureTime)
      .output()
      .variability(Variability::Discrete)
      .unit("s")
      .description("Capture: time of the capture (0 before)");
  d.real("capture.impulse", &S::captureImpulse)
      .output()
      .variability(Variability::Discrete)
      .units(linearAngular("N.s", "N.m.s"))
      .description("Capture: impulse the end-effector gave the target, end-effector axes");
  d.real("capture.misses", &S::captureMisses)
      .output()
      .variability(Variability::Discrete)
      .description("Capture: grasp commands refused, out of tolerance (a count)");
  d.real("held.r", &S::heldR).output().unit("m").description("The held handle's position, world");
  d.real("held.quat", &S::heldQuat)
      .output()
      .description("The held handle's attitude (w, x, y, z), world <- handle");
  d.real("held.twist", &S::heldTwist)
      .output()
      .units(linearAngular("m/s", "rad/s"))
      .description("The held handle's twist (origin velocity, angular velocity), world");
}

}  // namespace

ff::fmi::ModelDescription describePlant(int joints) {
  ff::fmi::ModelDescription md;
  md.modelName = "plant";
  md.description = "Free-floating space robot (base, " + std::to_string(joints) +
                   "-DOF arm, grasped target) integrated by CVODE";
  md.defaultExperiment = ff::fmi::kTable4Experiment;
  ff::fmi::Declarer<S> d(md);
  declareInputs(d, joints);
  declareOutputs(d, joints);
  ff::fmi::declareRobotParameters(d, &S::robot, joints);
  ff::fmi::declareEe2Parameters(d, &S::ee2, joints);
  ff::fmi::declareTargetParameters(d, &S::target);
  declareInitialState(d, joints);
  declareSettings(d);
  declareLimits(d, joints);
  declareCapture(d);
  // ee.acc and F/T depend on the inputs held over the step: qdd_cmd (acceleration mode), the
  // base wrench (all modes) and the joint torques (torque and servo modes).
  d.feedthrough("ee.acc", {"qdd_cmd", "tau", "base_wrench"});
  d.feedthrough("ft.wrench", {"qdd_cmd", "tau", "base_wrench"});
  declareContinuousStates(md, joints);  // its Model Exchange form (DESIGN §19)
  return md;
}

}  // namespace ff::plant
