#include "cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace ff::plant {
namespace {

std::string flagName(int flag) { return takeFlagName(CVodeGetReturnFlagName(flag), flag); }
constexpr char kCvode[] = "CVODE";

}  // namespace

struct CvodeIntegrator::Impl {
  SUNContext context = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linsol = nullptr;
  SUNNonlinearSolver nonlin = nullptr;
  OdeSystem* system = nullptr;
  SolverLog log;           // what CVODE's error handler reported during the current advance()
  std::string rhsMessage;  // what() of the last exception thrown by the right-hand side

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (linsol) SUNLinSolFree(linsol);
    if (matrix) SUNMatDestroy(matrix);
    if (nonlin) SUNNonlinSolFree(nonlin);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }

  // C callbacks: no exception may cross them.
  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* self) {
    auto* impl = static_cast<Impl*>(self);
    try {
      impl->system->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
      return 0;
    } catch (const std::domain_error& e) {
      impl->rhsMessage = e.what();
      return 1;  // recoverable: CVODE retries with a smaller step
    } catch (const std::exception& e) {
      impl->rhsMessage = e.what();
      return -1;
    } catch (...) {
      impl->rhsMessage = "unknown exception in the right-hand side";
      return -1;
    }
  }
  static int jacobian(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* self, N_Vector, N_Vector,
                      N_Vector) {
    auto* impl = static_cast<Impl*>(self);
    try {
      SUNMatZero(J);
      impl->system->jacobian(t, N_VGetArrayPointer(y), SUNDenseMatrix_Data(J));
      return 0;
    } catch (const std::exception& e) {
      impl->rhsMessage = std::string("Jacobian: ") + e.what();
      return -1;
    }
  }
  void check(int flag, const char* call) const {
    if (flag >= 0) return;
    throw std::runtime_error(std::string(call) + " failed (" + flagName(flag) +
                             "): " + log.message);
  }
};

CvodeIntegrator::CvodeIntegrator(int n, Method method, double rtol, double atol, long maxSteps)
    : impl_(std::make_unique<Impl>()), n_(n), method_(method) {
  Impl& m = *impl_;
  if (SUNContext_Create(nullptr, &m.context) != 0)
    throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.context);
  m.mem = CVodeCreate(method == Method::Bdf ? CV_BDF : CV_ADAMS, m.context);
  if (!m.y || !m.mem) throw std::runtime_error("CVODE: out of memory creating the integrator");
  m.check(CVodeSetErrHandlerFn(m.mem, &SolverLog::handler<kCvode>, &m.log), "CVodeSetErrHandlerFn");
  N_VConst(0.0, m.y);
  m.check(CVodeInit(m.mem, &Impl::rhs, 0.0, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData");
  m.check(CVodeSStolerances(m.mem, rtol, atol), "CVodeSStolerances");
  m.check(CVodeSetMaxNumSteps(m.mem, maxSteps), "CVodeSetMaxNumSteps");
  if (method == Method::Bdf) {
    m.matrix = SUNDenseMatrix(n, n, m.context);
    m.linsol = SUNLinSol_Dense(m.y, m.matrix, m.context);
    if (!m.matrix || !m.linsol) throw std::runtime_error("CVODE: out of memory (dense solver)");
    m.check(CVodeSetLinearSolver(m.mem, m.linsol, m.matrix), "CVodeSetLinearSolver");
  } else {
    m.nonlin = SUNNonlinSol_FixedPoint(m.y, 0, m.context);
    if (!m.nonlin) throw std::runtime_error("CVODE: out of memory (fixed-point solver)");
    m.check(CVodeSetNonlinearSolver(m.mem, m.nonlin), "CVodeSetNonlinearSolver");
  }
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::setMaxSteps(long maxSteps) {
  impl_->check(CVodeSetMaxNumSteps(impl_->mem, maxSteps), "CVodeSetMaxNumSteps");
}

CvodeIntegrator::Stats CvodeIntegrator::advance(OdeSystem& f, double t0, double t1, double* x) {
  Impl& m = *impl_;
  m.system = &f;
  m.log.clear();
  m.rhsMessage.clear();
  double* y = N_VGetArrayPointer(m.y);
  std::copy(x, x + n_, y);
  // Inputs are piecewise constant: each communication step is a fresh initial-value problem.
  m.check(CVodeReInit(m.mem, t0, m.y), "CVodeReInit");
  m.check(CVodeSetStopTime(m.mem, t1), "CVodeSetStopTime");
  if (method_ == Method::Bdf)
    m.check(CVodeSetJacFn(m.mem, f.hasJacobian() ? &Impl::jacobian : nullptr), "CVodeSetJacFn");
  realtype tret = t0;
  int flag = CVode(m.mem, t1, m.y, &tret, CV_NORMAL);
  // CVODE can report success after an internal error it only logged (seen: a step size that
  // underflowed to 0, then CVodeGetDky refusing t1, and y never advanced): any error it
  // reported during the call fails the step.
  if (flag >= 0 && m.log.worstCode < 0) flag = m.log.worstCode;
  if (flag < 0) {
    char when[128];
    std::snprintf(when, sizeof when, "in the step from t = %.17g to %.17g (at t = %.17g)", t0, t1,
                  tret);
    std::string what =
        std::string("CVODE failed ") + when + " (" + flagName(flag) + "): " + m.log.message;
    if (!m.log.warnings.empty()) what += " (after: " + m.log.warnings + ")";
    if (!m.rhsMessage.empty()) what += " [right-hand side: " + m.rhsMessage + "]";
    throw std::runtime_error(what);
  }
  std::copy(y, y + n_, x);
  Stats stats;
  long nfe = 0, nfeLs = 0;
  m.check(CVodeGetNumRhsEvals(m.mem, &nfe), "CVodeGetNumRhsEvals");
  if (method_ == Method::Bdf)
    m.check(CVodeGetNumLinRhsEvals(m.mem, &nfeLs), "CVodeGetNumLinRhsEvals");
  m.check(CVodeGetNumSteps(m.mem, &stats.steps), "CVodeGetNumSteps");
  stats.rhsEvals = nfe + nfeLs;
  stats.warning = m.log.warnings;
  return stats;
}

}  // namespace ff::plant
