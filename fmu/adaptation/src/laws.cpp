#include "laws.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

namespace ff::adapt {

namespace {
using Mat4 = Eigen::Matrix4d;
using Mat3 = Eigen::Matrix3d;

// pi = (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) (DESIGN §3).
Mat3 inertiaTensor(const Vec10& pi) {
  Mat3 I;
  I << pi[4], pi[7], pi[9],  //
      pi[7], pi[5], pi[8],   //
      pi[9], pi[8], pi[6];
  return I;
}

Mat4 pseudoInertia(const Vec10& pi) {
  const Mat3 I = inertiaTensor(pi);
  Mat4 J = Mat4::Zero();
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Mat3::Identity() - I;  // second moment Sigma
  J.topRightCorner<3, 1>() = pi.segment<3>(1);
  J.bottomLeftCorner<1, 3>() = pi.segment<3>(1).transpose();
  J(3, 3) = pi[0];
  return J;
}

Vec10 fromPseudoInertia(const Mat4& J) {
  const Mat3 sigma = J.topLeftCorner<3, 3>();
  const Mat3 I = sigma.trace() * Mat3::Identity() - sigma;  // inverse of Sigma(I_O)
  Vec10 pi;
  pi << J(3, 3), J(0, 3), J(1, 3), J(2, 3), I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(1, 2), I(0, 2);
  return pi;
}
}  // namespace

Vec10 gradientStep(const Vec10& ahat, const Vec10& gammaInv, const Signals& in, double h) {
  const ff::dyn::Mat6x10 Y = ff::dyn::regressorY(in.nu, in.eta, in.deta);
  return ahat + h * gammaInv.cwiseProduct(Y.transpose() * in.s);  // eq. (23)
}

namespace {
using Mat10 = Eigen::Matrix<double, 10, 10>;

/// ahat(h) of ahat' = b - A ahat (A, b constant): from exp(h [[-A, b], [0, 0]]) =
/// [[e^{-Ah}, int_0^h e^{-At} dt b], [0, 1]], exact for any A, singular or not (A = G W^T R W
/// has rank <= 6 < 10, so no A^-1 form exists).
Vec10 linearStep(const Vec10& ahat, const Mat10& A, const Vec10& b, double h) {
  Eigen::Matrix<double, 11, 11> M = Eigen::Matrix<double, 11, 11>::Zero();
  M.topLeftCorner<10, 10>() = -A * h;
  M.topRightCorner<10, 1>() = b * h;
  const Eigen::Matrix<double, 11, 11> E = M.exp();
  return E.topLeftCorner<10, 10>() * ahat + E.topRightCorner<10, 1>();
}
}  // namespace

Vec10 compositeStep(const Vec10& ahat, const Vec10& gammaInv, const Vec6& R, const Signals& in,
                    double h) {
  const ff::dyn::Mat6x10 Y = ff::dyn::regressorY(in.nu, in.eta, in.deta);
  const ff::dyn::Mat6x10 W = ff::dyn::regressorW(in.nu, in.a_e);
  const Eigen::Matrix<double, 10, 6> WtR = W.transpose() * R.asDiagonal();
  // eq. (25): ahat' = G (Y^T s + W^T R f) - G W^T R W ahat = b - A ahat.
  const Mat10 A = gammaInv.asDiagonal() * (WtR * W);
  const Vec10 b = gammaInv.cwiseProduct(Y.transpose() * in.s + WtR * in.f);
  return linearStep(ahat, A, b, h);
}

Filtered settledFilter(const Signals& in) {
  return {in.nu, ff::dyn::regressorW(in.nu, Vec6::Zero()), in.f};
}

Vec10 compositeFilteredStep(const Vec10& ahat, const Vec10& gammaInv, const Vec6& R, double lambda,
                            const Signals& in, Filtered& state, double h) {
  using ff::dyn::Mat6x10;
  const Mat6x10 Y = ff::dyn::regressorY(in.nu, in.eta, in.deta);
  // Within the step (e = e^{-lambda t}): L[nu] = nu + e (L[nu]_0 - nu), a_f = lambda e (nu -
  // L[nu]_0), L[W_q] = W_q + e (L[W_q]_0 - W_q), L[f] = f + e (L[f]_0 - f). W(0, a) is linear in
  // a, so W_f = W_q + e D and L[f] = f + e F.
  const Mat6x10 Wq = ff::dyn::regressorW(in.nu, Vec6::Zero());
  const Mat6x10 D = ff::dyn::regressorW(Vec6::Zero(), lambda * (in.nu - state.nu)) + state.wq - Wq;
  const Vec6 F = state.f - in.f;
  // Averages over [0, h] of e and e^2: (1 - e^{-lambda h}) / (lambda h) and the same at 2 lambda.
  const double e1 = -std::expm1(-lambda * h) / (lambda * h);
  const double e2 = -std::expm1(-2.0 * lambda * h) / (2.0 * lambda * h);
  const Eigen::Matrix<double, 10, 6> WqR = Wq.transpose() * R.asDiagonal();
  const Eigen::Matrix<double, 10, 6> DR = D.transpose() * R.asDiagonal();
  const Mat10 WtRW = WqR * Wq + e1 * (WqR * D + DR * Wq) + e2 * (DR * D);
  const Vec10 WtRf = WqR * in.f + e1 * (WqR * F + DR * in.f) + e2 * (DR * F);
  const Vec10 next = linearStep(ahat, gammaInv.asDiagonal() * WtRW,
                                gammaInv.cwiseProduct(Y.transpose() * in.s + WtRf), h);
  const double decay = std::exp(-lambda * h);  // the filter states at t + h, exactly
  state.nu = in.nu + decay * (state.nu - in.nu);
  state.wq = Wq + decay * (state.wq - Wq);
  state.f = in.f + decay * (state.f - in.f);
  return next;
}

Vec10 projectConsistent(const Vec10& pi, bool* changed) {
  const Mat4 J = pseudoInertia(pi);
  const Eigen::SelfAdjointEigenSolver<Mat4> eig(J);
  // A J that is PSD up to the rounding of its reconstruction is left alone, so a projected
  // estimate is not projected again at every step.
  const double scale = eig.eigenvalues().cwiseAbs().maxCoeff();
  const bool psd = eig.eigenvalues().minCoeff() >= -1e-12 * scale;
  if (changed) *changed = !psd;
  if (psd) return pi;
  const Eigen::Vector4d clipped = eig.eigenvalues().cwiseMax(0.0);
  const Mat4 Jp = eig.eigenvectors() * clipped.asDiagonal() * eig.eigenvectors().transpose();
  return fromPseudoInertia(0.5 * (Jp + Jp.transpose()));
}

}  // namespace ff::adapt
