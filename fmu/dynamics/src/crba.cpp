// Composite rigid body algorithm (Featherstone, RBDA §6.2) in the world frame:
// M(i, j) = S_i^T Ycrb_i S_j for j an ancestor of (or equal to) i, Ycrb_i the composite inertia
// of the subtree of i. On a serial chain every earlier column is an ancestor.
#include <algorithm>

#include "checks.hpp"

namespace ff::dyn {
namespace {

/// M(c, j) = M(j, c) for every joint column c and j <= min(c, last), then the base block.
void crbaUpTo(const Model& model, Data& data, int last) {
  auto& ws = data.ws;
  detail::compositeInertias(model, data);
  for (int k = model.nj; k >= 1; --k) {
    const int c = detail::colOf(k);
    const Vec6 F = ws.oYcrb[k] * ws.Jw.col(c);  // force per unit rate of joint k
    const int jEnd = std::min(c, last);
    for (int j = 0; j <= jEnd; ++j) data.M(c, j) = data.M(j, c) = F.dot(ws.Jw.col(j));
  }
  Mat6 F0, Mbb;
  F0.noalias() = ws.oYcrb[0] * ws.Jw.leftCols<6>();
  Mbb.noalias() = ws.Jw.leftCols<6>().transpose() * F0;
  // exactly symmetric, as the joint rows are (rounding would break it at 1e-16)
  data.M.topLeftCorner<6, 6>() = 0.5 * (Mbb + Mbb.transpose());
}

}  // namespace

void crba(const Model& model, Data& data) {
  detail::checkData("crba", model, data);
  crbaUpTo(model, data, model.nv - 1);
}

void crbaTopRows(const Model& model, Data& data) {
  detail::checkData("crbaTopRows", model, data);
  crbaUpTo(model, data, 5);
}

}  // namespace ff::dyn
