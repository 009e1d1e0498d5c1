// The interface between the plant's equations and the SUNDIALS integrators that advance them
// over one communication step: CVODE (cvode_integrator.hpp) and ARKODE's explicit Runge-Kutta
// stepper (erk_integrator.hpp). An integrator keeps nothing between calls that the result
// depends on: every advance() starts a fresh initial-value problem (the inputs are piecewise
// constant), so a restored FMU state continues bit-identically.
#pragma once

#include <cstdlib>
#include <string>

namespace ff::plant {

/// The text of a SUNDIALS return-flag name (CVodeGetReturnFlagName, ERKStepGetReturnFlagName):
/// SUNDIALS allocates it with malloc and the caller frees it, here.
inline std::string takeFlagName(char* name, int flag) {
  std::string text = name ? name : "flag " + std::to_string(flag);
  std::free(name);
  return text;
}

/// What a SUNDIALS error handler (CVODE's and ARKODE's share its signature) reported during one
/// advance(). Installing a handler also keeps SUNDIALS from printing to stderr inside a host.
struct SolverLog {
  std::string message;   ///< the last error message (negative code)
  std::string warnings;  ///< the first warning (positive code)
  int worstCode = 0;     ///< the most negative code

  void clear() {
    message.clear();
    warnings.clear();
    worstCode = 0;
  }
  /// The handler; user data is the SolverLog. `solver` names the package when SUNDIALS gives
  /// no module name.
  template <const char* solver>
  static void handler(int code, const char* module, const char* function, char* msg, void* self) {
    auto* log = static_cast<SolverLog*>(self);
    const std::string text = std::string(module ? module : solver) + "." +
                             (function ? function : "?") + ": " + (msg ? msg : "");
    if (code > 0) {
      if (log->warnings.empty()) log->warnings = text;
      return;
    }
    log->message = text;
    log->worstCode = code < log->worstCode ? code : log->worstCode;
  }
};

/// The ODE x' = f(t, x). rhs() may throw: std::domain_error = recoverable (an adaptive method
/// retries with a smaller step), anything else stops the integration with the exception's
/// message.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual void rhs(double t, const double* x, double* xdot) = 0;
  /// Whether jacobian() is provided (BDF only); otherwise CVODE uses difference quotients.
  virtual bool hasJacobian() const { return false; }
  /// An approximation of df/dx for the Newton iteration, column-major n x n, zero on entry.
  /// It only steers convergence: the accuracy is that of the error test either way.
  virtual void jacobian(double /*t*/, const double* /*x*/, double* /*dfdx*/) {}
};

class Integrator {
 public:
  struct Stats {
    long rhsEvals = 0;    ///< right-hand-side evaluations, including those for the Jacobian
    long steps = 0;       ///< internal steps
    std::string warning;  ///< the integrator's first warning of the step, if any
  };
  virtual ~Integrator() = default;
  virtual int size() const = 0;
  /// The most internal steps the next advance() may take: the budget of an adaptive method; a
  /// fixed-step one takes the same steps every time and ignores it.
  virtual void setMaxSteps(long /*maxSteps*/) {}
  /// For a fixed-step method: the fewest equal steps the next advance() must take (more than
  /// its budget fails the step); an adaptive method chooses its own and ignores it.
  virtual void setMinSteps(long /*steps*/) {}
  /// Integrates from (t0, x) to exactly t1 with f. On success x holds x(t1); on failure x is
  /// unchanged and std::runtime_error carries the integrator's flag name and message.
  virtual Stats advance(OdeSystem& f, double t0, double t1, double* x) = 0;
};

}  // namespace ff::plant
