// Recursive Newton-Euler inverse dynamics (RBDA §5.3) in the world frame, no gravity:
//   a_k = a_{parent(k)} + S_k qdd_k + dS_k qd_k,  f_k = Y_k a_k + v_k x* Y_k v_k,
//   tau_k = S_k^T sum_{j in subtree(k)} f_j.
#include "checks.hpp"

namespace ff::dyn {
namespace detail {

void rneaInto(const Model& model, Data& data, const VecX& v, const VecX* a, VecX& out) {
  auto& ws = data.ws;
  bodyVelocities(model, data, v);
  ws.oa[0].noalias() = ws.dJw.leftCols<6>() * v.head<6>();  // zero: ov_0 x ov_0
  if (a) ws.oa[0].noalias() += ws.Jw.leftCols<6>() * a->head<6>();
  for (int k = 1; k <= model.nj; ++k) {
    const int c = colOf(k);
    ws.oa[k] = ws.oa[parentOf(model, k)] + ws.dJw.col(c) * v[c];
    if (a) ws.oa[k] += ws.Jw.col(c) * (*a)[c];
  }
  for (int k = 0; k <= model.nj; ++k) {
    const Vec6 h = ws.oY[k] * ws.ov[k];
    ws.of[k].noalias() = ws.oY[k] * ws.oa[k];
    ws.of[k].noalias() += crossForce(ws.ov[k]) * h;
  }
  for (int k = model.nj; k >= 1; --k) {
    out[colOf(k)] = ws.Jw.col(colOf(k)).dot(ws.of[k]);
    ws.of[parentOf(model, k)] += ws.of[k];
  }
  out.head<6>().noalias() = ws.Jw.leftCols<6>().transpose() * ws.of[0];
}

}  // namespace detail

const VecX& rnea(const Model& model, Data& data, const VecX& v, const VecX& a) {
  detail::checkData("rnea", model, data);
  detail::checkVector("rnea", "v", v, model.nv);
  detail::checkVector("rnea", "a", a, model.nv);
  detail::rneaInto(model, data, v, &a, data.tau);
  return data.tau;
}

void nonLinearEffects(const Model& model, Data& data, const VecX& v) {
  detail::checkData("nonLinearEffects", model, data);
  detail::checkVector("nonLinearEffects", "v", v, model.nv);
  detail::rneaInto(model, data, v, nullptr, data.nle);
}

}  // namespace ff::dyn
