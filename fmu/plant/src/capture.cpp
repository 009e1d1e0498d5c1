#include "capture.hpp"

#include <Eigen/LU>
#include <cmath>

namespace ff::plant {

using namespace ff::dyn;

GraspError graspError(const SE3& oMee, const Vec6& nu, const SE3& oMh, const Vec3& vh,
                      const Vec3& wh) {
  GraspError e;
  e.r = (oMh.p - oMee.p).norm();
  e.angle = Eigen::AngleAxisd(oMee.R.transpose() * oMh.R).angle();
  // The end-effector's origin velocity and angular velocity, world.
  e.v = (vh - oMee.R * nu.head<3>()).norm();
  e.w = (wh - oMee.R * nu.tail<3>()).norm();
  return e;
}

Weld weld(const MatX& Mc, const Mat6X& J, const VecX& vc, const Mat6& Mt, const SE3& eeMh,
          const Vec6& vt) {
  const int nc = static_cast<int>(vc.size());
  const int nv = nc + 6;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + 6, nv + 6);
  K.topLeftCorner(nc, nc) = Mc;
  K.block(nc, nc, 6, 6) = Mt;
  Eigen::MatrixXd G(6, nv);
  G.leftCols(nc) = J;
  G.rightCols(6) = -actionMotion(eeMh);
  K.bottomLeftCorner(6, nv) = G;
  K.topRightCorner(nv, 6) = G.transpose();
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + 6);
  rhs.head(nc) = Mc * vc;
  rhs.segment(nc, 6) = Mt * vt;
  // The saddle-point matrix is symmetric indefinite: LU with full pivoting.
  const Eigen::VectorXd x = K.fullPivLu().solve(rhs);
  Weld w;
  w.vc = x.head(nc);
  w.vt = x.segment(nc, 6);
  // M (V+ - V-) = -Gᵀ Λ: the target receives +Ad(eeMh)ᵀ Λ, the end-effector -Jᵀ Λ.
  w.impulse = x.tail(6);
  return w;
}

Vec10 payloadAtEe(const TargetParams& t, const SE3& eeMh) {
  const Vec3 cH(t.com[0], t.com[1], t.com[2]);
  Mat3 Ic;
  const auto& I = t.inertia;
  Ic << I[0], I[3], I[5], I[3], I[1], I[4], I[5], I[4], I[2];
  return inertiaParameters(t.mass, eeMh.R * cH + eeMh.p, eeMh.R * Ic * eeMh.R.transpose());
}

void resetCapture(PlantState& s) {
  s.captured = 0.0;
  s.graspBefore = 0;
  s.captureMisses = 0.0;
  s.captureTime = 0.0;
  for (double& x : s.captureImpulse) x = 0.0;
  for (int i = 0; i < 9; ++i) s.eeMhR[i] = i % 4 == 0 ? 1.0 : 0.0;
  for (double& x : s.eeMhP) x = 0.0;
  for (double& x : s.payloadPi) x = 0.0;
}

}  // namespace ff::plant
