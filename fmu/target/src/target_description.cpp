// The target FMU's variable table (DESIGN §17): modelDescription.xml is generated from it.
#include "target_description.hpp"

#include <array>
#include <freefloat/fmi/declarer.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>

namespace ff::target {
namespace {

using ff::fmi::linearAngular;
using S = TargetState;

// The chapter's target (DESIGN §2) with its body frame at its CoM, in the axes of the
// end-effector at q0: its handle 0.5 m below the CoM along z, so that in the handle frame the
// CoM is at (0, 0, 0.5) and the inertia is the plant's target.inertia. The initial pose is the
// capture scenario's start (DESIGN §17): the handle 0.2 m below (world z) the end-effector at
// q0 (DESIGN §2 reference values), at rest; `freefloat fmus` places it the same way relative
// to another robot's end-effector.
constexpr std::array<double, 3> kCom0{-0.662800, -0.734212, 0.856913};
constexpr std::array<double, 4> kQuat0{0.192773, -0.116381, -0.232860, 0.946082};

void declareParameters(ff::fmi::Declarer<S>& d) {
  d.real("mass", &S::mass).parameter().unit("kg").description("Target mass").start(87.5);
  d.real("com", &S::com)
      .parameter()
      .unit("m")
      .description("CoM in the target's body frame")
      .start(0.0);
  d.real("inertia", &S::inertia)
      .parameter()
      .unit("kg.m2")
      .description("Inertia about the CoM, body axes (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz)")
      .start(std::array<double, 6>{11.25, 12.5, 12.5, 0, 0, 0});
  d.real("handle.xyz", &S::handleXyz)
      .parameter()
      .unit("m")
      .description("Handle (grasp frame) origin in the body frame")
      .start(std::array<double, 3>{0, 0, -0.5});
  d.real("handle.rpy", &S::handleRpy)
      .parameter()
      .unit("rad")
      .displayUnit("deg")
      .description("Handle axes in the body frame, R = Rx(roll) Ry(pitch) Rz(yaw)")
      .start(0.0);
  d.real("r0", &S::r0)
      .parameter()
      .unit("m")
      .description("Initial position of the body frame's origin, world")
      .start(kCom0);
  d.real("quat0", &S::quat0)
      .parameter()
      .description("Initial attitude (w, x, y, z), world <- body (normalized)")
      .start(kQuat0);
  d.real("v0", &S::v0)
      .parameter()
      .unit("m/s")
      .description("Initial velocity of the body frame's origin, world")
      .start(0.0);
  d.real("w0", &S::w0)
      .parameter()
      .unit("rad/s")
      .displayUnit("deg/s")
      .description("Initial angular velocity, world")
      .start(0.0);
  d.real("rtol", &S::rtol)
      .parameter()
      .description("Local error per explicit step of the attitude (sets the step count)")
      .start(1e-13);
}

void declareInputs(ff::fmi::Declarer<S>& d) {
  // Boolean in meaning, Real in type, as the plant's `captured` that feeds it (DESIGN §17).
  d.real("attached", &S::attached)
      .input()
      .variability(ff::fmi::Variability::Discrete)
      .description("Held by the plant (its captured; > 0.5): the target follows held.*")
      .start(0.0);
  d.real("held.r", &S::heldR).input().unit("m").description("Held handle position, world");
  d.real("held.quat", &S::heldQuat)
      .input()
      .description("Held handle attitude (w, x, y, z), world <- handle")
      .start(std::array<double, 4>{1, 0, 0, 0});
  d.real("held.twist", &S::heldTwist)
      .input()
      .units(linearAngular("m/s", "rad/s"))
      .description("Held handle twist (linear velocity of its origin, angular), world");
}

void declareOutputs(ff::fmi::Declarer<S>& d) {
  const auto twist = linearAngular("m/s", "rad/s");
  d.real("target.r", &S::targetR).output().unit("m").description("Body frame origin, world");
  d.real("target.quat", &S::targetQuat).output().description("Attitude, world <- body");
  d.real("target.twist", &S::targetTwist)
      .output()
      .units(twist)
      .description("Twist of the body frame (origin velocity, angular), world");
  d.real("handle.r", &S::handleR).output().unit("m").description("Handle origin, world");
  d.real("handle.quat", &S::handleQuat).output().description("Handle attitude, world <- handle");
  d.real("handle.twist", &S::handleTwist)
      .output()
      .units(twist)
      .description("Handle twist (origin velocity, angular), world");
  d.real("momentum", &S::momentum)
      .output()
      .units(linearAngular("kg.m/s", "kg.m2/s"))
      .description("Momentum (linear, angular about the world origin), world");
  d.real("kinetic_energy", &S::kineticEnergy).output().unit("J").description("Kinetic energy");
  d.integer("solver.steps", &S::steps)
      .causality(ff::fmi::Causality::Local)
      .variability(ff::fmi::Variability::Discrete)
      .description("Explicit Runge-Kutta steps taken so far");
}

ff::fmi::ModelDescription describeTarget() {
  ff::fmi::ModelDescription md;
  md.modelName = "target";
  md.description = "FreeFloat target spacecraft: a torque-free rigid body with a handle";
  md.defaultExperiment = ff::fmi::kTable4Experiment;
  ff::fmi::Declarer<S> d(md);
  declareParameters(d);
  declareInputs(d);
  declareOutputs(d);
  // Attached, every output is the held pose's: declared on the union over both cases.
  for (const char* out : {"target.r", "target.quat", "target.twist", "handle.r", "handle.quat",
                          "handle.twist", "momentum", "kinetic_energy"})
    d.feedthrough(out, {"attached", "held.r", "held.quat", "held.twist"});
  return md;
}

}  // namespace

const ff::fmi::ModelDescription& targetTable() {
  static const ff::fmi::ModelDescription md = describeTarget();
  return md;
}

}  // namespace ff::target
