// Pseudo-inverse of a wide task matrix (6 x n, n >= 6) with damping near singular poses.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace ff::ctrl {

/// Computes A^+ = A^T (A A^T + lambda^2 1)^-1 and the null-space projector 1 - A^+ A from the
/// eigen-decomposition A A^T = U diag(sigma^2) U^T of the 6 x 6 Gram matrix (workspace sized
/// once, no allocation per call). With A = U Sigma V^T this is exactly
/// V diag(sigma / (sigma^2 + lambda^2)) U^T, the damped least-squares inverse of an SVD, at a
/// fraction of its cost; squaring the condition number costs accuracy only as cond^2 eps
/// (~1e-11 at the cond_max = 500 where the damping takes over).
///
/// lambda = 0 while cond(A) = sigma_max / sigma_min <= condMax, i.e. the exact Moore-Penrose
/// inverse. Past the threshold the damping grows continuously (variable damping,
/// Nakamura-Hanafusa / Chiaverini): with eps = sigma_max / condMax,
///     lambda^2 = (1 - (sigma_min / eps)^2) (damping sigma_max)^2,
/// so it is 0 exactly at the threshold and reaches (damping sigma_max)^2 at a true singularity.
/// The relative damping keeps the parameter unit-free (the rows of H_em mix kg m and kg m^2).
class PseudoInverse {
 public:
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Wide = Eigen::Matrix<double, 6, Eigen::Dynamic>;
  /// A 6 x n matrix, or a block of a larger one, without a copy.
  using WideRef = Eigen::Ref<const Wide, 0, Eigen::OuterStride<>>;

  PseudoInverse(int rows, int cols);
  /// condMax > 1, damping > 0 (checked by the caller at initialization).
  void compute(const WideRef& A, double condMax, double damping);

  const Eigen::MatrixXd& pinv() const { return pinv_; }           ///< n x 6
  const Eigen::MatrixXd& nullProjector() const { return null_; }  ///< n x n
  /// Undamped sigma_max / sigma_min; at most 1 / sqrt(eps) ~ 6.7e7 (see compute), inf for A = 0.
  double cond() const { return cond_; }
  bool damped() const { return lambda2_ > 0.0; }
  double lambda() const;  ///< the damping lambda used

 private:
  Eigen::SelfAdjointEigenSolver<Mat6> eig_;
  Mat6 gram_;
  Vec6 gain_;
  Eigen::MatrixXd atu_, pinv_, null_;
  double cond_ = 1.0;
  double lambda2_ = 0.0;
};

}  // namespace ff::ctrl
