#include "pseudo_inverse.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ff::ctrl {

PseudoInverse::PseudoInverse(int rows, int cols)
    : svd_(rows, cols, Eigen::ComputeThinU | Eigen::ComputeThinV),
      gain_(rows),
      pinv_(cols, rows),
      null_(cols, cols) {
  if (rows > cols)
    throw std::invalid_argument("PseudoInverse: expected a wide matrix, got " +
                                std::to_string(rows) + " x " + std::to_string(cols));
}

void PseudoInverse::compute(const Eigen::MatrixXd& A, double condMax, double damping) {
  if (A.rows() != pinv_.cols() || A.cols() != pinv_.rows())
    throw std::invalid_argument("PseudoInverse: expected " + std::to_string(pinv_.cols()) + " x " +
                                std::to_string(pinv_.rows()) + ", got " + std::to_string(A.rows()) +
                                " x " + std::to_string(A.cols()));
  svd_.compute(A);
  const auto& sigma = svd_.singularValues();  // descending
  const double sMax = sigma(0);
  const double sMin = sigma(sigma.size() - 1);
  cond_ = sMin > 0.0 ? sMax / sMin : std::numeric_limits<double>::infinity();
  lambda2_ = 0.0;
  if (cond_ > condMax) {
    const double eps = sMax / condMax;
    const double ratio = sMin / eps;  // in [0, 1) here
    lambda2_ = (1.0 - ratio * ratio) * (damping * sMax) * (damping * sMax);
  }
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    const double den = sigma(i) * sigma(i) + lambda2_;
    gain_(i) = den > 0.0 ? sigma(i) / den : 0.0;
  }
  const auto& U = svd_.matrixU();
  const auto& V = svd_.matrixV();
  pinv_.noalias() = V * gain_.asDiagonal() * U.transpose();
  null_.setIdentity();
  null_.noalias() -= pinv_ * A;
}

double PseudoInverse::lambda() const { return std::sqrt(lambda2_); }

}  // namespace ff::ctrl
