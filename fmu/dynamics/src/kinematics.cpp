// Forward kinematics: placements, world-frame body inertias and joint columns (all functions of
// the configuration only), and the body velocities of a given v.
#include <array>
#include <cmath>
#include <string>

#include "checks.hpp"

namespace ff::dyn {
namespace detail {

Mat6 transformInertia(const SE3& aMb, const Vec10& pi) {
  // Y_a = X^-T Y_b X^-1 (X = actionMotion(aMb)) is again [[m 1, -[h_a]x], [[h_a]x, I_a]]: with
  // r_a = R r_b + p for every mass element and c = R h_b,
  //   h_a = c + m p,   I_a = R I_b R^T + m (|p|^2 1 - p p^T) + 2 (p.c) 1 - p c^T - c p^T,
  // some 100 flops where the two 6 x 6 products take 900.
  const double m = pi[0];
  const Vec3& p = aMb.p;
  const Vec3 c = aMb.R * pi.segment<3>(1);
  Mat3 Ib;
  Ib << pi[4], pi[7], pi[9], pi[7], pi[5], pi[8], pi[9], pi[8], pi[6];
  Mat3 Ia;
  Ia.noalias() = aMb.R * Ib * aMb.R.transpose();
  Ia.diagonal().array() += m * p.squaredNorm() + 2.0 * p.dot(c);
  Ia.noalias() -= (m * p + c) * p.transpose();
  Ia.noalias() -= p * c.transpose();
  const Vec3 h = c + m * p;
  Mat6 Ya;
  Ya.topLeftCorner<3, 3>() = m * Mat3::Identity();
  Ya.topRightCorner<3, 3>() = -skew(h);
  Ya.bottomLeftCorner<3, 3>() = skew(h);
  Ya.bottomRightCorner<3, 3>() = Ia;
  return Ya;
}

void bodyVelocities(const Model& model, Data& data, const VecX& v) {
  auto& ws = data.ws;
  // World-frame velocities add along the path from the base; columns move with their body,
  // d/dt S = ov x S.
  ws.ov[0].noalias() = ws.Jw.leftCols<6>() * v.head<6>();
  ws.dJw.leftCols<6>().noalias() = crossMotion(ws.ov[0]) * ws.Jw.leftCols<6>();
  for (int k = 1; k <= model.nj; ++k) {
    const int c = colOf(k);
    ws.ov[k] = ws.ov[parentOf(model, k)] + ws.Jw.col(c) * v[c];
    ws.dJw.col(c).noalias() = crossMotion(ws.ov[k]) * ws.Jw.col(c);
  }
}

void compositeInertias(const Model& model, Data& data) {
  auto& ws = data.ws;
  // Parents come before their children, so going down from the last joint a subtree is complete
  // before it is added to its parent; a body's own inertia comes with its first child (a leaf's
  // alone). A serial chain: Ycrb_k = Y_k + Ycrb_(k+1), one sum per body.
  std::array<bool, kMaxJoints + 1> started{};
  for (int k = model.nj; k >= 1; --k) {
    if (!started[k]) ws.oYcrb[k] = ws.oY[k];
    const int p = parentOf(model, k);
    if (started[p]) {
      ws.oYcrb[p] += ws.oYcrb[k];
    } else {
      ws.oYcrb[p] = ws.oY[p] + ws.oYcrb[k];
      started[p] = true;
    }
  }
  if (!started[0]) ws.oYcrb[0] = ws.oY[0];  // no joint at all
}

}  // namespace detail

void forwardKinematics(const Model& model, Data& data, const Vec3& pb, const Quat& Qb,
                       const VecX& q) {
  detail::checkData("forwardKinematics", model, data);
  detail::checkVector("forwardKinematics", "pb", pb, 3);
  detail::checkVector("forwardKinematics", "q", q, model.nj);
  const double n = Qb.norm();
  if (!std::isfinite(n) || std::abs(n - 1.0) > 0.1)
    detail::fail("forwardKinematics",
                 "base quaternion norm " + std::to_string(n) + " is not 1 (w, x, y, z order)");
  auto& ws = data.ws;
  data.oMi[0].R = Quat(Qb.coeffs() / n).toRotationMatrix();
  data.oMi[0].p = pb;
  ws.oY[0] = detail::transformInertia(data.oMi[0], model.basePi);
  ws.Jw.leftCols<6>() = actionMotion(data.oMi[0]);
  for (int k = 1; k <= model.nj; ++k) {
    SE3 joint;  // revolute about the local z axis
    joint.R = Eigen::AngleAxisd(q[k - 1], Vec3::UnitZ()).toRotationMatrix();
    data.oMi[k] = data.oMi[detail::parentOf(model, k)] * (model.jointPlacement[k - 1] * joint);
    ws.oY[k] = detail::transformInertia(data.oMi[k], model.linkPi[k - 1]);
    const Vec3 z = data.oMi[k].R.col(2);
    ws.Jw.col(detail::colOf(k)) << data.oMi[k].p.cross(z), z;
  }
  data.oMee = data.oMi[model.eeJoint] * model.eePlacement;
  ws.eeMo = data.oMee.inverse();
  data.eeMb = ws.eeMo * data.oMi[0];
  // The payload is rigidly fixed to the ee, i.e. part of the ee joint's body (DESIGN §3).
  ws.oY[model.eeJoint] += detail::transformInertia(data.oMee, model.payloadPi);
}

void computeVelocities(const Model& model, Data& data, const VecX& v) {
  detail::checkData("computeVelocities", model, data);
  detail::checkVector("computeVelocities", "v", v, model.nv);
  detail::bodyVelocities(model, data, v);
  data.nu.noalias() = actionMotion(data.ws.eeMo) * data.ws.ov[model.eeJoint];
}

}  // namespace ff::dyn
