// End-effector body Jacobian (Pinocchio's LOCAL frame Jacobian) and its time derivative.
//   J = Ad(eeMo) Jw,   d/dt Ad(eeMo) = -(nu_ee,world x) Ad(eeMo) in world terms, so
//   dJ = Ad(eeMo) (dJw - ov_ee x Jw),  ov_ee the world-frame velocity of the last body.
#include "checks.hpp"

namespace ff::dyn {

void computeJacobian(const Model& model, Data& data) {
  detail::checkData("computeJacobian", model, data);
  data.J.noalias() = actionMotion(data.ws.eeMo) * data.ws.Jw;
}

void computeJacobianTimeVariation(const Model& model, Data& data, const VecX& v) {
  detail::checkData("computeJacobianTimeVariation", model, data);
  detail::checkVector("computeJacobianTimeVariation", "v", v, model.nv);
  auto& ws = data.ws;
  detail::bodyVelocities(model, data, v);
  const Mat6 X = actionMotion(ws.eeMo);
  data.J.noalias() = X * ws.Jw;
  ws.dFdv = ws.dJw;  // dFdv is free scratch of the right size here
  ws.dFdv.noalias() -= crossMotion(ws.ov[model.nj]) * ws.Jw;
  data.dJ.noalias() = X * ws.dFdv;
  data.nu.noalias() = data.J * v;
  ws.dJv.noalias() = data.dJ * v;
}

const Vec6& eeAcceleration(const Model& model, Data& data, const VecX& vdot) {
  detail::checkData("eeAcceleration", model, data);
  detail::checkVector("eeAcceleration", "vdot", vdot, model.nv);
  data.aee.noalias() = data.J * vdot;
  data.aee += data.ws.dJv;
  return data.aee;
}

}  // namespace ff::dyn
