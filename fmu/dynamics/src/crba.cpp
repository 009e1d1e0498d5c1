// Composite rigid body algorithm (Featherstone, RBDA §6.2) in the world frame:
// M(i, j) = S_i^T Ycrb_i S_j for j an ancestor of (or equal to) i, Ycrb_i the composite inertia
// of the subtree of i (zero where neither joint is an ancestor of the other). On a serial chain
// every earlier column is an ancestor.
#include "checks.hpp"

namespace ff::dyn {
namespace {

/// M(c, j) = M(j, c) for every joint column c and j the base columns and (if allJoints) the
/// columns of c's ancestors and c itself, then the base block.
void crbaUpTo(const Model& model, Data& data, bool allJoints) {
  auto& ws = data.ws;
  detail::compositeInertias(model, data);
  for (int k = model.nj; k >= 1; --k) {
    const int c = detail::colOf(k);
    const Vec6 F = ws.oYcrb[k] * ws.Jw.col(c);  // force per unit rate of joint k
    if (!allJoints) {
      for (int j = 0; j < 6; ++j) data.M(c, j) = data.M(j, c) = F.dot(ws.Jw.col(j));
      continue;
    }
    // k and its ancestors in runs of consecutive joints b..a (one run on a serial chain), the
    // base's columns with the run that reaches joint 1
    for (int a = k; a > 0;) {
      int b = a;
      while (b > 1 && detail::parentOf(model, b) == b - 1) --b;
      for (int j = b == 1 ? 0 : detail::colOf(b); j <= detail::colOf(a); ++j)
        data.M(c, j) = data.M(j, c) = F.dot(ws.Jw.col(j));
      a = detail::parentOf(model, b);
      if (a == 0 && b != 1)
        for (int j = 0; j < 6; ++j) data.M(c, j) = data.M(j, c) = F.dot(ws.Jw.col(j));
    }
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
  crbaUpTo(model, data, true);
}

void crbaTopRows(const Model& model, Data& data) {
  detail::checkData("crbaTopRows", model, data);
  crbaUpTo(model, data, false);
}

}  // namespace ff::dyn
