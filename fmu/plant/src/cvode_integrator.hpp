// A thin RAII owner of one SUNDIALS CVODE integrator (context, memory, vector, solvers) for an
// ODE whose state is a plain double array held elsewhere (in the FMU State). It keeps nothing
// between calls that the result depends on: every advance() re-initializes CVODE.
#pragma once

#include <memory>
#include <string>

namespace ff::plant {

/// The ODE x' = f(t, x). rhs() may throw: std::domain_error = recoverable (CVODE retries with
/// a smaller step), anything else stops the integration with the exception's message.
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

class CvodeIntegrator {
 public:
  enum class Method {
    Adams,  ///< Adams-Moulton with fixed-point iteration: non-stiff, no Jacobian
    Bdf,    ///< BDF with Newton iteration and a dense difference-quotient Jacobian: stiff
  };
  struct Stats {
    long rhsEvals = 0;    ///< right-hand-side evaluations, including those for the Jacobian
    long steps = 0;       ///< internal steps
    std::string warning;  ///< CVODE's first warning of the step, if any (e.g. t + h = t)
  };

  CvodeIntegrator(int n, Method method, double rtol, double atol, long maxSteps);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  int size() const { return n_; }
  /// The most internal steps the next advance() may take (CVodeSetMaxNumSteps).
  void setMaxSteps(long maxSteps);
  Method method() const { return method_; }

  /// Re-initializes CVODE at (t0, x) and integrates to exactly t1 (stop time) with f; CVODE
  /// estimates the first step. On success x holds x(t1); on failure x is unchanged and
  /// std::runtime_error carries CVODE's flag name and message.
  Stats advance(OdeSystem& f, double t0, double t1, double* x);

 private:
  struct Impl;  // the SUNDIALS objects; their headers stay out of this one
  std::unique_ptr<Impl> impl_;
  int n_;
  Method method_;
};

}  // namespace ff::plant
