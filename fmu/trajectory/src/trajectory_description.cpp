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
               {"circle", "circle through p0 on a quintic time law"}}});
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
          "3 = circle")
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

ff::fmi::ModelDescription describeTrajectory() {
  ff::fmi::ModelDescription md;
  md.modelName = "trajectory";
  md.description = "FreeFloat desired end-effector trajectory (Table 4, minimum jerk, circle)";
  md.defaultExperiment = ff::fmi::kTable4Experiment;
  ff::fmi::Declarer<S> d(md);
  declareParameters(d);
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
  return md;  // no inputs, so no feedthrough to declare
}

}  // namespace

const ff::fmi::ModelDescription& trajectoryTable() {
  static const ff::fmi::ModelDescription md = describeTrajectory();
  return md;
}

}  // namespace ff::traj
