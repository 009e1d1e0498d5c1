#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "cvode_integrator.hpp"

using namespace ff::plant;

namespace {

/// x'' = -w^2 x as a first-order system: exact solution cos/sin.
struct Oscillator : OdeSystem {
  double w = 2.0;
  int calls = 0;
  void rhs(double, const double* x, double* xdot) override {
    ++calls;
    xdot[0] = x[1];
    xdot[1] = -w * w * x[0];
  }
};

struct Throwing : OdeSystem {
  void rhs(double, const double*, double*) override { throw std::runtime_error("model says no"); }
};

class CvodeMethods : public ::testing::TestWithParam<CvodeIntegrator::Method> {};

}  // namespace

TEST_P(CvodeMethods, OscillatorThroughRestartsMatchesExactSolution) {
  const double rtol = 1e-10, atol = 1e-12;
  CvodeIntegrator cvode(2, GetParam(), rtol, atol, 100000);
  Oscillator f;
  double x[2] = {1.0, 0.0};
  long evals = 0;
  for (int k = 0; k < 1000; ++k) {  // 1 s in 1 ms communication steps, t = k h
    const auto stats = cvode.advance(f, k * 1e-3, (k + 1) * 1e-3, x);
    evals += stats.rhsEvals;
  }
  // Every restart begins at order 1 with steps whose local error is at the tolerance, so each
  // communication step adds up to ~(internal steps, <= 25) x rtol x |x| (|x| <= 2): over 1000
  // steps at most 1000 x 25 x 2e-10 = 5e-6. Measured: 1e-7 (Adams), 3e-7 (BDF).
  EXPECT_EQ(evals, f.calls);  // the statistics count every call, Jacobian ones included
  EXPECT_NEAR(x[0], std::cos(2.0), 5e-6);
  EXPECT_NEAR(x[1], -2.0 * std::sin(2.0), 5e-6);
  // ... and it is an error of the solver, not of the restarts: one unbroken integration over
  // the same second is ~1000 times more accurate.
  double y[2] = {1.0, 0.0};
  cvode.advance(f, 0.0, 1.0, y);
  EXPECT_NEAR(y[0], std::cos(2.0), 5e-9);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, CvodeMethods,
                         ::testing::Values(CvodeIntegrator::Method::Adams,
                                           CvodeIntegrator::Method::Bdf));

TEST(CvodeIntegrator, RightHandSideFailureCarriesBothMessagesAndKeepsTheState) {
  CvodeIntegrator cvode(2, CvodeIntegrator::Method::Adams, 1e-8, 1e-10, 1000);
  Throwing f;
  double x[2] = {1.0, 2.0};
  try {
    cvode.advance(f, 0.0, 1e-3, x);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CV_RHSFUNC_FAIL"), std::string::npos) << what;
    EXPECT_NE(what.find("model says no"), std::string::npos) << what;
  }
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[1], 2.0);
}

TEST(CvodeIntegrator, TooManyStepsIsReportedWithCvodesFlag) {
  CvodeIntegrator cvode(2, CvodeIntegrator::Method::Adams, 1e-10, 1e-12, 5);
  Oscillator f;
  double x[2] = {1.0, 0.0};
  try {
    cvode.advance(f, 0.0, 10.0, x);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CV_TOO_MUCH_WORK"), std::string::npos) << what;
    EXPECT_NE(what.find("mxstep"), std::string::npos) << what;  // CVODE's own text
  }
  EXPECT_EQ(x[0], 1.0);
}

// The budget of each advance() can be changed between calls (the plant derives it from the
// step): a budget too small for the step fails it, the next larger one integrates it. Every
// failure also exercises the flag name that CVODE allocates (freed: the sanitizer build's
// LeakSanitizer reported 24 bytes per failure).
TEST(CvodeIntegrator, StepBudgetIsSetPerAdvance) {
  CvodeIntegrator cvode(2, CvodeIntegrator::Method::Adams, 1e-10, 1e-12, 100000);
  Oscillator f;
  double x[2] = {1.0, 0.0};
  cvode.setMaxSteps(5);
  EXPECT_THROW(cvode.advance(f, 0.0, 10.0, x), std::runtime_error);
  EXPECT_EQ(x[0], 1.0);
  cvode.setMaxSteps(100000);
  EXPECT_NO_THROW(cvode.advance(f, 0.0, 10.0, x));
  EXPECT_NE(x[0], 1.0);
}

TEST(CvodeIntegrator, AnErrorCvodeOnlyLoggedStillFailsTheStep) {
  // From y = 0 with y' = 1e300 CVODE's initial step underflows to 0; it logs "t + h = t" and
  // a CVodeGetDky error but returns success with y not advanced. advance() must not accept it.
  struct Huge : OdeSystem {
    void rhs(double, const double*, double* xdot) override { xdot[0] = 1e300; }
  } f;
  CvodeIntegrator cvode(1, CvodeIntegrator::Method::Adams, 1e-13, 1e-13, 1000);
  double x[1] = {0.0};
  try {
    cvode.advance(f, 0.0, 1e-3, x);
    FAIL() << "expected an exception, got x = " << x[0];
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("t + h = t"), std::string::npos) << what;
    EXPECT_NE(what.find("from t = 0 to 0.001"), std::string::npos) << what;
  }
  EXPECT_EQ(x[0], 0.0);
}
