// Trajectory FMU: the desired end-effector pose, twist and acceleration (DESIGN §5, §7).
// No inputs; the outputs are the reference at the instance time (t0 after initialization,
// t + h after doStep(t, h)).
#include <freefloat/fmi/registration.hpp>
#include <string>

#include "approach.hpp"
#include "shapes.hpp"
#include "trajectory_checks.hpp"
#include "trajectory_description.hpp"

namespace {

using ff::traj::kApproach;
using ff::traj::kCircle;
using ff::traj::kMinJerk;
using ff::traj::kTable4;
using ff::traj::Quat;
using ff::traj::TrajectoryState;
using ff::traj::trajectoryTable;
using ff::traj::Vec3;

class TrajectoryModel : public ff::fmi::ModelT<TrajectoryState> {
 public:
  void enterInitialization(ff::fmi::Context&, double startTime) override {
    s.time = s.lastTime = startTime;
  }
  void exitInitialization(ff::fmi::Context& ctx) override;
  void doStep(ff::fmi::Context&, double t, double h) override;
  void updateOutputs(ff::fmi::Context&) override;

 private:
  ff::traj::Sample evaluate() const;
  /// approach (DESIGN §17): the handle of the inputs, the reference at the instance time (the
  /// approach's, or after the capture `after`'s), whether the grasp is (to be) raised.
  ff::traj::Handle handle() const;
  ff::traj::Sample approachSample(bool& inside) const;
  /// The detumble of the capture: latched, or (at the point where captured rose, before the
  /// step that latches it) from the end-effector's pose and twist of that point.
  ff::traj::Detumble detumbleFromCapture() const;
};

void TrajectoryModel::exitInitialization(ff::fmi::Context& ctx) {
  using namespace ff::traj;
  requireFiniteParameters(trajectoryTable(), &s);
  if (s.shape < kTable4 || s.shape > kApproach)
    throw ff::fmi::Error("parameter 'shape' = " + std::to_string(s.shape) +
                         " is not one of table4 (1), minjerk (2), circle (3), approach (4)");
  normalizedQuaternion(ctx, "quat0", s.quat0, s.q0n);
  if (s.shape == kApproach) {
    requirePositive("approach.gain", s.approach_gain);
    requirePositive("approach.v_max", s.approach_v_max);
    requirePositive("approach.w_max", s.approach_w_max);
    requirePositive("approach.ramp", s.approach_ramp);
    requirePositive("approach.tol_r", s.approach_tol_r);
    requirePositive("approach.tol_angle", s.approach_tol_angle);
    if (s.approach_detumble) {
      requirePositive("approach.brake_acc", s.approach_brake_acc);
      requirePositive("approach.brake_alpha", s.approach_brake_alpha);
    }
    if (s.after != ff::traj::kHold && s.after != ff::traj::kAfterTable4)
      throw ff::fmi::Error("parameter 'after' = " + std::to_string(s.after) +
                           " is not one of hold (1), table4 (2)");
    if (s.after == ff::traj::kAfterTable4) {
      requirePositive("T", s.T);
      normalizedDirection(ctx, "u", s.u, s.un);
    }
    // The reference starts at the start pose, nothing raised or latched.
    for (int i = 0; i < 3; ++i) s.pd[i] = s.p0[i];
    for (int i = 0; i < 4; ++i) s.qd[i] = s.q0n[i];
    for (int i = 0; i < 6; ++i) s.handleRate[i] = 0.0;
    s.haveLastTwist = s.raised = s.latched = 0;
    s.grasp = 0.0;
  } else if (s.shape == kTable4) {
    requirePositive("T", s.T);
    normalizedDirection(ctx, "u", s.u, s.un);
  } else if (s.shape == kMinJerk) {
    requirePositive("duration", s.duration);
    normalizedQuaternion(ctx, "goal.quat", s.goal_quat, s.q1n);
  } else {
    requirePositive("circle.duration", s.circle_duration);
    requirePositive("circle.radius", s.circle_radius);
    circlePlane(ctx, s.circle_normal, s.circle_dir, s.e3, s.e1);
  }
}

namespace {
Vec3 vec(const double* x) { return Vec3(x[0], x[1], x[2]); }
Quat quat(const double* x) { return Quat(x[0], x[1], x[2], x[3]); }
/// Writes q as (w, x, y, z), the order of every quaternion of the table.
void store(double* x, const Quat& q) {
  x[0] = q.w();
  x[1] = q.x();
  x[2] = q.y();
  x[3] = q.z();
}
/// Writes a twist or acceleration as (linear, angular).
void store(double* x, const Vec3& linear, const Vec3& angular) {
  for (int i = 0; i < 3; ++i) {
    x[i] = linear[i];
    x[3 + i] = angular[i];
  }
}
}  // namespace

ff::traj::Detumble TrajectoryModel::detumbleFromCapture() const {
  ff::traj::Detumble d;
  if (s.latched) {
    d.p = vec(s.pc);
    d.q = quat(s.qc);
    d.v = vec(s.twistC);
    d.w = vec(s.twistC + 3);
    d.duration = s.tBrake;
    return d;
  }
  if (!s.approach_detumble) {  // at rest at once, at the reference's pose: `after` starts there
    d.p = vec(s.pd);
    d.q = quat(s.qd);
    return d;
  }
  // The end-effector's pose and twist at the point where captured rose (the plant's outputs of
  // that point in any master): the held target moves with it, the reference starts there.
  const Quat q = quat(s.ee_quat);
  if (!(q.norm() > 1e-9))
    throw ff::fmi::Error("input ee.quat is not a rotation (norm " + std::to_string(q.norm()) +
                         "): approach.detumble starts from the end-effector's pose at the "
                         "capture; connect the plant's ee.r, ee.quat, ee.twist");
  d.p = vec(s.ee_r);
  d.q = q.normalized();
  d.v = d.q * vec(s.ee_twist);  // body -> world
  d.w = d.q * vec(s.ee_twist + 3);
  d.duration = ff::traj::detumbleDuration(d.v, d.w, s.approach_brake_acc, s.approach_brake_alpha);
  return d;
}

ff::traj::Handle TrajectoryModel::handle() const {
  ff::traj::Handle hd;
  hd.p = vec(s.handle_r);
  const Quat q = quat(s.handle_quat);
  if (!(q.norm() > 1e-9))
    throw ff::fmi::Error("input handle.quat is not a rotation (norm " + std::to_string(q.norm()) +
                         ")");
  hd.q = q.normalized();
  hd.v = vec(s.handle_twist);
  hd.w = vec(s.handle_twist + 3);
  // The rates of the last step (held until the next), so that the reference is the same
  // whether a master sets new inputs before it reads the outputs (Gauss-Seidel) or not (Jacobi).
  hd.a = vec(s.handleRate);
  hd.dw = vec(s.handleRate + 3);
  return hd;
}

ff::traj::Sample TrajectoryModel::approachSample(bool& inside) const {
  inside = false;
  if (s.latched || s.captured > 0.5) {
    // After the capture: the detumble from the end-effector's pose and twist at the point
    // where captured rose, then `after` from the pose where it comes to rest.
    const ff::traj::Detumble d = detumbleFromCapture();
    const double t = s.time - (s.latched ? s.tCapture : s.time);
    if (s.after == ff::traj::kAfterTable4 && t > d.duration) {
      const ff::traj::Sample rest = ff::traj::detumble(d, d.duration);
      return ff::traj::table4({rest.p, rest.q, vec(s.un), s.A, s.n, s.T}, t - d.duration);
    }
    return ff::traj::detumble(d, t);  // hold: at rest from d.duration on
  }
  const ff::traj::Handle hd = handle();
  const ff::traj::Approach c{s.approach_gain, s.approach_v_max, s.approach_w_max, s.approach_ramp};
  const double t = s.time - s.t_start;
  const ff::traj::PoseError e = ff::traj::poseError(hd, vec(s.pd), quat(s.qd));
  inside = t >= s.approach_ramp && e.r <= s.approach_tol_r && e.angle <= s.approach_tol_angle;
  return ff::traj::approach(c, hd, vec(s.pd), quat(s.qd), t);
}

void TrajectoryModel::doStep(ff::fmi::Context&, double t, double h) {
  if (s.shape == kApproach) {
    if (!s.latched && s.captured > 0.5) {
      const ff::traj::Detumble d = detumbleFromCapture();
      for (int i = 0; i < 3; ++i) s.pc[i] = d.p[i];
      store(s.twistC, d.v, d.w);
      store(s.qc, d.q);
      s.tBrake = d.duration;
      s.tCapture = t;
      s.latched = 1;
    }
    if (!s.latched) {
      // The handle's rates over the step that ended at t: backward difference of its twist.
      const double dt = s.time - s.lastTime;
      for (int i = 0; i < 6; ++i)
        s.handleRate[i] =
            s.haveLastTwist && dt > 0.0 ? (s.handle_twist[i] - s.lastTwist[i]) / dt : 0.0;
      bool inside = false;
      const ff::traj::Sample now = approachSample(inside);
      if (inside) s.raised = 1;
      Vec3 pd = vec(s.pd);
      Quat qd = quat(s.qd);
      ff::traj::advance(now, h, pd, qd);
      for (int i = 0; i < 3; ++i) s.pd[i] = pd[i];
      store(s.qd, qd);
      for (int i = 0; i < 6; ++i) s.lastTwist[i] = s.handle_twist[i];
      s.haveLastTwist = 1;
    }
  }
  s.lastTime = t;
  s.time = t + h;
}

ff::traj::Sample TrajectoryModel::evaluate() const {
  const double t = s.time - s.t_start;
  if (s.shape == kMinJerk)
    return ff::traj::minJerk({vec(s.p0), vec(s.goal_r), quat(s.q0n), quat(s.q1n), s.duration}, t);
  if (s.shape == kCircle)
    return ff::traj::circle({vec(s.p0), quat(s.q0n), vec(s.e1), vec(s.e3), s.circle_radius,
                             s.circle_turns, s.circle_duration},
                            t);
  return ff::traj::table4({vec(s.p0), quat(s.q0n), vec(s.un), s.A, s.n, s.T}, t);
}

void TrajectoryModel::updateOutputs(ff::fmi::Context&) {
  bool inside = false;
  const ff::traj::Sample r = s.shape == kApproach ? approachSample(inside) : evaluate();
  s.grasp = (s.shape == kApproach && (s.raised || inside || s.latched)) ? 1.0 : 0.0;
  for (int i = 0; i < 3; ++i) s.ref_r[i] = r.p[i];
  store(s.ref_twist, r.v, r.w);
  store(s.ref_acc, r.a, r.dw);
  store(s.ref_quat, r.q);
}

}  // namespace

FF_FMI_REGISTER_MODEL(TrajectoryModel, trajectoryTable)
