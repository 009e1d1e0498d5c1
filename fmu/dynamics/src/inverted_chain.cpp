// Inverted-chain quantities of DESIGN §3 (chapter eq. 1-4): with nu = J_b v_b + J_m qd,
//   T = [[J_b^-1, -J_b^-1 J_m], [0, 1]],  H' = T^T M T,  C' = T^T M dT + T^T C T,
//   dT = [[-J_b^-1 dJ_b J_b^-1, J_b^-1 dJ_b J_b^-1 J_m - J_b^-1 dJ_m], [0, 0]].
// J_b = Ad(eeMb) is invertible in closed form: J_b^-1 = Ad(bMee).
#include "checks.hpp"

namespace ff::dyn {

namespace {

/// The rows of T and dT that change with the configuration: T = [[J_b^-1, -J_b^-1 J_m], [0, 1]].
/// (Blocks with six rows known at compile time: the products are unrolled over them.)
void transformRows(const Model& model, Data& data) {
  const int nj = model.nj;
  const Mat6 Jbi = actionMotion(data.eeMb.inverse());
  const Mat6 dJbi = -Jbi * data.dJ.leftCols<6>() * Jbi;  // d/dt J_b^-1
  const auto Jm = data.J.rightCols(nj);
  data.T.topLeftCorner<6, 6>() = Jbi;
  data.T.topRows<6>().rightCols(nj).noalias() = -Jbi * Jm;
  data.dT.topLeftCorner<6, 6>() = dJbi;
  auto dB = data.dT.topRows<6>().rightCols(nj);
  dB.noalias() = -dJbi * Jm;
  dB.noalias() -= Jbi * data.dJ.rightCols(nj);
}

}  // namespace

void invertedChain(const Model& model, Data& data) {
  detail::checkData("invertedChain", model, data);
  auto& ws = data.ws;
  transformRows(model, data);
  ws.nn1.noalias() = data.M * data.T;
  data.Hp.noalias() = data.T.transpose() * ws.nn1;
  ws.nn1.noalias() = data.M * data.dT;
  ws.nn1.noalias() += data.C * data.T;
  data.Cp.noalias() = data.T.transpose() * ws.nn1;
}

void invertedChainTaskRows(const Model& model, Data& data) {
  detail::checkData("invertedChainTaskRows", model, data);
  const int nj = model.nj;
  // T = [[A, B], [0, 1]] with A = J_b^-1, B = -A J_m, so the first six rows of T^T X are
  // A^T X_top: H'_top = A^T (M T)_top, C'_top = A^T (M dT + C T)_top, and the top rows of
  // M T are M_bb [A, B] + [0, M_bm] (C T and M dT alike; dT has no bottom rows).
  transformRows(model, data);
  const Mat6 A = data.T.topLeftCorner<6, 6>();
  const Mat6 dA = data.dT.topLeftCorner<6, 6>();
  const Mat6 Mbb = data.M.topLeftCorner<6, 6>();
  const Mat6 Cbb = data.C.topLeftCorner<6, 6>();
  const auto B = data.T.topRows<6>().rightCols(nj);
  const auto dB = data.dT.topRows<6>().rightCols(nj);
  Mat6X& top = data.ws.topRows;
  top.leftCols<6>().noalias() = Mbb * A;
  top.rightCols(nj) = data.M.topRows<6>().rightCols(nj);
  top.rightCols(nj).noalias() += Mbb * B;
  data.Hp.topRows<6>().noalias() = A.transpose() * top;
  top.leftCols<6>().noalias() = Mbb * dA;
  top.leftCols<6>().noalias() += Cbb * A;
  top.rightCols(nj) = data.C.topRows<6>().rightCols(nj);
  top.rightCols(nj).noalias() += Mbb * dB;
  top.rightCols(nj).noalias() += Cbb * B;
  data.Cp.topRows<6>().noalias() = A.transpose() * top;
}

Vec6 baseTwistFromEe(const Model& model, Data& data, const Vec6& nu, const VecX& qd) {
  detail::checkData("baseTwistFromEe", model, data);
  detail::checkVector("baseTwistFromEe", "nu", nu, 6);
  detail::checkVector("baseTwistFromEe", "qd", qd, model.nj);
  Vec6 r = nu;
  r.noalias() -= data.J.rightCols(model.nj) * qd;
  return actionMotion(data.eeMb.inverse()) * r;
}

}  // namespace ff::dyn
