// Pseudo-inverse of a wide task matrix (6 x n, n >= 6) with damping near singular poses.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>

namespace ff::ctrl {

/// Computes A^+ = V diag(sigma / (sigma^2 + lambda^2)) U^T and the null-space projector
/// 1 - A^+ A from a thin SVD (workspace sized once).
///
/// lambda = 0 while cond(A) = sigma_max / sigma_min <= condMax, i.e. the exact Moore-Penrose
/// inverse. Past the threshold the damping grows continuously (variable damping,
/// Nakamura-Hanafusa / Chiaverini): with eps = sigma_max / condMax,
///     lambda^2 = (1 - (sigma_min / eps)^2) (damping sigma_max)^2,
/// so it is 0 exactly at the threshold and reaches (damping sigma_max)^2 at a true singularity.
/// The relative damping keeps the parameter unit-free (the rows of H_em mix kg m and kg m^2).
class PseudoInverse {
 public:
  PseudoInverse(int rows, int cols);
  /// condMax > 1, damping > 0 (checked by the caller at initialization).
  void compute(const Eigen::MatrixXd& A, double condMax, double damping);

  const Eigen::MatrixXd& pinv() const { return pinv_; }           ///< n x 6
  const Eigen::MatrixXd& nullProjector() const { return null_; }  ///< n x n
  double cond() const { return cond_; }  ///< undamped sigma_max / sigma_min (inf if singular)
  bool damped() const { return lambda2_ > 0.0; }
  double lambda() const;  ///< the damping lambda used

 private:
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::VectorXd gain_;
  Eigen::MatrixXd pinv_, null_;
  double cond_ = 1.0;
  double lambda2_ = 0.0;
};

}  // namespace ff::ctrl
