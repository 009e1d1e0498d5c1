// Pseudo-inverse with variable damping: exact Moore-Penrose below the threshold, damped least
// squares above it, continuous at the threshold, finite at a singularity.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>

#include "pseudo_inverse.hpp"

namespace ff::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A 6 x n matrix with the given singular values (random orthogonal factors, fixed seed).
MatrixXd withSingularValues(const VectorXd& sigma, int n = 7) {
  std::srand(7);
  const MatrixXd U = Eigen::HouseholderQR<MatrixXd>(MatrixXd::Random(6, 6)).householderQ();
  const MatrixXd V = Eigen::HouseholderQR<MatrixXd>(MatrixXd::Random(n, n)).householderQ();
  return U * sigma.asDiagonal() * V.leftCols(6).transpose();
}

VectorXd spread(double cond) {  // singular values from 100 down to 100 / cond
  VectorXd s(6);
  for (int i = 0; i < 6; ++i) s(i) = 100.0 * std::pow(cond, -i / 5.0);
  return s;
}

constexpr int kMax = 24;  // the capacity the controllers use (ff::dyn::kMaxJoints)

// Round-off of an SVD-based inverse is ~ cond * eps relative; cond <= 100 here gives ~2e-14.
constexpr double kTol = 1e-11;

TEST(PseudoInverse, ExactBelowThreshold) {
  const MatrixXd A = withSingularValues(spread(50.0));
  PseudoInverse<7> p;
  p.compute(A, 500.0, 1e-3);
  EXPECT_FALSE(p.damped());
  EXPECT_NEAR(p.cond(), 50.0, 50.0 * kTol);
  const MatrixXd mp = A.completeOrthogonalDecomposition().pseudoInverse();
  EXPECT_LT((p.pinv() - mp).norm() / mp.norm(), kTol);
  EXPECT_LT((A * p.pinv() - MatrixXd::Identity(6, 6)).norm(), kTol);
  EXPECT_LT((A * p.nullProjector()).norm() / A.norm(), kTol);
  const MatrixXd N = p.nullProjector();
  EXPECT_LT((N * N - N).norm(), kTol);  // a projector
}

TEST(PseudoInverse, DampedLeastSquaresAboveThreshold) {
  const double condMax = 100.0, damping = 1e-2;
  const VectorXd sigma = spread(1e4);
  const MatrixXd A = withSingularValues(sigma);
  PseudoInverse<7> p;
  p.compute(A, condMax, damping);
  ASSERT_TRUE(p.damped());
  const double eps = sigma(0) / condMax, ratio = sigma(5) / eps;
  const double lambda2 = (1 - ratio * ratio) * std::pow(damping * sigma(0), 2);
  EXPECT_NEAR(p.lambda(), std::sqrt(lambda2), 1e-12 * sigma(0));
  const MatrixXd dls =
      A.transpose() * (A * A.transpose() + lambda2 * MatrixXd::Identity(6, 6)).inverse();
  EXPECT_LT((p.pinv() - dls).norm() / dls.norm(), 1e-9);  // cond(A A^T + l^2) <= 1e4 here
  // The damped gain is bounded by 1 / (2 lambda) in every direction.
  EXPECT_LE(p.pinv().norm(), 6.0 / (2.0 * std::sqrt(lambda2)));
}

TEST(PseudoInverse, ContinuousAtThreshold) {
  const MatrixXd below = withSingularValues(spread(99.999));
  const MatrixXd above = withSingularValues(spread(100.001));
  PseudoInverse<7> a, b;
  a.compute(below, 100.0, 1e-2);
  b.compute(above, 100.0, 1e-2);
  EXPECT_FALSE(a.damped());
  EXPECT_TRUE(b.damped());
  // A 2e-5 relative change of the matrix may change the inverse by ~cond * 2e-5 = 2e-3, not
  // by the jump a fixed damping would cause (tens of percent).
  EXPECT_LT((a.pinv() - b.pinv()).norm() / a.pinv().norm(), 5e-3);
}

TEST(PseudoInverse, FiniteAtSingularity) {
  VectorXd sigma = spread(10.0);
  sigma(5) = 0.0;
  PseudoInverse<7> p;
  p.compute(withSingularValues(sigma), 500.0, 1e-3);
  // The Gram matrix resolves no singular value below sqrt(eps) sigma_max: cond saturates at
  // 1 / sqrt(eps) ~ 6.7e7 there (finite, so the FMU's cond output stays a number).
  EXPECT_GT(p.cond(), 1e7);
  EXPECT_LE(p.cond(), 1.0 / std::sqrt(2.220446049250313e-16) * (1 + 1e-12));
  EXPECT_TRUE(p.damped());
  EXPECT_TRUE(p.pinv().allFinite());
  EXPECT_TRUE(p.nullProjector().allFinite());
}

TEST(PseudoInverse, ZeroMatrix) {
  // No direction to invert (the Cholesky factorization does not apply): A^+ = 0, all of the
  // joint space is null space, cond is infinite.
  PseudoInverse<7> p;
  p.compute(MatrixXd::Zero(6, 7), 500.0, 1e-3);
  EXPECT_TRUE(std::isinf(p.cond()));
  EXPECT_EQ(p.pinv().norm(), 0.0);
  EXPECT_EQ((p.nullProjector() - MatrixXd::Identity(7, 7)).norm(), 0.0);
}

TEST(PseudoInverse, RejectsWrongSizes) {
  PseudoInverse<7> p;
  EXPECT_THROW(p.compute(MatrixXd::Ones(6, 8), 500.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(p.compute(MatrixXd::Ones(6, 6), 500.0, 1e-3), std::invalid_argument);
}

// Any joint count: the run-time sized instance, 6 x n for every n it takes, is the Moore-Penrose
// inverse below the threshold (for n = 6, the inverse: no null space) and the damped one above.
TEST(PseudoInverse, AnyWidthWithinTheCapacity) {
  PseudoInverse<Eigen::Dynamic, kMax> p;
  for (int n = 6; n <= kMax; ++n) {
    const MatrixXd A = withSingularValues(spread(50.0), n);
    p.compute(A, 500.0, 1e-3);
    EXPECT_FALSE(p.damped()) << n;
    ASSERT_EQ(p.pinv().rows(), n);
    ASSERT_EQ(p.nullProjector().rows(), n);
    const MatrixXd mp = A.completeOrthogonalDecomposition().pseudoInverse();
    EXPECT_LT((p.pinv() - mp).norm() / mp.norm(), kTol) << n;
    EXPECT_LT((A * p.nullProjector()).norm() / A.norm(), kTol) << n;
    // rank 6: the null space has n - 6 dimensions, the trace of its projector
    EXPECT_NEAR(p.nullProjector().trace(), n - 6.0, kTol) << n;
  }
  EXPECT_THROW(p.compute(MatrixXd::Ones(6, 5), 500.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(p.compute(MatrixXd::Ones(6, kMax + 1), 500.0, 1e-3), std::invalid_argument);
}

// The run-time sized instance does the compile-time one's arithmetic: at n = 7 the same numbers
// up to the order in which different kernels sum. A reordered sum changes the Gram matrix by
// ~eps sigma_max^2, so the smallest sigma^2 and cond by ~eps cond^2 relative (10 eps cond^2
// allowed), and A^+ by ~eps cond(A A^T + lambda^2) <= eps 1e4 ~ 2e-12 here (1e-10 allowed).
TEST(PseudoInverse, RunTimeSizeAgreesWithFixedSize) {
  constexpr double kEps = 2.220446049250313e-16;
  for (const double cond : {50.0, 1e4}) {
    const MatrixXd A = withSingularValues(spread(cond));
    PseudoInverse<7> fixed;
    PseudoInverse<Eigen::Dynamic, kMax> sized;
    fixed.compute(A, 100.0, 1e-2);
    sized.compute(A, 100.0, 1e-2);
    EXPECT_EQ(fixed.damped(), sized.damped());
    EXPECT_EQ(fixed.damped(), cond > 100.0);  // both regimes covered
    EXPECT_NEAR(fixed.cond(), sized.cond(), 10 * kEps * cond * cond * cond);
    const MatrixXd diff = fixed.pinv() - MatrixXd(sized.pinv());
    EXPECT_LT(diff.norm() / fixed.pinv().norm(), 1e-10);
    const MatrixXd dn = fixed.nullProjector() - MatrixXd(sized.nullProjector());
    EXPECT_LT(dn.norm(), 1e-10);
  }
}

}  // namespace
}  // namespace ff::ctrl
