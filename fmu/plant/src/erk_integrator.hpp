// A thin RAII owner of one SUNDIALS ARKODE ERKStep integrator with a fixed step: an explicit
// Runge-Kutta method of one of ARKODE's built-in Butcher tables, taking `substeps` equal steps
// per advance(). For a smooth, non-stiff right-hand side over a short communication step this
// costs (stages x substeps) evaluations and no error estimation, where an adaptive method that
// restarts at every communication point pays for its first tiny steps (README, "Integration").
#pragma once

#include <memory>
#include <string>

#include "integrator.hpp"

namespace ff::plant {

class ErkIntegrator : public Integrator {
 public:
  /// table: the name of a built-in ERK table, e.g. "ARKODE_ZONNEVELD_5_3_4"
  /// (arkode_butcher_erk.h: name_stages_embedding_order); substeps >= 1.
  ErkIntegrator(int n, const std::string& table, int substeps);
  ~ErkIntegrator() override;
  ErkIntegrator(const ErkIntegrator&) = delete;
  ErkIntegrator& operator=(const ErkIntegrator&) = delete;

  int size() const override { return n_; }
  void setMaxSteps(long maxSteps) override { maxSteps_ = maxSteps; }
  void setMinSteps(long steps) override { minSteps_ = steps; }
  int stages() const { return stages_; }
  int order() const { return order_; }

  /// Resets ARKODE at (t0, x) and takes m = max(substeps, setMinSteps) steps of (t1 - t0) / m
  /// to exactly t1; fails if m exceeds setMaxSteps.
  Stats advance(OdeSystem& f, double t0, double t1, double* x) override;

 private:
  struct Impl;  // the SUNDIALS objects; their headers stay out of this one
  std::unique_ptr<Impl> impl_;
  int n_;
  int substeps_;
  long minSteps_ = 1;
  long maxSteps_ = 1000000;
  int stages_ = 0;
  int order_ = 0;
};

}  // namespace ff::plant
