// The ZOH-exact filters against the closed-form step responses of the continuous filters.
#include <gtest/gtest.h>

#include <cmath>

#include "lowpass.hpp"

using namespace ff::sensor;

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

// Unit-step responses of w/(s+w) and of w^2/(s^2 + 2 zeta w s + w^2) (underdamped), typed from
// the textbook formulas, not from the code under test.
double step1(double w, double t) { return 1.0 - std::exp(-w * t); }
double step2(double w, double t) {
  const double wd = w * std::sqrt(1.0 - kZeta * kZeta);
  return 1.0 - std::exp(-kZeta * w * t) *
                   (std::cos(wd * t) + kZeta / std::sqrt(1.0 - kZeta * kZeta) * std::sin(wd * t));
}
}  // namespace

TEST(Lowpass, OrderZeroIsNoFilter) {
  const Lowpass f = discretize(0, 100.0, 1e-3);
  double x[2] = {0.25, 0.0};
  advance(f, 7.0, x);
  EXPECT_EQ(x[0], 0.25);  // untouched: the caller passes u through
}

TEST(Lowpass, StepResponsesAreTheContinuousOnesAtTheStepPoints) {
  for (int order : {1, 2}) {
    for (double fc : {5.0, 100.0, 400.0}) {
      const double h = 1e-3, w = kTwoPi * fc;
      const Lowpass f = discretize(order, fc, h);
      double x[2];
      settle(0.0, x);
      for (int k = 1; k <= 200; ++k) {
        advance(f, 1.0, x);
        const double t = k * h;
        // Rounding only: 200 steps of a contraction, each a few ulps.
        EXPECT_NEAR(x[0], order == 1 ? step1(w, t) : step2(w, t), 1e-13)
            << "order " << order << ", cutoff " << fc << " Hz, t = " << t;
      }
    }
  }
}

TEST(Lowpass, UnitDcGain) {
  const Lowpass f = discretize(2, 50.0, 1e-3);
  double x[2];
  settle(3.5, x);
  for (int k = 0; k < 10; ++k) advance(f, 3.5, x);
  EXPECT_NEAR(x[0], 3.5, 1e-14);
  EXPECT_NEAR(x[1], 0.0, 1e-11);
}
