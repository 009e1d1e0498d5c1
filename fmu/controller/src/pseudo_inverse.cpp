#include "pseudo_inverse.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ff::ctrl {

template <int N, int MaxN>
void PseudoInverse<N, MaxN>::compute(const WideRef& A, double condMax, double damping) {
  const bool fits = N == Eigen::Dynamic ? A.cols() >= 6 && A.cols() <= kMaxN : A.cols() == N;
  if (!fits)
    throw std::invalid_argument(
        "PseudoInverse: expected 6 x " +
        (N == Eigen::Dynamic ? "n (6 <= n <= " + std::to_string(kMaxN) + ")" : std::to_string(N)) +
        ", got " + std::to_string(A.rows()) + " x " + std::to_string(A.cols()));
  A_ = A;  // sizes x_, pinv_ (below) and the projector by assignment, within their capacity
  gram_.noalias() = A_ * A_.transpose();
  eig_.compute(gram_, Eigen::EigenvaluesOnly);  // sigma^2, ascending
  const Vec6& s2 = eig_.eigenvalues();
  const double sMax = std::sqrt(std::max(s2(5), 0.0));
  // The Gram matrix resolves no singular value below ~sqrt(eps) sigma_max (its eigenvalues
  // carry round-off of eps sigma_max^2, which can even leave them negative): cond saturates at
  // 1 / sqrt(eps) ~ 6.7e7 at a singular pose, finite, and far past any cond_max.
  const double floor = std::sqrt(std::numeric_limits<double>::epsilon()) * sMax;
  const double sMin = std::max(std::sqrt(std::max(s2(0), 0.0)), floor);
  cond_ = sMin > 0.0 ? sMax / sMin : std::numeric_limits<double>::infinity();
  lambda2_ = 0.0;
  if (cond_ > condMax) {
    const double eps = sMax / condMax;
    const double ratio = sMin / eps;  // in [0, 1) here
    lambda2_ = (1.0 - ratio * ratio) * (damping * sMax) * (damping * sMax);
  }
  // Below cond_max the Gram matrix has cond <= cond_max^2; above it lambda^2 bounds its cond by
  // ~1 / damping^2: positive definite either way unless A = 0 (or round-off at a singular pose
  // with no damping, which cond_max > 1 excludes).
  gram_.diagonal().array() += lambda2_;
  llt_.compute(gram_);
  if (!(lambda2_ >= 0.0) || llt_.info() != Eigen::Success) {
    fromEigenvectors();
  } else {
    solveGram();
    pinv_ = x_.transpose();
  }
  null_.setIdentity(A_.cols(), A_.cols());
  null_.noalias() -= pinv_ * A_;
}

template <int N, int MaxN>
void PseudoInverse<N, MaxN>::solveGram() {
  // x = L^-T L^-1 A by substitution on whole rows (fixed size N, or n within a fixed capacity):
  // what llt_.solve(A_) does, without the blocked kernel it dispatches to, which costs more than
  // the arithmetic here.
  const Mat6& L = llt_.matrixLLT();  // lower triangle
  x_ = A_;
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < i; ++k) x_.row(i) -= L(i, k) * x_.row(k);
    x_.row(i) /= L(i, i);
  }
  for (int i = 5; i >= 0; --i) {
    for (int k = i + 1; k < 6; ++k) x_.row(i) -= L(k, i) * x_.row(k);
    x_.row(i) /= L(i, i);
  }
}

template <int N, int MaxN>
void PseudoInverse<N, MaxN>::fromEigenvectors() {
  gram_.noalias() = A_ * A_.transpose();
  eig_.compute(gram_);
  Vec6 gain;
  for (int i = 0; i < 6; ++i) {
    const double den = std::max(eig_.eigenvalues()(i), 0.0) + lambda2_;
    gain(i) = den > 0.0 ? 1.0 / den : 0.0;
  }
  const Mat6& U = eig_.eigenvectors();
  Inverse atu;
  atu.noalias() = A_.transpose() * U;  // = V Sigma
  atu.array().rowwise() *= gain.transpose().array();
  pinv_.noalias() = atu * U.transpose();
}

template <int N, int MaxN>
double PseudoInverse<N, MaxN>::lambda() const {
  return std::sqrt(lambda2_);
}

template class PseudoInverse<7>;
template class PseudoInverse<Eigen::Dynamic, 24>;  // the largest arm, ff::dyn::kMaxJoints

}  // namespace ff::ctrl
