// Christoffel-consistent Coriolis matrix, the factorization of Pinocchio's computeCoriolisMatrix
// (so that it is equal to Pinocchio's, not just consistent with it). Per body k, with world-frame
// Jacobian J_k, velocity v_k, inertia Y_k:
//   C = sum_k J_k^T (Y_k dJ_k + B_k J_k),  B_k = 1/2 (v_k x* Y_k - Y_k v_k x) + 1/2 [Y_k v_k]x̄,
// where [f]x̄ m = m x* f. B_k + B_k^T = dY_k/dt, hence dM/dt - 2C is skew-symmetric.
// Summed over subtrees it becomes the two-pass algorithm below.
#include "checks.hpp"

namespace ff::dyn {
namespace {

/// B_k of one body (see the file comment).
Mat6 coriolisFactor(const Mat6& Y, const Vec6& v) {
  const Vec6 h = Y * v;
  Mat6 B;
  B.noalias() = crossForce(v) * Y;
  B.noalias() -= Y * crossMotion(v);
  B *= 0.5;
  // [h]x̄ = [[0, -[h_f]x], [-[h_f]x, -[h_n]x]] (m x* h as a linear map of m)
  B.topRightCorner<3, 3>() -= 0.5 * skew(h.head<3>());
  B.bottomLeftCorner<3, 3>() -= 0.5 * skew(h.head<3>());
  B.bottomRightCorner<3, 3>() -= 0.5 * skew(h.tail<3>());
  return B;
}

/// Rows of C for the columns [c, c + w) of body k (w = 6 for the base, 1 for a joint).
template <int w>
void coriolisRows(const Model& model, Data& data, int k, int c) {
  auto& ws = data.ws;
  const auto S = ws.Jw.middleCols<w>(c);
  ws.dFdv.middleCols<w>(c).noalias() = ws.oYcrb[k] * ws.dJw.middleCols<w>(c);
  ws.dFdv.middleCols<w>(c).noalias() += ws.B[k] * S;
  // descendants (and k itself): C(k, j) = S_k^T dFdv_j
  data.C.block(c, c, w, model.nv - c).noalias() = S.transpose() * ws.dFdv.rightCols(model.nv - c);
  if (c == 0) return;
  // ancestors: C(k, j) = (Ycrb_k S_k)^T dJ_j + S_k^T B_k J_j
  const Eigen::Matrix<double, 6, w> Ag = ws.oYcrb[k] * S;
  const Eigen::Matrix<double, w, 6> SB = S.transpose() * ws.B[k];
  data.C.block(c, 0, w, c).noalias() = Ag.transpose() * ws.dJw.leftCols(c);
  data.C.block(c, 0, w, c).noalias() += SB * ws.Jw.leftCols(c);
}

}  // namespace

void coriolisMatrix(const Model& model, Data& data, const VecX& v) {
  detail::checkData("coriolisMatrix", model, data);
  detail::checkVector("coriolisMatrix", "v", v, model.nv);
  auto& ws = data.ws;
  detail::bodyVelocities(model, data, v);
  for (int k = 0; k <= model.nj; ++k) ws.B[k] = coriolisFactor(ws.oY[k], ws.ov[k]);
  detail::compositeInertias(model, data);
  for (int k = model.nj - 1; k >= 0; --k) ws.B[k] += ws.B[k + 1];
  for (int k = model.nj; k >= 1; --k) coriolisRows<1>(model, data, k, detail::colOf(k));
  coriolisRows<6>(model, data, 0, 0);
}

}  // namespace ff::dyn
