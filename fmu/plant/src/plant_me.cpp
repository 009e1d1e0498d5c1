// The plant as Model Exchange (DESIGN §19): the importer's integrator moves the continuous
// state that CVODE integrates inside fmi2DoStep in the co-simulation form, x of
// plant_state.hpp (base position, base quaternion, q, qd, the total spatial momentum h and,
// in servo mode, qd_ref), with the same right-hand side, PlantDynamics::rhs. The base twist is
// algebraic in h (an output, base.twist). 13 + 3n states in every mode: qd_ref has derivative
// 0 outside servo mode. No events. At each completed integrator step the base quaternion is
// projected back to unit norm (the co-simulation form does so at each communication point)
// and the limit counters count that step (docs/fmi3.md).
#include <algorithm>
#include <cmath>
#include <freefloat/fmi/registration.hpp>

#include "plant_model.hpp"

namespace ff::plant {
namespace {

// Nominals: the scale of each state for the importer's error control. Positions and angles
// are of order 1 (m, rad); the momentum of the robot and target moving at ~0.1 m/s and
// 0.1 rad/s, the speeds of the Table 4 motion, is of order (total mass) * 0.1 in both parts.
double totalMass() {
  const ff::dyn::RobotParams robot;
  double m = robot.baseMass + ff::dyn::TargetParams{}.mass;
  for (int i = 0; i < robot.nj; ++i) m += robot.linkMass[i];
  return m;
}

void addStates(ff::fmi::ModelDescription& md, const char* name, const char* unit, int n,
               const char* description, double nominal) {
  for (int i = 0; i < n; ++i)
    md.continuousStates.push_back(
        {std::string("x.") + name + "[" + std::to_string(i + 1) + "]", unit, description, nominal});
}

}  // namespace

void declareContinuousStates(ff::fmi::ModelDescription& md, int n) {
  const double h = 0.1 * totalMass();
  addStates(md, "base.r", "m", 3, "State: base position, world", 1.0);
  addStates(md, "base.quat", "", 4,
            "State: base attitude quaternion (w, x, y, z), world <- base; renormalized at "
            "each completed integrator step",
            1.0);
  addStates(md, "q", "rad", n, "State: joint angles", 1.0);
  addStates(md, "qd", "rad/s", n, "State: joint rates", 1.0);
  addStates(md, "momentum.linear", "kg.m/s", 3, "State: total linear momentum, world", h);
  addStates(md, "momentum.angular", "kg.m2/s", 3,
            "State: total angular momentum about the world origin, world", h);
  addStates(md, "qd_ref", "rad/s", n,
            "State: servo velocity reference (servo mode; constant in the other modes)", 1.0);
}

void PlantModel::getContinuousStates(double* x) const {
  std::copy(s.x, s.x + ix::sizeServo(s.robot.nj), x);
}

void PlantModel::setContinuousStates(ff::fmi::Context&, const double* x) {
  std::copy(x, x + ix::sizeServo(s.robot.nj), s.x);
}

void PlantModel::derivatives(ff::fmi::Context&, double, double* dx) {
  // No dynamics before the first initialization (an instance in Error read right away).
  if (!dynamics_) throw ff::fmi::Error("plant: no derivatives before initialization");
  const int m = ix::sizeServo(s.robot.nj);
  std::fill(dx, dx + m, 0.0);
  try {
    dynamics_->rhs(s.x, inputsOf(s), dx);  // stateSize(actuation) entries
  } catch (const std::domain_error& e) {
    throw ff::fmi::Error(std::string("plant: ") + e.what());
  }
}

void PlantModel::completedIntegratorStep(ff::fmi::Context&) {
  if (!dynamics_) throw ff::fmi::Error("plant: no integrator step before initialization");
  double norm = 0.0;
  for (int i = 0; i < 4; ++i) norm += s.x[ix::kBaseQuat + i] * s.x[ix::kBaseQuat + i];
  norm = std::sqrt(norm);
  for (int i = 0; i < 4; ++i) s.x[ix::kBaseQuat + i] /= norm;
  if (dynamics_->exceeded()) ++s.clippedSteps;
  dynamics_->clearExceeded();
  for (int i = 0; i < s.robot.nj; ++i) {
    const double q = s.x[ix::kJointPos + i];
    if (q < s.lower[i] || q > s.upper[i]) {
      ++s.positionSteps;
      break;
    }
  }
}

}  // namespace ff::plant
