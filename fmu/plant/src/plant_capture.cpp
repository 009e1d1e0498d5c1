// The plant's capture mode (DESIGN §17): before the capture the hand is empty and the plant's
// momentum and energy are the chaser's; at the first communication point where `grasp` is
// true and the handle is inside the tolerances, the handle is welded to the end-effector by
// one impulse (capture.hpp) and the target is lumped into the end-effector at the relative
// pose of that instant. A grasp commanded outside the tolerances is refused: counted once per
// command (a rise of `grasp`, or `grasp` true at the first step) with one log line saying by
// how much, and tested again at every point while `grasp` stays true.
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <string>

#include "capture.hpp"
#include "plant_model.hpp"

namespace ff::plant {

using namespace ff::dyn;

namespace {

// A handle quaternion shorter than this carries no attitude; the target's output is unit to
// rounding, so only a larger deviation is worth a warning (it is normalized either way).
constexpr ff::fmi::NormLimits kHandleQuat{1e-9, 1e-6};
constexpr double kRadToDeg = 180.0 / M_PI;

std::string num(double x) { return ff::fmi::formatNumber(x, 4); }

SE3 eeMhOf(const PlantState& s) {
  SE3 M;
  M.R = Eigen::Map<const Mat3>(s.eeMhR);
  M.p = Vec3(s.eeMhP[0], s.eeMhP[1], s.eeMhP[2]);
  return M;
}

/// "out of tolerance by: distance 0.12 m > 0.05 m" for each limit exceeded.
std::string excess(const GraspError& e, const PlantState& s) {
  std::string text;
  const auto add = [&](const char* what, double value, double limit, double scale,
                       const char* unit) {
    if (value <= limit) return;
    text += std::string(text.empty() ? "" : ", ") + what + " " + num(value * scale) + " " + unit +
            " > " + num(limit * scale) + " " + unit;
  };
  add("distance", e.r, s.captureTolR, 1.0, "m");
  add("angle", e.angle, s.captureTolAngle, kRadToDeg, "deg");
  add("velocity", e.v, s.captureTolV, 1.0, "m/s");
  add("angular velocity", e.w, s.captureTolV, 1.0, "rad/s");
  return text;
}

}  // namespace

Model PlantModel::buildPlantModel() const {
  Model m = buildModel(s.robot, s.target);  // validates the target's numbers in either mode
  if (s.capture) m.payloadPi = s.captured != 0.0 ? Vec10(s.payloadPi) : Vec10::Zero();
  return m;
}

void PlantModel::tryCapture(ff::fmi::Context& ctx, double t) {
  const bool grasp = s.grasp > 0.5;
  const bool command = grasp && !s.graspBefore;
  s.graspBefore = grasp;
  if (!grasp) return;
  const Quat qh(s.handleQuat[0], s.handleQuat[1], s.handleQuat[2], s.handleQuat[3]);
  ff::fmi::checkNorm(ctx, "input handle.quat", "quaternion", qh.norm(), kHandleQuat, 17);
  SE3 oMh;
  oMh.R = qh.normalized().toRotationMatrix();
  oMh.p = Vec3(s.handleR[0], s.handleR[1], s.handleR[2]);
  const Vec3 vh(s.handleTwist[0], s.handleTwist[1], s.handleTwist[2]);
  const Vec3 wh(s.handleTwist[3], s.handleTwist[4], s.handleTwist[5]);
  PlantDynamics& dyn = *dynamics_;
  dyn.evaluate(s.x, inputsOf(s));  // kinematics, M, J and v of the state at t
  const Data& data = dyn.data();
  const GraspError e = graspError(data.oMee, data.nu, oMh, vh, wh);
  if (e.r > s.captureTolR || e.angle > s.captureTolAngle || e.v > s.captureTolV ||
      e.w > s.captureTolV) {
    if (command) {
      s.captureMisses += 1.0;
      ctx.info("plant: grasp at t = " + ff::fmi::formatNumber(t, 6) + " s refused, out of " +
               "tolerance by: " + excess(e, s));
    }
    return;
  }
  // The weld: the target's body twist at the handle and its inertia there (its true numbers).
  const SE3 eeMh = data.oMee.inverse() * oMh;
  Vec6 vt;
  vt << oMh.R.transpose() * vh, oMh.R.transpose() * wh;
  const Mat6 Mt = spatialInertia(s.target.pi());
  const Weld w = weld(data.M, data.J, dyn.v(), Mt, eeMh, vt);
  // Total momentum: the chaser's plus the target's (world, about the origin); the impulse is
  // internal, so it is the momentum after, and the base twist follows from it (DESIGN §4).
  const Vec6 hTarget = actionForce(oMh) * (Mt * vt);
  const int n = s.robot.nj;
  for (int i = 0; i < 6; ++i) {
    s.x[ix::momentum(n) + i] += hTarget[i];
    s.captureImpulse[i] = w.impulse[i];
  }
  for (int i = 0; i < n; ++i) s.x[ix::jointVel(n) + i] = w.vc[6 + i];
  Eigen::Map<Mat3>(s.eeMhR) = eeMh.R;
  for (int i = 0; i < 3; ++i) s.eeMhP[i] = eeMh.p[i];
  const Vec10 pi = payloadAtEe(s.target, eeMh);
  for (int i = 0; i < 10; ++i) s.payloadPi[i] = pi[i];
  s.captured = 1.0;
  s.captureTime = t;
  ctx.info("plant: captured at t = " + ff::fmi::formatNumber(t, 6) +
           " s, impulse |f| = " + num(w.impulse.head<3>().norm()) +
           " N s, |n| = " + num(w.impulse.tail<3>().norm()) + " N m s");
  prepare();  // the model with the target lumped; the state x is kept
  buildSolver();
}

void PlantModel::writeHeld() {
  // The held handle (the end-effector frame before any capture), world.
  const Data& data = dynamics_->data();
  const SE3 oMh = data.oMee * eeMhOf(s);
  const Vec3 w = data.oMee.R * data.nu.tail<3>();
  const Vec3 v = data.oMee.R * data.nu.head<3>() + w.cross(oMh.p - data.oMee.p);
  Quat q(oMh.R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double qc[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 3; ++i) {
    s.heldR[i] = oMh.p[i];
    s.heldTwist[i] = v[i];
    s.heldTwist[3 + i] = w[i];
  }
  for (int i = 0; i < 4; ++i) s.heldQuat[i] = qc[i];
}

}  // namespace ff::plant
