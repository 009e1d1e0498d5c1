// A thin RAII owner of one SUNDIALS CVODE integrator (context, memory, vector, solvers) for an
// ODE whose state is a plain double array held elsewhere (in the FMU State). It keeps nothing
// between calls that the result depends on: every advance() re-initializes CVODE.
#pragma once

#include <memory>

#include "integrator.hpp"

namespace ff::plant {

class CvodeIntegrator : public Integrator {
 public:
  enum class Method {
    Adams,  ///< Adams-Moulton with fixed-point iteration: non-stiff, no Jacobian
    Bdf,    ///< BDF with Newton iteration and a dense difference-quotient Jacobian: stiff
  };

  CvodeIntegrator(int n, Method method, double rtol, double atol, long maxSteps);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  int size() const override { return n_; }
  /// The most internal steps the next advance() may take (CVodeSetMaxNumSteps).
  void setMaxSteps(long maxSteps) override;
  Method method() const { return method_; }

  /// Re-initializes CVODE at (t0, x) and integrates to exactly t1 (stop time) with f; CVODE
  /// estimates the first step. On success x holds x(t1); on failure x is unchanged and
  /// std::runtime_error carries CVODE's flag name and message.
  Stats advance(OdeSystem& f, double t0, double t1, double* x) override;

 private:
  struct Impl;  // the SUNDIALS objects; their headers stay out of this one
  std::unique_ptr<Impl> impl_;
  int n_;
  Method method_;
};

}  // namespace ff::plant
