// Forward dynamics by factorizing M (LDLT into preallocated storage), and the acceleration
// actuation of the chapter's Remark 1 (base rows of the equations of motion with zero wrench).
#include "checks.hpp"

namespace ff::dyn {

void forwardDynamics(const Model& model, Data& data, const VecX& v, const VecX& tau) {
  detail::checkData("forwardDynamics", model, data);
  detail::checkVector("forwardDynamics", "v", v, model.nv);
  detail::checkVector("forwardDynamics", "tau", tau, model.nv);
  auto& ws = data.ws;
  crba(model, data);
  detail::rneaInto(model, data, v, nullptr, data.nle);
  ws.rhs = tau - data.nle;
  ws.ldlt.compute(data.M);
  if (ws.ldlt.info() != Eigen::Success || !ws.ldlt.isPositive())
    detail::fail("forwardDynamics", "mass matrix is not positive definite (check the inertias)");
  data.ddq = ws.ldlt.solve(ws.rhs);
}

void baseAccelerationFromJoints(const Model& model, Data& data, const VecX& v, const VecX& qdd) {
  detail::checkData("baseAccelerationFromJoints", model, data);
  detail::checkVector("baseAccelerationFromJoints", "v", v, model.nv);
  detail::checkVector("baseAccelerationFromJoints", "qdd", qdd, model.nj);
  auto& ws = data.ws;
  crba(model, data);
  detail::rneaInto(model, data, v, nullptr, data.nle);
  // H_bb vdot_b + H_bm qdd + c_b = 0 (no base wrench)
  Vec6 rhs = -data.nle.head<6>();
  rhs.noalias() -= data.M.topRightCorner(6, model.nj) * qdd;
  ws.ldlt6.compute(data.M.topLeftCorner<6, 6>());
  if (ws.ldlt6.info() != Eigen::Success || !ws.ldlt6.isPositive())
    detail::fail("baseAccelerationFromJoints", "H_bb is not positive definite");
  data.ddq.head<6>() = ws.ldlt6.solve(rhs);
  data.ddq.tail(model.nj) = qdd;
}

}  // namespace ff::dyn
