#include "pseudo_inverse.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ff::ctrl {

PseudoInverse::PseudoInverse(int rows, int cols)
    : gram_(Mat6::Zero()), gain_(Vec6::Zero()), atu_(cols, 6), pinv_(cols, 6), null_(cols, cols) {
  if (rows != 6 || cols < rows)
    throw std::invalid_argument("PseudoInverse: expected a task matrix of 6 x n, n >= 6, got " +
                                std::to_string(rows) + " x " + std::to_string(cols));
}

void PseudoInverse::compute(const WideRef& A, double condMax, double damping) {
  if (A.cols() != pinv_.rows())
    throw std::invalid_argument("PseudoInverse: expected 6 x " + std::to_string(pinv_.rows()) +
                                ", got " + std::to_string(A.rows()) + " x " +
                                std::to_string(A.cols()));
  gram_.noalias() = A * A.transpose();
  eig_.compute(gram_);  // eigenvalues sigma^2, ascending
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
  for (int i = 0; i < 6; ++i) {
    const double den = std::max(s2(i), 0.0) + lambda2_;
    gain_(i) = den > 0.0 ? 1.0 / den : 0.0;
  }
  const Mat6& U = eig_.eigenvectors();
  atu_.noalias() = A.transpose() * U;  // = V Sigma
  // In place: (atu_ diag(gain)) U^T in one expression would evaluate its left factor into a
  // heap temporary.
  atu_.array().rowwise() *= gain_.transpose().array();
  pinv_.noalias() = atu_ * U.transpose();
  null_.setIdentity();
  null_.noalias() -= pinv_ * A;
}

double PseudoInverse::lambda() const { return std::sqrt(lambda2_); }

}  // namespace ff::ctrl
