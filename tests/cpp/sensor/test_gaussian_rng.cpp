#include <gtest/gtest.h>

#include <cmath>

#include "gaussian_rng.hpp"

using namespace ff::sensor;

TEST(GaussianRng, SameSeedSameSequenceAndCopiedStateContinues) {
  RngState a = seedRng(42), b = seedRng(42);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(nextU64(a), nextU64(b));
  RngState copy = a;  // the FMU state is a byte copy of this struct
  double x1, y1, x2, y2;
  nextNormalPair(a, x1, y1);
  nextNormalPair(copy, x2, y2);
  EXPECT_EQ(x1, x2);
  EXPECT_EQ(y1, y2);
}

TEST(GaussianRng, DifferentSeedsDiffer) {
  RngState a = seedRng(1), b = seedRng(2);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += nextU64(a) == nextU64(b);
  EXPECT_EQ(equal, 0);
}

TEST(GaussianRng, ZeroSeedIsUsable) {
  RngState r = seedRng(0);
  EXPECT_FALSE(r.s[0] == 0 && r.s[1] == 0 && r.s[2] == 0 && r.s[3] == 0);
}

TEST(GaussianRng, StandardNormalMoments) {
  // N = 2e5 samples: the sample mean has std 1/sqrt(N) = 2.2e-3, the sample variance
  // sqrt(2/N) = 3.2e-3 and the fourth moment sqrt(96/N) = 0.022; 5 sigma bounds.
  const int n = 200000;
  RngState r = seedRng(7);
  double s1 = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < n; i += 2) {
    double a, b;
    nextNormalPair(r, a, b);
    ASSERT_TRUE(std::isfinite(a) && std::isfinite(b));
    s1 += a + b;
    s2 += a * a + b * b;
    s4 += a * a * a * a + b * b * b * b;
  }
  EXPECT_NEAR(s1 / n, 0.0, 5 * 2.2e-3);
  EXPECT_NEAR(s2 / n, 1.0, 5 * 3.2e-3);
  EXPECT_NEAR(s4 / n, 3.0, 5 * 0.022);
}

TEST(GaussianRng, UniformNeverZero) {
  RngState r = seedRng(3);
  for (int i = 0; i < 100000; ++i) {
    const double u = nextUniform(r);
    ASSERT_GT(u, 0.0);
    ASSERT_LE(u, 1.0);
  }
}
