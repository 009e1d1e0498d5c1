// Spatial algebra (Featherstone's notation, Pinocchio's (linear, angular) ordering).
#include "freefloat/dynamics/api.hpp"

namespace ff::dyn {

SE3 SE3::operator*(const SE3& bMc) const {
  SE3 aMc;
  aMc.R.noalias() = R * bMc.R;
  aMc.p.noalias() = R * bMc.p;
  aMc.p += p;
  return aMc;
}

SE3 SE3::inverse() const {
  SE3 bMa;
  bMa.R = R.transpose();
  bMa.p.noalias() = -(bMa.R * p);
  return bMa;
}

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Mat3 rpyToRotation(const Vec3& rpy) {
  // DESIGN §2: R = Rx(roll) Ry(pitch) Rz(yaw).
  return (Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()))
      .toRotationMatrix();
}

Mat6 actionMotion(const SE3& aMb) {
  // (v, w)_a = (R v + p x R w, R w)
  Mat6 X;
  X.topLeftCorner<3, 3>() = aMb.R;
  X.topRightCorner<3, 3>().noalias() = skew(aMb.p) * aMb.R;
  X.bottomLeftCorner<3, 3>().setZero();
  X.bottomRightCorner<3, 3>() = aMb.R;
  return X;
}

Mat6 actionForce(const SE3& aMb) {
  // (f, n)_a = (R f, p x R f + R n) = actionMotion(aMb)^-T
  Mat6 X;
  X.topLeftCorner<3, 3>() = aMb.R;
  X.topRightCorner<3, 3>().setZero();
  X.bottomLeftCorner<3, 3>().noalias() = skew(aMb.p) * aMb.R;
  X.bottomRightCorner<3, 3>() = aMb.R;
  return X;
}

Mat6 crossMotion(const Vec6& v) {
  // v x m = (w x m_v + v x m_w, w x m_w)
  Mat6 X;
  const Mat3 W = skew(v.tail<3>());
  X.topLeftCorner<3, 3>() = W;
  X.topRightCorner<3, 3>() = skew(v.head<3>());
  X.bottomLeftCorner<3, 3>().setZero();
  X.bottomRightCorner<3, 3>() = W;
  return X;
}

Mat6 crossForce(const Vec6& v) {
  // v x* f = (w x f, w x n + v x f) = -(v x)^T
  Mat6 X;
  const Mat3 W = skew(v.tail<3>());
  X.topLeftCorner<3, 3>() = W;
  X.topRightCorner<3, 3>().setZero();
  X.bottomLeftCorner<3, 3>() = skew(v.head<3>());
  X.bottomRightCorner<3, 3>() = W;
  return X;
}

}  // namespace ff::dyn
