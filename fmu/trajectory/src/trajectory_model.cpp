// Trajectory FMU: the desired end-effector pose, twist and acceleration (DESIGN §5, §7).
// No inputs; the outputs are the reference at the instance time (t0 after initialization,
// t + h after doStep(t, h)).
#include <freefloat/fmi/registration.hpp>
#include <string>

#include "shapes.hpp"
#include "trajectory_checks.hpp"
#include "trajectory_description.hpp"

namespace {

using ff::traj::kCircle;
using ff::traj::kMinJerk;
using ff::traj::kTable4;
using ff::traj::Quat;
using ff::traj::TrajectoryState;
using ff::traj::trajectoryTable;
using ff::traj::Vec3;

class TrajectoryModel : public ff::fmi::ModelT<TrajectoryState> {
 public:
  void enterInitialization(ff::fmi::Context&, double startTime) override { s.time = startTime; }
  void exitInitialization(ff::fmi::Context& ctx) override;
  void doStep(ff::fmi::Context&, double t, double h) override { s.time = t + h; }
  void updateOutputs(ff::fmi::Context&) override;

 private:
  ff::traj::Sample evaluate() const;
};

void TrajectoryModel::exitInitialization(ff::fmi::Context& ctx) {
  using namespace ff::traj;
  requireFiniteParameters(trajectoryTable(), &s);
  if (s.shape < kTable4 || s.shape > kCircle)
    throw ff::fmi::Error("parameter 'shape' = " + std::to_string(s.shape) +
                         " is not one of table4 (1), minjerk (2), circle (3)");
  normalizedQuaternion(ctx, "quat0", s.quat0, s.q0n);
  if (s.shape == kTable4) {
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

ff::traj::Sample TrajectoryModel::evaluate() const {
  const auto vec = [](const double* x) { return Vec3(x[0], x[1], x[2]); };
  const auto quat = [](const double* x) { return Quat(x[0], x[1], x[2], x[3]); };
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
  const ff::traj::Sample r = evaluate();
  for (int i = 0; i < 3; ++i) {
    s.ref_r[i] = r.p[i];
    s.ref_twist[i] = r.v[i];
    s.ref_twist[3 + i] = r.w[i];
    s.ref_acc[i] = r.a[i];
    s.ref_acc[3 + i] = r.dw[i];
  }
  s.ref_quat[0] = r.q.w();
  s.ref_quat[1] = r.q.x();
  s.ref_quat[2] = r.q.y();
  s.ref_quat[3] = r.q.z();
}

}  // namespace

FF_FMI_REGISTER_MODEL(TrajectoryModel, trajectoryTable)
