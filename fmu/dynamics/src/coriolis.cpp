// Christoffel-consistent Coriolis matrix, the factorization of Pinocchio's computeCoriolisMatrix
// (so that it is equal to Pinocchio's, not just consistent with it). Per body k, with world-frame
// Jacobian J_k, velocity v_k, inertia Y_k:
//   C = sum_k J_k^T (Y_k dJ_k + B_k J_k),  B_k = 1/2 (v_k x* Y_k - Y_k v_k x) + 1/2 [Y_k v_k]x̄,
// where [f]x̄ m = m x* f. B_k + B_k^T = dY_k/dt, hence dM/dt - 2C is skew-symmetric.
// Summed over subtrees it becomes the two-pass algorithm below; C(i, j) = 0 where neither joint
// is an ancestor of the other.
#include <array>

#include "checks.hpp"

namespace ff::dyn {
namespace {

/// B_k of one body (see the file comment), for Y = [[m 1, -[h]x], [[h]x, I]] (the form of every
/// world-frame inertia of the core) and v = (v_l, w). With the identities
/// [a]x [b]x - [b]x [a]x = [a x b]x and [a]x [b]x = b a^T - (a.b) 1, the 6 x 6 products
/// v x* Y and Y v x reduce to
///   B = [[0, [a]x], [0, 1/2 ([w]x I - I [w]x - h v_l^T - v_l h^T + 2 (v_l.h) 1 - [n]x)]],
///   a = h x w - m v_l,   n = h x v_l + I w   ((-a, n) = Y v),
/// a tenth of the flops of the dense form (equal to it up to rounding).
Mat6 coriolisFactor(const Mat6& Y, const Vec6& v) {
  const double m = Y(0, 0);
  const Vec3 h(Y(5, 1), Y(3, 2), Y(4, 0));  // from the block [h]x
  const Mat3 I = Y.bottomRightCorner<3, 3>();
  const Vec3 vl = v.head<3>(), w = v.tail<3>();
  const Vec3 a = h.cross(w) - m * vl;
  const Vec3 n = h.cross(vl) + I * w;
  const Mat3 W = skew(w);
  Mat3 D;
  D.noalias() = W * I;
  D.noalias() -= I * W;
  D.noalias() -= h * vl.transpose();
  D.noalias() -= vl * h.transpose();
  D.diagonal().array() += 2.0 * vl.dot(h);
  D -= skew(n);
  Mat6 B;
  B.leftCols<3>().setZero();
  B.topRightCorner<3, 3>() = skew(a);
  B.bottomRightCorner<3, 3>() = 0.5 * D;
  return B;
}

/// dF/dv of the columns [c, c + w) of body k: Ycrb_k dS + B_k S.
template <int w>
void forceDerivative(Data& data, int k, int c) {
  auto& ws = data.ws;
  ws.dFdv.middleCols<w>(c).noalias() = ws.oYcrb[k] * ws.dJw.middleCols<w>(c);
  ws.dFdv.middleCols<w>(c).noalias() += ws.B[k] * ws.Jw.middleCols<w>(c);
}

/// Calls f(col, width) for the maximal runs of consecutive columns of the joints j in [from, nj]
/// with in[j] set (in DFS numbering a subtree is one run; on a serial chain, all of them).
template <typename F>
void forRuns(int from, int nj, const bool* in, F&& f) {
  for (int j = from; j <= nj;) {
    if (!in[j]) {
      ++j;
      continue;
    }
    int end = j + 1;
    while (end <= nj && in[end]) ++end;
    f(detail::colOf(j), end - j);
    j = end;
  }
}

/// The base rows of C (w = 6): every column is a descendant, C(0, j) = S_0^T dFdv_j.
void coriolisBaseRows(const Model& model, Data& data) {
  auto& ws = data.ws;
  forceDerivative<6>(data, 0, 0);
  data.C.block(0, 0, 6, model.nv).noalias() =
      ws.Jw.middleCols<6>(0).transpose() * ws.dFdv.rightCols(model.nv);
}

/// The row of C of joint k (column c).
void coriolisJointRow(const Model& model, Data& data, int k) {
  auto& ws = data.ws;
  const int c = detail::colOf(k);
  const auto S = ws.Jw.col(c);
  forceDerivative<1>(data, k, c);
  // descendants (and k itself): C(k, j) = S_k^T dFdv_j
  std::array<bool, kMaxJoints + 1> sub{};
  sub[k] = true;
  for (int j = k + 1; j <= model.nj; ++j) {
    const int p = detail::parentOf(model, j);
    sub[j] = p >= k && sub[p];
  }
  forRuns(k, model.nj, sub.data(), [&](int col, int n) {
    data.C.block(c, col, 1, n).noalias() = S.transpose() * ws.dFdv.middleCols(col, n);
  });
  // ancestors (the base's six columns and the joints on the path): C(k, j) = (Ycrb_k S_k)^T dJ_j
  // + S_k^T B_k J_j, in runs of consecutive columns (a serial chain: the one run [0, c))
  const Vec6 Ag = ws.oYcrb[k] * S;
  const Eigen::Matrix<double, 1, 6> SB = S.transpose() * ws.B[k];
  const auto ancestorRun = [&](int col, int n) {
    data.C.block(c, col, 1, n).noalias() = Ag.transpose() * ws.dJw.middleCols(col, n);
    data.C.block(c, col, 1, n).noalias() += SB * ws.Jw.middleCols(col, n);
  };
  std::array<bool, kMaxJoints + 1> anc{};
  for (int a = detail::parentOf(model, k); a > 0; a = detail::parentOf(model, a)) anc[a] = true;
  if (k > 1 && anc[1]) {  // the run of the base's columns goes on through joint 1
    int end = 2;
    while (end < k && anc[end]) ++end;
    ancestorRun(0, detail::colOf(end));
    forRuns(end, k - 1, anc.data(), ancestorRun);
  } else {
    ancestorRun(0, 6);
    forRuns(1, k - 1, anc.data(), ancestorRun);
  }
}

/// Velocities, the factors B_k summed over subtrees, composite inertias: what every row needs.
void coriolisPrelude(const Model& model, Data& data, const VecX& v) {
  auto& ws = data.ws;
  detail::bodyVelocities(model, data, v);
  for (int k = 0; k <= model.nj; ++k) ws.B[k] = coriolisFactor(ws.oY[k], ws.ov[k]);
  detail::compositeInertias(model, data);
  for (int k = model.nj; k >= 1; --k) ws.B[detail::parentOf(model, k)] += ws.B[k];
}

}  // namespace

void coriolisMatrix(const Model& model, Data& data, const VecX& v) {
  detail::checkData("coriolisMatrix", model, data);
  detail::checkVector("coriolisMatrix", "v", v, model.nv);
  coriolisPrelude(model, data, v);
  for (int k = model.nj; k >= 1; --k) coriolisJointRow(model, data, k);
  coriolisBaseRows(model, data);
}

void coriolisMatrixTopRows(const Model& model, Data& data, const VecX& v) {
  detail::checkData("coriolisMatrixTopRows", model, data);
  detail::checkVector("coriolisMatrixTopRows", "v", v, model.nv);
  coriolisPrelude(model, data, v);
  // The base rows read dF/dv of every column; the joint rows themselves are not formed.
  for (int k = model.nj; k >= 1; --k) forceDerivative<1>(data, k, detail::colOf(k));
  coriolisBaseRows(model, data);
}

}  // namespace ff::dyn
