// Pseudo-inverse of a wide task matrix (6 x n, n >= 6) with damping near singular poses.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace ff::ctrl {

/// Computes A^+ = A^T (A A^T + lambda^2 1)^-1 and the null-space projector 1 - A^+ A of a 6 x N
/// matrix. N fixed at compile time makes every product fixed-size; N = Eigen::Dynamic takes any
/// 6 x n with 6 <= n <= MaxN in storage of that fixed capacity (MaxN = ff::dyn::kMaxJoints, the
/// largest arm, is the one instantiated). Neither allocates. The eigenvalues
/// sigma^2 of the 6 x 6 Gram matrix A A^T give cond and the damping; a Cholesky factorization of
/// A A^T + lambda^2 1 gives A^+. With A = U Sigma V^T this is exactly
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
template <int N, int MaxN = N>
class PseudoInverse {
  static_assert(N == Eigen::Dynamic ? MaxN >= 6 : N >= 6 && MaxN == N,
                "a wide task matrix: 6 x N, N >= 6 (N = Dynamic: 6 x n, 6 <= n <= MaxN)");
  static constexpr int kMaxN = MaxN;

 public:
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Task = Eigen::Matrix<double, 6, N, 0, 6, kMaxN>;
  using Inverse = Eigen::Matrix<double, N, 6, 0, kMaxN, 6>;
  using Projector = Eigen::Matrix<double, N, N, 0, kMaxN, kMaxN>;
  using Wide = Eigen::Matrix<double, 6, Eigen::Dynamic>;
  /// A 6 x n matrix, or a block of a larger one, without a copy.
  using WideRef = Eigen::Ref<const Wide, 0, Eigen::OuterStride<>>;

  /// condMax > 1, damping > 0 (checked by the caller at initialization). Throws
  /// std::invalid_argument unless A is 6 x N (6 x n, 6 <= n <= MaxN, for N = Dynamic).
  void compute(const WideRef& A, double condMax, double damping);

  const Inverse& pinv() const { return pinv_; }             ///< N x 6
  const Projector& nullProjector() const { return null_; }  ///< N x N
  /// Undamped sigma_max / sigma_min; at most 1 / sqrt(eps) ~ 6.7e7 (see compute), inf for A = 0.
  double cond() const { return cond_; }
  bool damped() const { return lambda2_ > 0.0; }
  double lambda() const;  ///< the damping lambda used

 private:
  /// A^+ from the eigenvectors of the Gram matrix, gain 0 in the directions with
  /// sigma^2 + lambda^2 <= 0: where the Cholesky factorization does not apply (A = 0, round-off).
  void fromEigenvectors();
  /// x_ = (A A^T + lambda^2 1)^-1 A from the Cholesky factor in llt_.
  void solveGram();

  Task A_;
  Mat6 gram_;
  Eigen::SelfAdjointEigenSolver<Mat6> eig_;
  Eigen::LLT<Mat6> llt_;
  Task x_;  ///< (A A^T + lambda^2 1)^-1 A
  Inverse pinv_;
  Projector null_;
  double cond_ = 1.0;
  double lambda2_ = 0.0;
};

extern template class PseudoInverse<7>;
extern template class PseudoInverse<Eigen::Dynamic, 12>;

}  // namespace ff::ctrl
