// Parameter update laws of the adaptation FMU (DESIGN §6, chapter eqs. 23 and 25), integrated
// exactly over one communication step with the inputs held. Eigen + the dynamics core, no FMI.
#pragma once

#include <freefloat/dynamics/api.hpp>

namespace ff::adapt {

using ff::dyn::Vec10;
using ff::dyn::Vec6;

/// The signals the laws read, all in end-effector body coordinates (DESIGN §5).
struct Signals {
  Vec6 nu;    ///< ee.twist
  Vec6 a_e;   ///< ee.acc
  Vec6 eta;   ///< reference twist
  Vec6 deta;  ///< its derivative
  Vec6 s;     ///< eta - nu
  Vec6 f;     ///< ft.wrench
};

/// Gradient law, eq. (23): ahat' = G Y^T s with Y = Y(nu, eta, deta), constant over the step,
/// so ahat(h) = ahat + h G Y^T s exactly. G = Gamma^-1 (diagonal, as a vector).
Vec10 gradientStep(const Vec10& ahat, const Vec10& gammaInv, const Signals& in, double h);

/// Composite law, eq. (25): ahat' = G (Y^T s + W^T R (f - W ahat)), W = W(nu, a_e). A linear ODE
/// ahat' = b - A ahat with A = G W^T R W (rank <= 6, singular) and b = G (Y^T s + W^T R f);
/// solved exactly through the exponential of the augmented matrix h [[-A, b], [0, 0]].
Vec10 compositeStep(const Vec10& ahat, const Vec10& gammaInv, const Vec6& R, const Signals& in,
                    double h);

/// Physical-consistency projection: the pseudo-inertia J(pi) = [[Sigma, h], [h^T, m]],
/// Sigma = tr(I_O)/2 1 - I_O, is made positive semidefinite by clipping its negative
/// eigenvalues (nearest PSD matrix in the Frobenius norm of J). J >= 0 holds exactly when
/// m >= 0 and the inertia about the CoM is that of a real mass distribution; it never divides by
/// m. Returns pi unchanged (bit-exactly) when J is already PSD (to 1e-12 of its largest
/// eigenvalue).
Vec10 projectConsistent(const Vec10& pi, bool* changed = nullptr);

}  // namespace ff::adapt
