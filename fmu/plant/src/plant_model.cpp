#include "plant_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "integrated_state.hpp"
#include "plant_checks.hpp"

namespace ff::plant {

namespace {

/// q and -q are the same attitude: keep the sign continuous with the last output (out holds
/// it; all zero = none yet, then w >= 0) so that a controller's quaternion error never jumps.
void writeContinuousQuaternion(const ff::dyn::Quat& q, double* out) {
  const double c[4] = {q.w(), q.x(), q.y(), q.z()};
  double dot = 0.0, prev2 = 0.0;
  for (int i = 0; i < 4; ++i) {
    dot += c[i] * out[i];
    prev2 += out[i] * out[i];
  }
  const bool flip = prev2 > 0.5 ? dot < 0.0 : c[0] < 0.0;
  for (int i = 0; i < 4; ++i) out[i] = flip ? -c[i] : c[i];
}

// A single doStep may span many internal steps (a user stepping 20 s at once needs a few
// thousand); the cap only stops a runaway integration with CVODE's own message.
constexpr long kMaxInternalSteps = 200000;
}  // namespace

CvodeIntegrator::Method PlantModel::methodFor(int actuation) {
  // Free-floating dynamics without the servo have no stiff part: Adams with fixed-point
  // iteration needs no Jacobian. The servo adds poles at -K / (joint inertia): BDF + Newton.
  return actuation == kServo ? CvodeIntegrator::Method::Bdf : CvodeIntegrator::Method::Adams;
}

void PlantModel::onReset(ff::fmi::Context&) {
  s.nx = 0;
  dynamics_.reset();
  solver_.reset();
}

void PlantModel::prepare() {
  validateParameters(s);
  try {
    dynamics_ = std::make_unique<PlantDynamics>(ff::dyn::buildModel(s.robot, s.target));
  } catch (const std::invalid_argument& e) {
    throw ff::fmi::Error(toParameterName(e.what()));
  }
  if (initialized()) return;
  dynamics_->initialState(s, s.x);
  s.rng = seedRng(static_cast<std::uint64_t>(static_cast<std::uint32_t>(s.ftSeed)));
  drawNoise();
  s.rhsEvals = 0;
  s.solverSteps = 0;
  for (double& c : s.eeQuat) c = 0.0;  // no previous attitude: start with w >= 0
}

std::unique_ptr<Integrator> PlantModel::defaultIntegrator(const PlantState& s) {
  // Acceleration mode integrates only the base pose and the momentum along the joints' closed
  // form: smooth over a step, time scales of the motion (>= 0.1 s) >> 1 ms. One explicit step
  // of order 4 per communication step is exact to ~1e-13 there (README, method study).
  if (s.actuation == kAcceleration)
    return std::make_unique<ErkIntegrator>(integratedSize(s.actuation), kErkTable, 1);
  return std::make_unique<CvodeIntegrator>(integratedSize(s.actuation), methodFor(s.actuation),
                                           s.rtol, s.atol, kMaxInternalSteps);
}

void PlantModel::buildSolver() { solver_ = factory_ ? factory_(s) : defaultIntegrator(s); }

void PlantModel::exitInitialization(ff::fmi::Context&) {
  s.nx = 0;
  prepare();
  s.nx = PlantDynamics::stateSize(s.actuation);
  buildSolver();
}

void PlantModel::onStateRestored(ff::fmi::Context&) {
  if (!initialized()) {
    dynamics_.reset();
    solver_.reset();
    return;
  }
  prepare();  // the restored State may carry other parameters: rebuild everything derived
  buildSolver();
}

void PlantModel::rhs(double t, const double* z, double* zdot) {
  unpackState(s.actuation, z, xStart_, stepInputs_.qddCmd, t - tStart_, x_);
  dynamics_->rhs(x_, stepInputs_, xdot_);
  packState(s.actuation, xdot_, zdot);
}

void PlantModel::jacobian(double, const double* z, double* dfdx) {
  // Servo mode only: CVODE integrates the full state, z = x.
  dynamics_->servoJacobian(z, stepInputs_.servoGain, dfdx);
}

void PlantModel::doStep(ff::fmi::Context& ctx, double t, double h) {
  if (!initialized()) throw ff::fmi::Error("plant: doStep before exitInitializationMode");
  validateTunables(s);
  stepInputs_ = inputsOf(s);
  std::copy(s.x, s.x + ix::kSizeServo, xStart_);
  tStart_ = t;
  double z[ix::kSizeServo];
  packState(s.actuation, s.x, z);
  Integrator::Stats stats;
  try {
    stats = solver_->advance(*this, t, t + h, z);
  } catch (const std::runtime_error& e) {
    throw ff::fmi::Error(e.what());
  }
  unpackState(s.actuation, z, xStart_, stepInputs_.qddCmd, h, s.x);
  if (!stats.warning.empty()) ctx.warning(stats.warning);
  // The quaternion ODE keeps the norm only to O(rtol): project back at each communication point.
  double norm = 0.0;
  for (int i = 0; i < 4; ++i) norm += s.x[ix::kBaseQuat + i] * s.x[ix::kBaseQuat + i];
  norm = std::sqrt(norm);
  for (int i = 0; i < 4; ++i) s.x[ix::kBaseQuat + i] /= norm;
  s.rhsEvals += static_cast<int>(stats.rhsEvals);
  s.solverSteps += static_cast<int>(stats.steps);
  drawNoise();
}

void PlantModel::drawNoise() {
  // Standard normals; scaled by the (tunable) std parameters when the outputs are written.
  for (int i = 0; i < 6; i += 2) nextNormalPair(s.rng, s.ftNoise[i], s.ftNoise[i + 1]);
}

void PlantModel::updateOutputs(ff::fmi::Context&) {
  if (!initialized()) prepare();  // initialization mode: outputs of the initial state
  writeOutputs();
}

void PlantModel::writeOutputs() {
  using namespace ff::dyn;
  PlantDynamics& dyn = *dynamics_;
  dyn.evaluate(s.x, inputsOf(s));
  const Data& data = dyn.data();
  for (int i = 0; i < kJoints; ++i) {
    s.q[i] = s.x[ix::kJointPos + i];
    s.qd[i] = s.x[ix::kJointVel + i];
  }
  for (int i = 0; i < 3; ++i) {
    s.eeR[i] = data.oMee.p[i];
    s.baseR[i] = s.x[ix::kBasePos + i];
  }
  writeContinuousQuaternion(Quat(data.oMee.R), s.eeQuat);
  double qbNorm = 0.0;
  for (int i = 0; i < 4; ++i) qbNorm += s.x[ix::kBaseQuat + i] * s.x[ix::kBaseQuat + i];
  qbNorm = std::sqrt(qbNorm);
  for (int i = 0; i < 4; ++i) s.baseQuat[i] = s.x[ix::kBaseQuat + i] / qbNorm;
  // F/T sensor (DESIGN §4): f = W(nu, a_e) pi_true + noise.
  const Vec6 f = regressorW(data.nu, data.aee) * dyn.model().payloadPi;
  const double stdev[6] = {s.ftForceStd,  s.ftForceStd,  s.ftForceStd,
                           s.ftTorqueStd, s.ftTorqueStd, s.ftTorqueStd};
  for (int i = 0; i < 6; ++i) {
    s.eeTwist[i] = data.nu[i];
    s.eeAcc[i] = data.aee[i];
    s.baseTwist[i] = dyn.v()[i];
    s.ftWrench[i] = f[i] + stdev[i] * s.ftNoise[i];
    s.momentum[i] = dyn.momentum()[i];
  }
  s.kineticEnergy = dyn.kineticEnergy();
  checkOutputsFinite();
}

void PlantModel::checkOutputsFinite() const {
  // A state that blew up (e.g. an absurd torque) must not reach the master as a silent NaN.
  const struct {
    const char* name;
    const double* values;
    int n;
  } outputs[] = {{"q", s.q, kJoints},
                 {"qd", s.qd, kJoints},
                 {"ee.r", s.eeR, 3},
                 {"ee.quat", s.eeQuat, 4},
                 {"ee.twist", s.eeTwist, 6},
                 {"ee.acc", s.eeAcc, 6},
                 {"base.r", s.baseR, 3},
                 {"base.quat", s.baseQuat, 4},
                 {"base.twist", s.baseTwist, 6},
                 {"ft.wrench", s.ftWrench, 6},
                 {"momentum", s.momentum, 6},
                 {"kinetic_energy", &s.kineticEnergy, 1}};
  for (const auto& out : outputs)
    for (int i = 0; i < out.n; ++i)
      if (!std::isfinite(out.values[i]))
        throw ff::fmi::Error(std::string("plant: output ") + out.name + "[" +
                             std::to_string(i + 1) + "] is not finite");
}

}  // namespace ff::plant

FF_FMI_REGISTER_MODEL(ff::plant::PlantModel, ff::plant::describePlant)
