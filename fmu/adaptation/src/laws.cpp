#include "laws.hpp"

#include <Eigen/Eigenvalues>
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

Vec10 compositeStep(const Vec10& ahat, const Vec10& gammaInv, const Vec6& R, const Signals& in,
                    double h) {
  const ff::dyn::Mat6x10 Y = ff::dyn::regressorY(in.nu, in.eta, in.deta);
  const ff::dyn::Mat6x10 W = ff::dyn::regressorW(in.nu, in.a_e);
  const Eigen::Matrix<double, 10, 6> WtR = W.transpose() * R.asDiagonal();
  // eq. (25): ahat' = G (Y^T s + W^T R f) - G W^T R W ahat = b - A ahat.
  Eigen::Matrix<double, 11, 11> M = Eigen::Matrix<double, 11, 11>::Zero();
  M.topLeftCorner<10, 10>() = -(gammaInv.asDiagonal() * (WtR * W)) * h;
  M.topRightCorner<10, 1>() = gammaInv.cwiseProduct(Y.transpose() * in.s + WtR * in.f) * h;
  // exp(h [[-A, b], [0, 0]]) = [[e^{-Ah}, int_0^h e^{-At} dt b], [0, 1]]: the exact solution
  // for any A, singular or not (A has rank <= 6 < 10, so no A^-1 form exists).
  const Eigen::Matrix<double, 11, 11> E = M.exp();
  return E.topLeftCorner<10, 10>() * ahat + E.topRightCorner<10, 1>();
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
