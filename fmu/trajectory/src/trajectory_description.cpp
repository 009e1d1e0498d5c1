// The trajectory FMU's variable table (DESIGN §5, §7): modelDescription.xml is generated from
// it.
#include "trajectory_description.hpp"

#include <array>
#include <freefloat/fmi/declarer.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>

namespace ff::traj {
namespace {

using ff::fmi::linearAngular;
using S = TrajectoryState;

constexpr std::array<double, 3> kP0{-0.507806, -0.536343, 0.624681};
constexpr std::array<double, 4> kQuat0{0.192773, -0.116381, -0.232860, 0.946082};
// DESIGN §7: the unit vector from the initial base CoM to the initial target CoM
constexpr std::array<double, 3> kBaseToTarget{-0.457873, -0.507206, 0.730133};

void declareParameters(ff::fmi::Declarer<S>& d) {
  d.enumType({"Shape",
              "Trajectory shape",
              {{"table4", "Table 4 out-and-back line of DESIGN §7"},
               {"minjerk", "minimum-jerk point-to-point move to the goal pose"},
               {"circle", "circle through p0 on a quintic time law"},
               {"approach", "rendezvous with the target's handle, then `after` (DESIGN §17)"}}});
  d.enumeration("shape", &S::shape, "Shape")
      .parameter()
      .description("Trajectory shape")
      .start(kTable4);
  // The same setting as an Integer, for importers that skip Enumeration variables (libcosim):
  // both variables are the one State field, so either sets it.
  d.integer("shape_code", &S::shape)
      .parameter()
      .description(
          "Trajectory shape as an Integer (same setting as shape): 1 = table4, 2 = minjerk, "
          "3 = circle, 4 = approach")
      .start(kTable4);
  d.real("t_start", &S::t_start)
      .parameter()
      .unit("s")
      .description("Time at which the motion starts")
      .start(0.0);
  d.real("p0", &S::p0)
      .parameter()
      .unit("m")
      .description("Start position, world (all shapes)")
      .start(kP0);
  d.real("quat0", &S::quat0)
      .parameter()
      .description("Start attitude (w, x, y, z), world <- ee (all shapes)")
      .start(kQuat0);
  d.real("A", &S::A).parameter().unit("m").description("Table 4: amplitude").start(0.3);
  d.real("n", &S::n).parameter().description("Table 4: number of out-and-back cycles").start(4.0);
  d.real("T", &S::T).parameter().unit("s").description("Table 4: duration").start(20.0);
  d.real("u", &S::u)
      .parameter()
      .description("Table 4: direction (normalized)")
      .start(kBaseToTarget);
  d.real("goal.r", &S::goal_r)
      .parameter()
      .unit("m")
      .description("minjerk: goal position, world")
      .start(std::array<double, 3>{-0.45, -0.45, 0.70});
  d.real("goal.quat", &S::goal_quat)
      .parameter()
      .description("minjerk: goal attitude (w, x, y, z)")
      .start(kQuat0);
  d.real("duration", &S::duration)
      .parameter()
      .unit("s")
      .description("minjerk: duration of the move")
      .start(10.0);
  d.real("circle.radius", &S::circle_radius)
      .parameter()
      .unit("m")
      .description("circle: radius")
      .start(0.05);
  d.real("circle.normal", &S::circle_normal)
      .parameter()
      .description("circle: plane normal (normalized)")
      .start(kBaseToTarget);
  d.real("circle.dir", &S::circle_dir)
      .parameter()
      .description("circle: direction from p0 to the centre (made orthogonal to the normal)")
      .start(std::array<double, 3>{0.0, 0.0, 1.0});
  d.real("circle.turns", &S::circle_turns)
      .parameter()
      .description("circle: number of turns")
      .start(1.0);
  d.real("circle.duration", &S::circle_duration)
      .parameter()
      .unit("s")
      .description("circle: duration")
      .start(20.0);
}

// DESIGN §17. The closing speeds are the chapter's scale of motion (Table 4 moves at up to
// 0.06 m/s); the tolerances lie inside the plant's capture tolerances (2 cm, 5 deg), so that
// a reference on the handle leaves the controller's tracking error as the margin.
void declareApproach(ff::fmi::Declarer<S>& d) {
  d.real("approach.gain", &S::approach_gain)
      .parameter()
      .unit("1/s")
      .description("approach: rate lambda at which the closing errors decay")
      .start(0.5);
  d.real("approach.v_max", &S::approach_v_max)
      .parameter()
      .unit("m/s")
      .description("approach: largest closing speed relative to the handle")
      .start(0.05);
  d.real("approach.w_max", &S::approach_w_max)
      .parameter()
      .unit("rad/s")
      .displayUnit("deg/s")
      .description("approach: largest closing angular speed relative to the handle")
      .start(0.05);
  d.real("approach.ramp", &S::approach_ramp)
      .parameter()
      .unit("s")
      .description("approach: time to come up to speed (quintic)")
      .start(2.0);
  d.real("approach.tol_r", &S::approach_tol_r)
      .parameter()
      .unit("m")
      .description("approach: grasp raised when the reference is this close to the handle")
      .start(0.002);
  d.real("approach.tol_angle", &S::approach_tol_angle)
      .parameter()
      .unit("rad")
      .displayUnit("deg")
      .description("approach: ... and its axes this close to the handle's")
      .start(0.5 * 3.14159265358979323846 / 180.0);
  // The detumble: the held target's twist at the capture (2.5 cm/s and 2.7 deg/s in the
  // chapter's scenario) brought to rest before `after`, within a sixteenth of Table 4's peak
  // acceleration (0.8 m/s2): at most 4.4 N on the chapter's 87.5 kg; there 1.75 s, under 1 N.
  d.boolean("approach.detumble", &S::approach_detumble)
      .parameter()
      .description(
          "approach: after the capture, bring the reference from the twist it has to rest "
          "(bounded acceleration) before `after`; false: `after` at once")
      .start(1.0);
  d.real("approach.brake_acc", &S::approach_brake_acc)
      .parameter()
      .unit("m/s2")
      .description("approach: largest linear acceleration of the detumble")
      .start(0.05);
  d.real("approach.brake_alpha", &S::approach_brake_alpha)
      .parameter()
      .unit("rad/s2")
      .displayUnit("deg/s2")
      .description("approach: largest angular acceleration of the detumble")
      .start(0.05);
  d.enumType({"After",
              "What the approach does after the capture",
              {{"hold", "hold the pose of the capture"},
               {"table4", "the Table 4 motion (A, n, T, u) from the pose of the capture"}}});
  d.enumeration("after", &S::after, "After")
      .parameter()
      .description("approach: after the capture")
      .start(kHold);
  d.integer("after_code", &S::after)
      .parameter()
      .description(
          "approach: after the capture, as an Integer (same as after): 1 = hold, "
          "2 = table4")
      .start(kHold);
  d.real("handle.r", &S::handle_r)
      .input()
      .unit("m")
      .description("approach: the target's handle position, world");
  d.real("handle.quat", &S::handle_quat)
      .input()
      .description("approach: the handle's attitude (w, x, y, z), world <- handle")
      .start(std::array<double, 4>{1, 0, 0, 0});
  d.real("handle.twist", &S::handle_twist)
      .input()
      .units(linearAngular("m/s", "rad/s"))
      .description("approach: the handle's twist (origin velocity, angular velocity), world");
  d.real("captured", &S::captured)
      .input()
      .variability(ff::fmi::Variability::Discrete)
      .description("approach: the plant's captured (1: held, then `after`)")
      .start(0.0);
  // Zero by default: a detumble that finds them unconnected is an error naming ee.quat.
  d.real("ee.r", &S::ee_r)
      .input()
      .unit("m")
      .description("approach: the end-effector's position, world (the detumble starts there)");
  d.real("ee.quat", &S::ee_quat)
      .input()
      .description("approach: the end-effector's attitude (w, x, y, z), world <- end-effector");
  d.real("ee.twist", &S::ee_twist)
      .input()
      .units(linearAngular("m/s", "rad/s"))
      .description("approach: the end-effector's body twist (R^T dp/dt, R^T w)");
}

ff::fmi::ModelDescription describeTrajectory() {
  ff::fmi::ModelDescription md;
  md.modelName = "trajectory";
  md.description =
      "FreeFloat desired end-effector trajectory (Table 4, minimum jerk, circle; approach to a "
      "target's handle and detumble)";
  md.defaultExperiment = ff::fmi::kTable4Experiment;
  ff::fmi::Declarer<S> d(md);
  declareParameters(d);
  declareApproach(d);
  d.real("ref.r", &S::ref_r).output().unit("m").description("Desired ee position, world");
  d.real("ref.quat", &S::ref_quat)
      .output()
      .description("Desired ee attitude (w, x, y, z), world <- ee");
  d.real("ref.twist", &S::ref_twist)
      .output()
      .units(linearAngular("m/s", "rad/s"))
      .description("Desired (pdot, omega), world");
  d.real("ref.acc", &S::ref_acc)
      .output()
      .units(linearAngular("m/s2", "rad/s2"))
      .description("Desired (pddot, omegadot), world");
  d.real("grasp", &S::grasp)
      .output()
      .variability(ff::fmi::Variability::Discrete)
      .description("approach: grasp command for the plant (1 = close; 0 or 1, Real)");
  // The approach's reference twist and acceleration follow the handle at the same instant (its
  // pose is the state reached); the other shapes have no input (declared on the union).
  for (const char* out : {"ref.twist", "ref.acc", "grasp"})
    d.feedthrough(out, {"handle.r", "handle.quat", "handle.twist", "captured", "ee.r", "ee.quat",
                        "ee.twist"});
  // ... and at the point where captured rises the pose is the end-effector's (the detumble).
  for (const char* out : {"ref.r", "ref.quat"})
    d.feedthrough(out, {"captured", "ee.r", "ee.quat", "ee.twist"});
  return md;
}

}  // namespace

const ff::fmi::ModelDescription& trajectoryTable() {
  static const ff::fmi::ModelDescription md = describeTrajectory();
  return md;
}

}  // namespace ff::traj
