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

/// The filtered signals of law 3, the first-order filter L = lambda / (s + lambda) applied to
/// nu, to the part of W quadratic in nu and to f (a continuous state of the FMU).
struct Filtered {
  Vec6 nu;              ///< L[nu]
  ff::dyn::Mat6x10 wq;  ///< L[W(nu, 0)]
  Vec6 f;               ///< L[f]
};

/// The filter in steady state at constant signals: L[x] = x.
Filtered settledFilter(const Signals& in);

/// Law 3, composite_filtered (DESIGN §11; Slotine & Li 1991 §8.8): eq. (25) with the prediction
/// error on filtered signals, ahat' = G (Y^T s + W_f^T R (L[f] - W_f ahat)), where
/// W_f = W(0, a_f) + L[W(nu, 0)] and a_f = lambda (nu - L[nu]) = L[nu'] (no acceleration).
/// Over the held step the filter states are exact exponentials and W_f, L[f] move as
/// c + e^{-lambda t} d, so the law's coefficients vary within the step and no single
/// exponential solves it: the step uses their exact averages over [0, h] (the first Magnus
/// term) in the augmented exponential of the composite law, i.e. it is exact for coefficients
/// held at their step averages, as the composite law is for inputs held at their values at t.
/// `state` is advanced to t + h exactly. lambda = 2 pi cutoff (1/s).
Vec10 compositeFilteredStep(const Vec10& ahat, const Vec10& gammaInv, const Vec6& R, double lambda,
                            const Signals& in, Filtered& state, double h);

/// Physical-consistency projection: the pseudo-inertia J(pi) = [[Sigma, h], [h^T, m]],
/// Sigma = tr(I_O)/2 1 - I_O, is made positive semidefinite by clipping its negative
/// eigenvalues (nearest PSD matrix in the Frobenius norm of J). J >= 0 holds exactly when
/// m >= 0 and the inertia about the CoM is that of a real mass distribution; it never divides by
/// m. Returns pi unchanged (bit-exactly) when J is already PSD (to 1e-12 of its largest
/// eigenvalue).
Vec10 projectConsistent(const Vec10& pi, bool* changed = nullptr);

}  // namespace ff::adapt
