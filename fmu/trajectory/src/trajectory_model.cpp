// Trajectory FMU: the desired end-effector pose, twist and acceleration (DESIGN §5, §7).
// No inputs; the outputs are the reference at the instance time (t0 after initialization,
// t + h after doStep(t, h)).
#include <array>
#include <cmath>
#include <freefloat/fmi/model.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>
#include <string>

#include "checks.hpp"
#include "shapes.hpp"

namespace {

using ff::fmi::Causality;
using ff::fmi::linearAngular;
using ff::fmi::Variability;
using ff::traj::Quat;
using ff::traj::Vec3;

enum Shape { kTable4 = 1, kMinJerk = 2, kCircle = 3 };

struct TrajectoryState {
  // parameters
  int shape = kTable4;
  double t_start = 0.0;
  double A = 0.0, n = 0.0, T = 1.0;
  double u[3] = {}, p0[3] = {}, quat0[4] = {};
  double goal_r[3] = {}, goal_quat[4] = {}, duration = 1.0;
  double circle_radius = 0.0, circle_normal[3] = {}, circle_dir[3] = {};
  double circle_turns = 1.0, circle_duration = 1.0;
  // outputs
  double ref_r[3] = {}, ref_quat[4] = {}, ref_twist[6] = {}, ref_acc[6] = {};
  // derived at initialization (kept here so that a restored FMU state is complete)
  double time = 0.0;
  double q0n[4] = {}, q1n[4] = {}, un[3] = {}, e1[3] = {}, e3[3] = {};
};
using S = TrajectoryState;

constexpr std::array<double, 3> kP0{-0.507806, -0.536343, 0.624681};
constexpr std::array<double, 4> kQuat0{0.192773, -0.116381, -0.232860, 0.946082};
// DESIGN §7: the unit vector from the initial base CoM to the initial target CoM
constexpr std::array<double, 3> kBaseToTarget{-0.457873, -0.507206, 0.730133};

void declareParameters(ff::fmi::Declarer<S>& d) {
  const auto P = Causality::Parameter;
  const auto F = Variability::Fixed;
  d.enumType({"Shape",
              "Trajectory shape",
              {{"table4", "Table 4 out-and-back line of DESIGN §7"},
               {"minjerk", "minimum-jerk point-to-point move to the goal pose"},
               {"circle", "circle through p0 on a quintic time law"}}});
  d.enumeration("shape", &S::shape, "Shape", P, F, "Trajectory shape", kTable4);
  d.real("t_start", &S::t_start, P, F, "s", "Time at which the motion starts", 0.0);
  d.real("p0", &S::p0, P, F, "m", "Start position, world (all shapes)", kP0);
  d.real("quat0", &S::quat0, P, F, "", "Start attitude (w, x, y, z), world <- ee (all shapes)",
         kQuat0);
  d.real("A", &S::A, P, F, "m", "Table 4: amplitude", 0.3);
  d.real("n", &S::n, P, F, "", "Table 4: number of out-and-back cycles", 4.0);
  d.real("T", &S::T, P, F, "s", "Table 4: duration", 20.0);
  d.real("u", &S::u, P, F, "", "Table 4: direction (normalized)", kBaseToTarget);
  d.real("goal.r", &S::goal_r, P, F, "m", "minjerk: goal position, world",
         std::array<double, 3>{-0.45, -0.45, 0.70});
  d.real("goal.quat", &S::goal_quat, P, F, "", "minjerk: goal attitude (w, x, y, z)", kQuat0);
  d.real("duration", &S::duration, P, F, "s", "minjerk: duration of the move", 10.0);
  d.real("circle.radius", &S::circle_radius, P, F, "m", "circle: radius", 0.05);
  d.real("circle.normal", &S::circle_normal, P, F, "", "circle: plane normal (normalized)",
         kBaseToTarget);
  d.real("circle.dir", &S::circle_dir, P, F, "",
         "circle: direction from p0 to the centre (made orthogonal to the normal)",
         std::array<double, 3>{0.0, 0.0, 1.0});
  d.real("circle.turns", &S::circle_turns, P, F, "", "circle: number of turns", 1.0);
  d.real("circle.duration", &S::circle_duration, P, F, "s", "circle: duration", 20.0);
}

ff::fmi::ModelDescription describeTrajectory() {
  ff::fmi::ModelDescription md;
  md.modelName = "trajectory";
  md.description = "FreeFloat desired end-effector trajectory (Table 4, minimum jerk, circle)";
  md.defaultExperiment = {0.0, 20.0, 1e-3, 0.0};
  ff::fmi::Declarer<S> d(md);
  declareParameters(d);
  const auto O = Causality::Output;
  const auto C = Variability::Continuous;
  d.real("ref.r", &S::ref_r, O, C, "m", "Desired ee position, world", std::array<double, 3>{});
  d.real("ref.quat", &S::ref_quat, O, C, "", "Desired ee attitude (w, x, y, z), world <- ee",
         std::array<double, 4>{});
  d.real("ref.twist", &S::ref_twist)
      .output()
      .units(linearAngular("m/s", "rad/s"))
      .description("Desired (pdot, omega), world");
  d.real("ref.acc", &S::ref_acc)
      .output()
      .units(linearAngular("m/s2", "rad/s2"))
      .description("Desired (pddot, omegadot), world");
  return md;  // no inputs, so no feedthrough to declare
}

/// The table, built once (also where the FMI layer is not linked: bench/monolithic.cpp).
const ff::fmi::ModelDescription& trajectoryTable() {
  static const ff::fmi::ModelDescription md = describeTrajectory();
  return md;
}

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
