#include "controller_state.hpp"

#include <array>
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>

namespace ff::ctrl {
namespace {

using ff::fmi::Causality;
using ff::fmi::linearAngular;
using ff::fmi::Variability;
using S = ControllerState;

void declareParameters(ff::fmi::Declarer<S>& d, int n) {
  const auto P = Causality::Parameter;
  const auto F = Variability::Fixed;
  // The gains are tuned during a run (a gain schedule, a scripted change): tunable, read at every
  // evaluation of the law. The rest builds the robot model once, at initialization.
  const auto T = Variability::Tunable;
  // Chapter gains (DESIGN §6): Kv = diag(10, 10, 10, 1000, 1000, 1000), Lambda = diag(20, 20, 20,
  // 3000, 3000, 3000).
  d.real("Kv", &S::Kv, P, T, "1/s", "Error gain of eta = xdot_d + Kv x~ (position, orientation)",
         std::array<double, 6>{10, 10, 10, 1000, 1000, 1000});
  d.real("Lambda", &S::Lambda)
      .parameter()
      .variability(T)
      .units(linearAngular("kg/s", "kg.m2/s"))
      .description("Reference-error gain Lambda of eq. (14), body")
      .start(std::array<double, 6>{20, 20, 20, 3000, 3000, 3000});
  d.real("k_null", &S::kNull, P, F, "1/s", "Null-space joint-rate damping: (1 - A^+ A)(-k_null qd)",
         10.0);
  d.real("pinv_damping", &S::pinvDamping, P, F, "",
         "Largest damping of the pseudo-inverse, relative to the largest singular value", 1e-3);
  d.real("cond_max", &S::condMax, P, F, "",
         "Condition number above which the pseudo-inverse is damped (warning logged)", 500.0);
  ff::fmi::declareRobotParameters(d, &S::robot, n);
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
  const auto I = Causality::Input;
  const auto C = Variability::Continuous;
  const RestPose rest = restPose(n);
  d.real("q", &S::q, n).input().unit("rad").description("Joint angles").starts(rest.q.data());
  d.real("qd", &S::qd, n).input().unit("rad/s").description("Joint rates");
  d.real("ee.r", &S::eeR, I, C, "m", "End-effector position, world", rest.r);
  d.real("ee.quat", &S::eeQuat, I, C, "", "End-effector attitude (w, x, y, z), world <- ee",
         rest.quat);
  const auto twist = linearAngular("m/s", "rad/s");
  d.real("ee.twist", &S::eeTwist).input().units(twist).description("End-effector body twist nu");
  d.real("ref.r", &S::refR, I, C, "m", "Desired ee position, world", rest.r);
  d.real("ref.quat", &S::refQuat, I, C, "", "Desired ee attitude (w, x, y, z), world <- ee",
         rest.quat);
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
}

void declareOutputs(ff::fmi::Declarer<S>& d, int n, const std::string& condOf) {
  const auto O = Causality::Output;
  const auto C = Variability::Continuous;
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
  d.real("e_p", &S::eP, O, C, "m", "Position error p_d - p, world", std::array<double, 3>{});
  d.real("e_o", &S::eO, O, C, "", "Orientation error vec(Q_d Q^*), world", std::array<double, 3>{});
  d.real("cond", &S::cond, O, C, "", "Condition number of " + condOf, 0.0);
}

}  // namespace

ff::fmi::ModelDescription describeController(int joints, const std::string& modelName,
                                             const std::string& description,
                                             const std::string& condOf,
                                             const std::vector<std::string>& condInputs) {
  ff::fmi::ModelDescription md;
  md.modelName = modelName;
  md.description = description;
  md.defaultExperiment = {0.0, 20.0, 1e-3, 0.0};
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
                            "ref.twist", "ref.acc", "ahat"});
  d.feedthrough("s", sIn);
  d.feedthrough("eta", etaIn);
  d.feedthrough("deta", detaIn);
  d.feedthrough("e_p", {"ee.r", "ref.r"});
  d.feedthrough("e_o", {"ee.quat", "ref.quat"});
  d.feedthrough("cond", condInputs);
  return md;
}

}  // namespace ff::ctrl

namespace ff::ctrl {
namespace {

// A quaternion from the plant or trajectory is unit to round-off (~1e-15) or to the plant's
// renormalization; 1e-6 is far above both and still catches a hand-typed, unnormalized value.
constexpr double kUnitTolerance = 1e-6;
// Below this norm the four numbers carry no attitude at all ("zero quaternion").
constexpr double kZeroNorm = 1e-9;

std::string str(double x) { return ff::fmi::formatNumber(x, 12); }

/// subject: "input ee.quat" etc., a constant, so that a regular evaluation builds no string.
Quat readQuaternion(const double* v, const std::string& subject, int& offUnit,
                    ff::fmi::Context& ctx) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
  ff::fmi::checkNorm(ctx, subject, "quaternion", n, {kZeroNorm, kUnitTolerance}, 12, &offUnit);
  return Quat(v[0] / n, v[1] / n, v[2] / n, v[3] / n);
}

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

void requirePositive(const std::string& name, double x) {
  if (!positive(x))
    throw ff::fmi::Error("parameter " + name + " = " + str(x) + " must be finite and > 0");
}

}  // namespace

void validateGains(const ControllerState& s) {
  for (int i = 0; i < 6; ++i) {
    // The chapter takes Kv strictly and Lambda positive definite (§3.1, eq. 9). The name is
    // built only for the message (this runs at every evaluation).
    if (!positive(s.Kv[i])) requirePositive("Kv[" + std::to_string(i + 1) + "]", s.Kv[i]);
    if (!positive(s.Lambda[i]))
      requirePositive("Lambda[" + std::to_string(i + 1) + "]", s.Lambda[i]);
  }
}

void validateParameters(const ControllerState& s) {
  validateGains(s);
  if (!(std::isfinite(s.kNull) && s.kNull >= 0.0))
    throw ff::fmi::Error("parameter k_null = " + str(s.kNull) + " must be finite and >= 0");
  requirePositive("pinv_damping", s.pinvDamping);
  if (!(std::isfinite(s.condMax) && s.condMax > 1.0))
    throw ff::fmi::Error("parameter cond_max = " + str(s.condMax) + " must be finite and > 1");
}

TaskInputs readTaskInputs(ControllerState& s, ff::fmi::Context& ctx) {
  TaskInputs in;
  in.p = Eigen::Map<const Vec3>(s.eeR);
  static const std::string eeQuat = "input ee.quat", refQuat = "input ref.quat";
  in.Q = readQuaternion(s.eeQuat, eeQuat, s.eeQuatOffUnit, ctx);
  in.nu = Eigen::Map<const Vec6>(s.eeTwist);
  in.pd = Eigen::Map<const Vec3>(s.refR);
  in.Qd = readQuaternion(s.refQuat, refQuat, s.refQuatOffUnit, ctx);
  in.refTwist = Eigen::Map<const Vec6>(s.refTwist);
  in.refAcc = Eigen::Map<const Vec6>(s.refAcc);
  return in;
}

void writeTaskOutputs(ControllerState& s, const TaskReference& r) {
  Eigen::Map<Vec3>(s.eP) = r.ep;
  Eigen::Map<Vec3>(s.eO) = r.eo;
  Eigen::Map<Vec6>(s.eta) = r.eta;
  Eigen::Map<Vec6>(s.deta) = r.deta;
  Eigen::Map<Vec6>(s.s) = r.s;
}

void reportConditioning(ControllerState& s, ff::fmi::Context& ctx, const char* matrixName,
                        double cond, bool damped, double lambda) {
  if (damped && !s.damped)
    ctx.warning(std::string("cond(") + matrixName + ") = " + str(cond) +
                " > cond_max = " + str(s.condMax) +
                " (near-singular pose): damped pseudo-inverse, lambda = " + str(lambda) +
                "; the command no longer tracks exactly");
  if (!damped && s.damped)
    ctx.info(std::string("cond(") + matrixName + ") = " + str(cond) +
             " <= cond_max again: exact pseudo-inverse");
  s.damped = damped ? 1 : 0;
  s.cond = cond;
}

void checkOutputsFinite(const ControllerState& s, double t) {
  struct Out {
    const char* name;
    const double* v;
    int n;
  };
  const Out outs[] = {{"qdd_cmd", s.qddCmd, s.robot.nj},
                      {"s", s.s, 6},
                      {"eta", s.eta, 6},
                      {"deta", s.deta, 6},
                      {"e_p", s.eP, 3},
                      {"e_o", s.eO, 3}};
  for (const Out& o : outs)
    for (int i = 0; i < o.n; ++i)
      if (!std::isfinite(o.v[i]))
        throw ff::fmi::Error(std::string("output ") + o.name + "[" + std::to_string(i + 1) +
                             "] is not finite (held over the step from t = " + str(t) + ")");
}

}  // namespace ff::ctrl
