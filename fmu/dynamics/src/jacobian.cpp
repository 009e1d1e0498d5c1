// End-effector body Jacobian (Pinocchio's LOCAL frame Jacobian) and its time derivative.
//   J = Ad(eeMo) Jw,   d/dt Ad(eeMo) = -(nu_ee,world x) Ad(eeMo) in world terms, so
//   dJ = Ad(eeMo) (dJw - ov_ee x Jw),  ov_ee the world-frame velocity of the ee joint's body.
// The columns of joints off the path base -> ee are zero (in both).
#include "checks.hpp"

namespace ff::dyn {
namespace {

/// Joints off the path base -> ee do not move the ee: their columns are zero.
void zeroOffChain(const Model& model, Mat6X& J) {
  for (int k = 1; k <= model.nj; ++k)
    if (!model.eeChain[k - 1]) J.col(detail::colOf(k)).setZero();
}

}  // namespace

void computeJacobian(const Model& model, Data& data) {
  detail::checkData("computeJacobian", model, data);
  data.J.noalias() = actionMotion(data.ws.eeMo) * data.ws.Jw;
  zeroOffChain(model, data.J);
}

namespace {

/// dJ, nu and dJv from data.J and the body velocities (ws.ov, ws.dJw) of v.
void jacobianTimeVariation(const Model& model, Data& data, const VecX& v) {
  auto& ws = data.ws;
  ws.dFdv = ws.dJw;  // dFdv is free scratch of the right size here
  ws.dFdv.noalias() -= crossMotion(ws.ov[model.eeJoint]) * ws.Jw;
  data.dJ.noalias() = actionMotion(ws.eeMo) * ws.dFdv;
  zeroOffChain(model, data.dJ);
  data.nu.noalias() = data.J * v;
  ws.dJv.noalias() = data.dJ * v;
}

}  // namespace

void computeJacobianTimeVariation(const Model& model, Data& data, const VecX& v) {
  detail::checkData("computeJacobianTimeVariation", model, data);
  detail::checkVector("computeJacobianTimeVariation", "v", v, model.nv);
  detail::bodyVelocities(model, data, v);
  computeJacobian(model, data);
  jacobianTimeVariation(model, data, v);
}

void updateJacobianTimeVariation(const Model& model, Data& data, const VecX& v) {
  detail::checkData("updateJacobianTimeVariation", model, data);
  detail::checkVector("updateJacobianTimeVariation", "v", v, model.nv);
  jacobianTimeVariation(model, data, v);
}

const Vec6& eeAcceleration(const Model& model, Data& data, const VecX& vdot) {
  detail::checkData("eeAcceleration", model, data);
  detail::checkVector("eeAcceleration", "vdot", vdot, model.nv);
  data.aee.noalias() = data.J * vdot;
  data.aee += data.ws.dJv;
  return data.aee;
}

}  // namespace ff::dyn
