// Single rigid body: inertia parameters pi, spatial inertia M_t(pi), its Coriolis factor C_t and
// the regressors Y and W of DESIGN §3. Everything is linear in pi; nothing divides by the mass,
// because the adaptation starts from pi = 0.
#include "freefloat/dynamics/api.hpp"

namespace ff::dyn {
namespace {

/// A(x) with A(x) pi = M_t(pi) x, x = (v, w):
/// M_t x = (m v - h x w, h x v + I_O w) = (m v + [w]x h, -[v]x h + I_O w).
Mat6x10 inertiaTimes(const Vec6& x) {
  const Vec3 v = x.head<3>(), w = x.tail<3>();
  Mat6x10 A = Mat6x10::Zero();
  A.block<3, 1>(0, 0) = v;
  A.block<3, 3>(0, 1) = skew(w);
  A.block<3, 3>(3, 1) = -skew(v);
  // pi order (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) in columns 4..9.
  A(3, 4) = w.x();
  A(4, 5) = w.y();
  A(5, 6) = w.z();
  A(3, 7) = w.y(), A(4, 7) = w.x();
  A(4, 8) = w.z(), A(5, 8) = w.y();
  A(3, 9) = w.z(), A(5, 9) = w.x();
  return A;
}

}  // namespace

Vec10 inertiaParameters(double mass, const Vec3& com, const Mat3& inertiaAboutCom) {
  // Parallel axis: I_O = I_C + m S(c)^T S(c).
  const Mat3 S = skew(com);
  const Mat3 IO = inertiaAboutCom + mass * S.transpose() * S;
  Vec10 pi;
  pi << mass, mass * com, IO(0, 0), IO(1, 1), IO(2, 2), IO(0, 1), IO(1, 2), IO(0, 2);
  return pi;
}

Mat6 spatialInertia(const Vec10& pi) {
  const Vec3 h = pi.segment<3>(1);
  Mat3 IO;
  IO << pi[4], pi[7], pi[9], pi[7], pi[5], pi[8], pi[9], pi[8], pi[6];
  Mat6 Y;
  Y.topLeftCorner<3, 3>() = pi[0] * Mat3::Identity();
  Y.topRightCorner<3, 3>() = -skew(h);
  Y.bottomLeftCorner<3, 3>() = skew(h);
  Y.bottomRightCorner<3, 3>() = IO;
  return Y;
}

Mat6 inertiaCoriolis(const Vec6& v, const Vec10& pi) {
  // (v x*) M_t + M_t (v x) by blocks, v = (v_l, w), W = [w]x: with
  // [a]x [b]x - [b]x [a]x = [a x b]x and [a]x [b]x = b a^T - (a.b) 1,
  //   C_t = [[2 m W, m [v_l]x - S], [m [v_l]x + S, [h x v_l]x + W I_O + I_O W]],
  //   S = [w]x [h]x + [h]x [w]x = h w^T + w h^T - 2 (w.h) 1,
  // a quarter of the flops of the two dense 6 x 6 products (equal to them up to rounding).
  const double m = pi[0];
  const Vec3 h = pi.segment<3>(1);
  Mat3 IO;
  IO << pi[4], pi[7], pi[9], pi[7], pi[5], pi[8], pi[9], pi[8], pi[6];
  const Vec3 vl = v.head<3>(), w = v.tail<3>();
  const Mat3 W = skew(w), mV = m * skew(vl);
  Mat3 S;
  S.noalias() = h * w.transpose();
  S.noalias() += w * h.transpose();
  S.diagonal().array() -= 2.0 * w.dot(h);
  Mat6 C;
  C.topLeftCorner<3, 3>() = 2.0 * m * W;
  C.topRightCorner<3, 3>() = mV - S;
  C.bottomLeftCorner<3, 3>() = mV + S;
  C.bottomRightCorner<3, 3>() = skew(h.cross(vl));
  C.bottomRightCorner<3, 3>().noalias() += W * IO;
  C.bottomRightCorner<3, 3>().noalias() += IO * W;
  return C;
}

Mat6x10 regressorY(const Vec6& nu, const Vec6& eta, const Vec6& deta) {
  // M_t deta + (nu x*) M_t eta + M_t (nu x eta) = A(deta + nu x eta) + (nu x*) A(eta)
  const Vec6 x = deta + crossMotion(nu) * eta;
  Mat6x10 Y = inertiaTimes(x);
  Y.noalias() += crossForce(nu) * inertiaTimes(eta);
  return Y;
}

Mat6x10 regressorW(const Vec6& nu, const Vec6& a) {
  // M_t a + nu x* (M_t nu) = A(a) + (nu x*) A(nu)
  Mat6x10 W = inertiaTimes(a);
  W.noalias() += crossForce(nu) * inertiaTimes(nu);
  return W;
}

}  // namespace ff::dyn
