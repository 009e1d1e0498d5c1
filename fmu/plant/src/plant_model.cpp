#include "plant_model.hpp"

#include <algorithm>
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <freefloat/fmi/registration.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <stdexcept>
#include <string>

#include "capture.hpp"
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

// The work CVODE may spend on one communication step of h seconds. A smooth 1 ms step takes
// a few internal steps (bench/bench_plant.py; solver.steps), a user stepping 20 s at once a few
// thousand. An absurd but finite input (qdd_cmd = -1e20, a 1e89 base wrench) makes CVODE shrink
// its step without end: with a fixed cap of 200 000 one 1 ms step took 1-2 s to fail. This
// budget grows with h (5 internal steps per simulated ms) on top of a floor of 500, so such a
// step fails after at most ~500 internal steps (milliseconds); it stops growing at h = 20 s
// (100 500 steps, ~1 s), so that an absurd h (1e20 s) cannot run for hours either.
constexpr long kMinInternalSteps = 500;
constexpr double kInternalStepsPerSecond = 5000.0;
constexpr double kMaxBudgetedSeconds = 20.0;

long stepBudget(double h) {
  return kMinInternalSteps +
         static_cast<long>(std::min(h, kMaxBudgetedSeconds) * kInternalStepsPerSecond);
}

/// Equal explicit steps that acceleration mode needs over h: a step of order 4 drops the
/// fifth Taylor term, so a rotation by `turn` over it errs by about turn^5 / 5!; it meets rtol
/// while the joints turn less than (5! rtol)^(1/5) per step (6.4e-3 rad at rtol = 1e-13; the
/// Table 4 motion turns ~1e-3 rad per 1 ms). Exact joint travel of the closed form, bounded.
long explicitSteps(const PlantState& s, double h) {
  double travel = 0.0;
  const int nj = s.robot.nj;
  for (int i = 0; i < nj; ++i)
    travel = std::max(
        travel, std::abs(s.x[ix::jointVel(nj) + i]) * h + 0.5 * std::abs(s.qddCmd[i]) * h * h);
  const double perStep = std::pow(120.0 * s.rtol, 0.2);
  const double n = std::ceil(travel / perStep);
  return n >= 1e15 || !(n == n) ? 1000000000000000L : std::max(1L, static_cast<long>(n));
}

/// "qdd_cmd[5] = -1e+20": the input of largest magnitude among those the mode uses, so that a
/// failed step names the value that most likely made it fail.
std::string largestInput(const PlantState& s) {
  struct Port {
    const char* name;
    const double* v;
    int n;
    bool used;
  };
  const Port ports[] = {{"qdd_cmd", s.qddCmd, s.robot.nj, s.actuation != kTorque},
                        {"tau", s.tau, s.robot.nj, s.actuation != kAcceleration},
                        {"base_wrench", s.baseWrench, 6, true}};
  std::string name = "none";
  double largest = -1.0, value = 0.0;
  for (const Port& p : ports)
    for (int i = 0; p.used && i < p.n; ++i)
      if (std::fabs(p.v[i]) > largest) {
        largest = std::fabs(p.v[i]);
        value = p.v[i];
        name = std::string(p.name) + "[" + std::to_string(i + 1) + "]";
      }
  return name + " = " + ff::fmi::formatNumber(value, 6);
}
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
  ff::fmi::validateTree(s.robot);  // a parameters file's tree: refused at instantiation
}

void PlantModel::prepare() {
  validateParameters(s);
  try {
    dynamics_ = std::make_unique<PlantDynamics>(buildPlantModel());
  } catch (const std::invalid_argument& e) {
    throw ff::fmi::Error(toParameterName(e.what()));
  }
  ee2Data_.reset();
  ee2Model_.reset();
  if (s.ee2.joint != 0) {
    ee2Model_ = ff::fmi::ee2Model(s.robot, s.ee2);
    ee2Data_.emplace(*ee2Model_);
  }
  if (initialized()) return;
  dynamics_->initialState(s, s.x);
  s.rhsEvals = 0;
  s.solverSteps = 0;
  s.clippedSteps = 0;
  s.positionSteps = 0;
  resetCapture(s);
  for (double& c : s.eeQuat) c = 0.0;  // no previous attitude: start with w >= 0
  for (double& c : s.ee2Quat) c = 0.0;
}

std::unique_ptr<Integrator> PlantModel::defaultIntegrator(const PlantState& s) {
  // Acceleration mode integrates only the base pose and the momentum along the joints' closed
  // form: smooth over a step, time scales of the motion (>= 0.1 s) >> 1 ms. One explicit step
  // of order 4 per communication step is exact to ~1e-13 there (README, method study); a faster
  // motion takes more (explicitSteps).
  if (s.actuation == kAcceleration)
    return std::make_unique<ErkIntegrator>(integratedSize(s.actuation, s.robot.nj), kErkTable, 1);
  return std::make_unique<CvodeIntegrator>(integratedSize(s.actuation, s.robot.nj),
                                           methodFor(s.actuation), s.rtol, s.atol, stepBudget(1.0));
}

void PlantModel::buildSolver() { solver_ = factory_ ? factory_(s) : defaultIntegrator(s); }

void PlantModel::exitInitialization(ff::fmi::Context&) {
  s.nx = 0;
  prepare();
  s.nx = dynamics_->stateSize(s.actuation);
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
  unpackState(s.actuation, s.robot.nj, z, xStart_, stepInputs_.qddCmd, t - tStart_, x_);
  dynamics_->rhs(x_, stepInputs_, xdot_);
  packState(s.actuation, s.robot.nj, xdot_, zdot);
}

void PlantModel::jacobian(double, const double* z, double* dfdx) {
  // Servo mode only: CVODE integrates the full state, z = x.
  dynamics_->servoJacobian(z, stepInputs_.servoGain, dfdx);
}

void PlantModel::doStep(ff::fmi::Context& ctx, double t, double h) {
  if (!initialized()) throw ff::fmi::Error("plant: doStep before exitInitializationMode");
  validateTunables(s);
  if (s.capture && s.captured == 0.0) tryCapture(ctx, t);
  stepInputs_ = inputsOf(s);
  const int n = s.robot.nj;
  std::copy(s.x, s.x + ix::kMaxSize, xStart_);
  tStart_ = t;
  double z[ix::kMaxSize];
  packState(s.actuation, n, s.x, z);
  Integrator::Stats stats;
  try {
    solver_->setMaxSteps(stepBudget(h));
    if (s.actuation == kAcceleration) solver_->setMinSteps(explicitSteps(s, h));
    dynamics_->clearExceeded();
    stats = solver_->advance(*this, t, t + h, z);
  } catch (const std::runtime_error& e) {
    throw ff::fmi::Error(std::string("plant: the step could not be integrated; largest input ") +
                         largestInput(s) + " (" + ff::fmi::formatNumber(h, 6) +
                         " s step, at most " + std::to_string(stepBudget(h)) +
                         " internal steps): " + e.what());
  }
  unpackState(s.actuation, n, z, xStart_, stepInputs_.qddCmd, h, s.x);
  if (!stats.warning.empty()) ctx.warning(stats.warning);
  // The quaternion ODE keeps the norm only to O(rtol): project back at each communication point.
  double norm = 0.0;
  for (int i = 0; i < 4; ++i) norm += s.x[ix::kBaseQuat + i] * s.x[ix::kBaseQuat + i];
  norm = std::sqrt(norm);
  for (int i = 0; i < 4; ++i) s.x[ix::kBaseQuat + i] /= norm;
  s.rhsEvals += static_cast<int>(stats.rhsEvals);
  s.solverSteps += static_cast<int>(stats.steps);
  if (dynamics_->exceeded()) ++s.clippedSteps;
  for (int i = 0; i < n; ++i) {
    const double q = s.x[ix::kJointPos + i];
    if (q < s.lower[i] || q > s.upper[i]) {
      ++s.positionSteps;
      break;
    }
  }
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
  const int n = s.robot.nj;
  for (int i = 0; i < n; ++i) {
    s.q[i] = s.x[ix::kJointPos + i];
    s.qd[i] = s.x[ix::jointVel(n) + i];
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
  // True wrist wrench (DESIGN §4): f = W(nu, a_e) pi_true; sensor.fmu models the measurement.
  const Vec6 f = regressorW(data.nu, data.aee) * dyn.model().payloadPi;
  for (int i = 0; i < 6; ++i) {
    s.eeTwist[i] = data.nu[i];
    s.eeAcc[i] = data.aee[i];
    s.baseTwist[i] = dyn.v()[i];
    s.ftWrench[i] = f[i];
    s.momentum[i] = dyn.momentum()[i];
  }
  s.kineticEnergy = dyn.kineticEnergy();
  writeHeld();
  writeEe2();
  checkOutputsFinite();
}

void PlantModel::writeEe2() {
  using namespace ff::dyn;
  if (!ee2Model_) {
    for (double& x : s.ee2R) x = 0.0;
    for (double& x : s.ee2Twist) x = 0.0;
    for (int i = 0; i < 4; ++i) s.ee2Quat[i] = i == 0 ? 1.0 : 0.0;
    return;
  }
  // The same joints and base twist as the plant's model: only the frame of the ee differs.
  Data& d = *ee2Data_;
  const int n = s.robot.nj;
  const Quat Qb(s.baseQuat[0], s.baseQuat[1], s.baseQuat[2], s.baseQuat[3]);
  forwardKinematics(*ee2Model_, d, Vec3(s.baseR[0], s.baseR[1], s.baseR[2]), Qb,
                    Eigen::Map<const Eigen::VectorXd>(s.q, n));
  computeVelocities(*ee2Model_, d, dynamics_->v());
  for (int i = 0; i < 3; ++i) s.ee2R[i] = d.oMee.p[i];
  for (int i = 0; i < 6; ++i) s.ee2Twist[i] = d.nu[i];
  writeContinuousQuaternion(Quat(d.oMee.R), s.ee2Quat);
}

void PlantModel::checkOutputsFinite() const {
  // A state that blew up (e.g. an absurd torque) must not reach the master as a silent NaN.
  const struct {
    const char* name;
    const double* values;
    int n;
  } outputs[] = {{"q", s.q, s.robot.nj},
                 {"qd", s.qd, s.robot.nj},
                 {"ee.r", s.eeR, 3},
                 {"ee.quat", s.eeQuat, 4},
                 {"ee.twist", s.eeTwist, 6},
                 {"ee.acc", s.eeAcc, 6},
                 {"base.r", s.baseR, 3},
                 {"base.quat", s.baseQuat, 4},
                 {"base.twist", s.baseTwist, 6},
                 {"ft.wrench", s.ftWrench, 6},
                 {"momentum", s.momentum, 6},
                 {"kinetic_energy", &s.kineticEnergy, 1},
                 {"ee2.r", s.ee2R, 3},
                 {"ee2.twist", s.ee2Twist, 6}};
  for (const auto& out : outputs)
    for (int i = 0; i < out.n; ++i)
      if (!std::isfinite(out.values[i]))
        throw ff::fmi::Error(std::string("plant: output ") + out.name + "[" +
                             std::to_string(i + 1) + "] is not finite");
}

}  // namespace ff::plant

// Robots of 6 to 24 joints (DESIGN §18); the build's own table is the chapter's 7.
FF_FMI_REGISTER_ROBOT_MODEL(ff::plant::PlantModel, ff::plant::describePlant, 6,
                            ff::plant::kMaxJoints, ff::dyn::RobotParams::kChapterJoints)
