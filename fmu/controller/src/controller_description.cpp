// The port table of both controller FMUs (DESIGN §5, §6): modelDescription.xml of each is
// generated from it, with the model name and description the two wrappers below give.
#include <array>
#include <freefloat/fmi/declarer.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>

#include "controller_state.hpp"

namespace ff::ctrl {
namespace {

using ff::fmi::linearAngular;
using ff::fmi::Variability;
using S = ControllerState;

void declareParameters(ff::fmi::Declarer<S>& d, int n) {
  // The gains are tuned during a run (a gain schedule, a scripted change): tunable, read at every
  // evaluation of the law. The rest builds the robot model once, at initialization.
  const auto T = Variability::Tunable;
  // Chapter gains (DESIGN §6): Kv = diag(10, 10, 10, 1000, 1000, 1000), Lambda = diag(20, 20, 20,
  // 3000, 3000, 3000).
  d.real("Kv", &S::Kv)
      .parameter()
      .variability(T)
      .unit("1/s")
      .description("Error gain of eta = xdot_d + Kv x~ (position, orientation)")
      .start(std::array<double, 6>{10, 10, 10, 1000, 1000, 1000});
  d.real("Lambda", &S::Lambda)
      .parameter()
      .variability(T)
      .units(linearAngular("kg/s", "kg.m2/s"))
      .description("Reference-error gain Lambda of eq. (14), body")
      .start(std::array<double, 6>{20, 20, 20, 3000, 3000, 3000});
  d.real("k_null", &S::kNull)
      .parameter()
      .unit("1/s")
      .description("Null-space joint-rate damping: (1 - A^+ A)(-k_null qd)")
      .start(10.0);
  d.real("pinv_damping", &S::pinvDamping)
      .parameter()
      .description("Largest damping of the pseudo-inverse, relative to the largest singular value")
      .start(1e-3);
  d.real("cond_max", &S::condMax)
      .parameter()
      .description("Condition number above which the pseudo-inverse is damped (warning logged)")
      .start(500.0);
  // The joint-space task of the joints off the end-effector's chain (DESIGN §18): critically
  // damped by default (s^2 + Dq s + Kq = (s + 5)^2), in the null space of the ee task.
  d.real("Kq", &S::Kq)
      .parameter()
      .variability(T)
      .unit("1/s2")
      .description("Stiffness of the joints off the ee's chain: (1 - A^+ A)(-Kq (q - q0) - Dq qd)")
      .start(25.0);
  d.real("Dq", &S::Dq)
      .parameter()
      .variability(T)
      .unit("1/s")
      .description("Damping of the joints off the ee's chain: (1 - A^+ A)(-Kq (q - q0) - Dq qd)")
      .start(10.0);
  const std::array<double, kMaxJoints> q0 = ff::dyn::defaultQ0();
  d.real("q0", &S::q0, n)
      .parameter()
      .unit("rad")
      .description("Rest pose the joints off the end-effector's chain hold (null-space task)")
      .starts(q0.data());
  d.displayUnit("q0", "deg");
  ff::fmi::declareRobotParameters(d, &S::robot, n);
  ff::fmi::declareEe2Parameters(d, &S::ee2, n);
  // The second end-effector's pose task, below the first (robot.ee2.joint != 0): a resolved
  // acceleration a_2 = deta_2 + Kv2 s_2, s_2 = eta_2 - nu_2, eta_2 = body(v_d + Kp2 e).
  d.real("Kv2", &S::Kv2)
      .parameter()
      .variability(T)
      .unit("1/s")
      .description("Second end-effector: gain of its reference error s_2 (position, orientation)")
      .start(std::array<double, 6>{20, 20, 20, 20, 20, 20});
  d.real("Kp2", &S::Kp2)
      .parameter()
      .variability(T)
      .unit("1/s")
      .description("Second end-effector: gain of its pose error in eta_2 (position, orientation)")
      .start(std::array<double, 6>{10, 10, 10, 10, 10, 10});
}

// The plant's initial state with the default robot (DESIGN §2; of n joints: its first n, or
// padded as RobotParams pads): q0 at rest, the base at the origin with identity attitude, and
// the end-effector pose there.
struct RestPose {
  std::array<double, kMaxJoints> q;
  std::array<double, 3> r;
  std::array<double, 4> quat;  // (w, x, y, z), w >= 0 as the plant writes it
};

RestPose restPose(int n) {
  using namespace ff::dyn;
  RobotParams robot;
  robot.nj = n;
  const Model model = buildModel(robot);
  Data data(model);
  RestPose pose;
  pose.q = defaultQ0();
  forwardKinematics(model, data, Vec3::Zero(), Quat::Identity(),
                    Eigen::Map<const VecX>(pose.q.data(), n));
  Quat Q(data.oMee.R);
  if (Q.w() < 0) Q.coeffs() = -Q.coeffs();
  pose.r = {data.oMee.p[0], data.oMee.p[1], data.oMee.p[2]};
  pose.quat = {Q.w(), Q.x(), Q.y(), Q.z()};
  return pose;
}

// Start values of the inputs: the plant's initial state, and the reference on it, so that the
// FMU run alone with its defaults (as fmusim-style tools do) starts at a regular pose with zero
// error, not at the singular stretched-out q = 0.
void declareInputs(ff::fmi::Declarer<S>& d, int n) {
  const RestPose rest = restPose(n);
  d.real("q", &S::q, n).input().unit("rad").description("Joint angles").starts(rest.q.data());
  d.real("qd", &S::qd, n).input().unit("rad/s").description("Joint rates");
  d.real("ee.r", &S::eeR)
      .input()
      .unit("m")
      .description("End-effector position, world")
      .start(rest.r);
  d.real("ee.quat", &S::eeQuat)
      .input()
      .description("End-effector attitude (w, x, y, z), world <- ee")
      .start(rest.quat);
  const auto twist = linearAngular("m/s", "rad/s");
  d.real("ee.twist", &S::eeTwist).input().units(twist).description("End-effector body twist nu");
  d.real("ref.r", &S::refR)
      .input()
      .unit("m")
      .description("Desired ee position, world")
      .start(rest.r);
  d.real("ref.quat", &S::refQuat)
      .input()
      .description("Desired ee attitude (w, x, y, z), world <- ee")
      .start(rest.quat);
  d.real("ref.twist", &S::refTwist)
      .input()
      .units(twist)
      .description("Desired (pdot, omega), world");
  d.real("ref.acc", &S::refAcc)
      .input()
      .units(linearAngular("m/s2", "rad/s2"))
      .description("Desired (pddot, omegadot), world");
  d.real("ahat", &S::ahat)
      .input()
      .units(ff::fmi::piUnits())
      .description("Estimated target inertia parameters pi (DESIGN §3 order)");
  const std::array<double, 4> identity{1, 0, 0, 0};
  d.real("ee2.r", &S::ee2R).input().unit("m").description("Second end-effector position, world");
  d.real("ee2.quat", &S::ee2Quat)
      .input()
      .description("Second end-effector attitude (w, x, y, z), world <- ee2")
      .start(identity);
  d.real("ee2.twist", &S::ee2Twist)
      .input()
      .units(twist)
      .description("Second end-effector body twist");
  d.real("ref2.r", &S::ref2R).input().unit("m").description("Desired ee2 position, world");
  d.real("ref2.quat", &S::ref2Quat)
      .input()
      .description("Desired ee2 attitude (w, x, y, z), world <- ee2")
      .start(identity);
  d.real("ref2.twist", &S::ref2Twist)
      .input()
      .units(twist)
      .description("Desired ee2 (pdot, omega), world");
  d.real("ref2.acc", &S::ref2Acc)
      .input()
      .units(linearAngular("m/s2", "rad/s2"))
      .description("Desired ee2 (pddot, omegadot), world");
}

void declareOutputs(ff::fmi::Declarer<S>& d, int n, const std::string& condOf) {
  d.real("qdd_cmd", &S::qddCmd, n)
      .output()
      .unit("rad/s2")
      .description("Joint acceleration command");
  const auto twist = linearAngular("m/s", "rad/s");
  d.real("s", &S::s).output().units(twist).description("Reference error s = eta - nu, body");
  d.real("eta", &S::eta).output().units(twist).description("Reference velocity eta, body");
  d.real("deta", &S::deta)
      .output()
      .units(linearAngular("m/s2", "rad/s2"))
      .description("d/dt of the body components of eta");
  d.real("e_p", &S::eP).output().unit("m").description("Position error p_d - p, world");
  d.real("e_o", &S::eO).output().description("Orientation error vec(Q_d Q^*), world");
  d.real("cond", &S::cond).output().description("Condition number of " + condOf);
}

}  // namespace

ff::fmi::ModelDescription describeController(int joints, const std::string& modelName,
                                             const std::string& description,
                                             const std::string& condOf,
                                             const std::vector<std::string>& condInputs) {
  ff::fmi::ModelDescription md;
  md.modelName = modelName;
  md.description = description;
  md.defaultExperiment = ff::fmi::kTable4Experiment;
  ff::fmi::Declarer<S> d(md);
  declareParameters(d, joints);
  declareInputs(d, joints);
  declareOutputs(d, joints, condOf);
  // Direct feedthrough, exactly as the law reads its inputs (DESIGN §6).
  const std::vector<std::string> pose{"ee.r", "ee.quat", "ref.r", "ref.quat"};
  std::vector<std::string> etaIn = pose;
  etaIn.push_back("ref.twist");
  std::vector<std::string> sIn = etaIn;
  sIn.push_back("ee.twist");
  std::vector<std::string> detaIn = sIn;
  detaIn.push_back("ref.acc");
  d.feedthrough("qdd_cmd", {"q", "qd", "ee.r", "ee.quat", "ee.twist", "ref.r", "ref.quat",
                            "ref.twist", "ref.acc", "ahat", "ee2.r", "ee2.quat", "ee2.twist",
                            "ref2.r", "ref2.quat", "ref2.twist", "ref2.acc"});
  d.feedthrough("s", sIn);
  d.feedthrough("eta", etaIn);
  d.feedthrough("deta", detaIn);
  d.feedthrough("e_p", {"ee.r", "ref.r"});
  d.feedthrough("e_o", {"ee.quat", "ref.quat"});
  d.feedthrough("cond", condInputs);
  return md;
}

ff::fmi::ModelDescription describePassivityController(int joints) {
  return describeController(
      joints, "controller",
      "FreeFloat operational-space controller of the chapter, eq. (14): inverted-chain model "
      "of the robot plus the estimated target ahat",
      "H_em, the coupling inertia (6 x " + std::to_string(joints) + ") that is pseudo-inverted",
      {"q"});
}

}  // namespace ff::ctrl
