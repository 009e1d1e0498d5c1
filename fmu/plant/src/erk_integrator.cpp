#include "erk_integrator.hpp"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace ff::plant {
namespace {
constexpr char kArkode[] = "ARKODE";
}  // namespace

struct ErkIntegrator::Impl {
  SUNContext context = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  OdeSystem* system = nullptr;
  SolverLog log;           // what ARKODE's error handler reported during the current advance()
  std::string rhsMessage;  // what() of the last exception thrown by the right-hand side

  ~Impl() {
    if (mem) ERKStepFree(&mem);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }

  // C callbacks: no exception may cross them.
  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* self) {
    auto* impl = static_cast<Impl*>(self);
    try {
      impl->system->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
      return 0;
    } catch (const std::exception& e) {
      impl->rhsMessage = e.what();
      return -1;  // a fixed step cannot be retried smaller: every failure is final
    } catch (...) {
      impl->rhsMessage = "unknown exception in the right-hand side";
      return -1;
    }
  }
  void check(int flag, const char* call) const {
    if (flag >= 0) return;
    throw std::runtime_error(std::string(call) + " failed (" +
                             takeFlagName(ERKStepGetReturnFlagName(flag), flag) +
                             "): " + log.message);
  }
};

ErkIntegrator::ErkIntegrator(int n, const std::string& table, int substeps)
    : impl_(std::make_unique<Impl>()), n_(n), substeps_(substeps) {
  if (substeps < 1)
    throw std::invalid_argument("ErkIntegrator: substeps must be >= 1, got " +
                                std::to_string(substeps));
  Impl& m = *impl_;
  if (SUNContext_Create(nullptr, &m.context) != 0)
    throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.context);
  if (!m.y) throw std::runtime_error("ARKODE: out of memory creating the state vector");
  N_VConst(0.0, m.y);
  m.mem = ERKStepCreate(&Impl::rhs, 0.0, m.y, m.context);
  if (!m.mem) throw std::runtime_error("ARKODE: out of memory creating the integrator");
  m.check(ERKStepSetErrHandlerFn(m.mem, &SolverLog::handler<kArkode>, &m.log),
          "ERKStepSetErrHandlerFn");
  m.check(ERKStepSetUserData(m.mem, &m), "ERKStepSetUserData");
  m.check(ERKStepSetTableName(m.mem, table.c_str()), "ERKStepSetTableName");
  ARKodeButcherTable bt = nullptr;
  m.check(ERKStepGetCurrentButcherTable(m.mem, &bt), "ERKStepGetCurrentButcherTable");
  stages_ = bt->stages;
  order_ = bt->q;
  // Only y(t1) is wanted, never dense output: the Lagrange interpolant keeps past solutions
  // and needs no right-hand side at the end of each step (Hermite's would cost one more).
  m.check(ERKStepSetInterpolantType(m.mem, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType");
}

ErkIntegrator::~ErkIntegrator() = default;

Integrator::Stats ErkIntegrator::advance(OdeSystem& f, double t0, double t1, double* x) {
  Impl& m = *impl_;
  m.system = &f;
  m.log.clear();
  m.rhsMessage.clear();
  double* y = N_VGetArrayPointer(m.y);
  std::copy(x, x + n_, y);
  const long taken = std::max<long>(substeps_, minSteps_);
  if (taken > maxSteps_)
    throw std::runtime_error("ARKODE: the step from t = " + std::to_string(t0) + " needs " +
                             std::to_string(taken) + " explicit steps to resolve the motion");
  // Inputs are piecewise constant: each communication step is a fresh initial-value problem.
  m.check(ERKStepReset(m.mem, t0, m.y), "ERKStepReset");
  // A few more than taken: the stop time may leave a last step shortened by rounding.
  m.check(ERKStepSetMaxNumSteps(m.mem, taken + 2), "ERKStepSetMaxNumSteps");
  long nfe0 = 0, steps0 = 0;  // cumulative counters: the step's share is the difference
  m.check(ERKStepGetNumRhsEvals(m.mem, &nfe0), "ERKStepGetNumRhsEvals");
  m.check(ERKStepGetNumSteps(m.mem, &steps0), "ERKStepGetNumSteps");
  m.check(ERKStepSetFixedStep(m.mem, (t1 - t0) / static_cast<double>(taken)),
          "ERKStepSetFixedStep");
  m.check(ERKStepSetStopTime(m.mem, t1), "ERKStepSetStopTime");
  realtype tret = t0;
  int flag = ERKStepEvolve(m.mem, t1, m.y, &tret, ARK_NORMAL);
  if (flag >= 0 && m.log.worstCode < 0) flag = m.log.worstCode;
  if (flag < 0) {
    char when[128];
    std::snprintf(when, sizeof when, "in the step from t = %.17g to %.17g (at t = %.17g)", t0, t1,
                  tret);
    std::string what = std::string("ARKODE failed ") + when + " (" +
                       takeFlagName(ERKStepGetReturnFlagName(flag), flag) + "): " + m.log.message;
    if (!m.log.warnings.empty()) what += " (after: " + m.log.warnings + ")";
    if (!m.rhsMessage.empty()) what += " [right-hand side: " + m.rhsMessage + "]";
    throw std::runtime_error(what);
  }
  std::copy(y, y + n_, x);
  Stats stats;
  long nfe = 0, steps = 0;
  m.check(ERKStepGetNumRhsEvals(m.mem, &nfe), "ERKStepGetNumRhsEvals");
  m.check(ERKStepGetNumSteps(m.mem, &steps), "ERKStepGetNumSteps");
  stats.rhsEvals = nfe - nfe0;
  stats.steps = steps - steps0;
  stats.warning = m.log.warnings;
  return stats;
}

}  // namespace ff::plant
