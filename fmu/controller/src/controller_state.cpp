// Input handling and log bookkeeping of both controller FMUs (DESIGN §6): the task inputs
// read from State (quaternions normalized or refused), the task outputs and the conditioning
// written to it.
#include "controller_state.hpp"

#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <string>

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

}  // namespace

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

TaskInputs readTask2Inputs(ControllerState& s, ff::fmi::Context& ctx) {
  TaskInputs in;
  in.p = Eigen::Map<const Vec3>(s.ee2R);
  static const std::string ee2Quat = "input ee2.quat", ref2Quat = "input ref2.quat";
  in.Q = readQuaternion(s.ee2Quat, ee2Quat, s.ee2QuatOffUnit, ctx);
  in.nu = Eigen::Map<const Vec6>(s.ee2Twist);
  in.pd = Eigen::Map<const Vec3>(s.ref2R);
  in.Qd = readQuaternion(s.ref2Quat, ref2Quat, s.ref2QuatOffUnit, ctx);
  in.refTwist = Eigen::Map<const Vec6>(s.ref2Twist);
  in.refAcc = Eigen::Map<const Vec6>(s.ref2Acc);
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

}  // namespace ff::ctrl
