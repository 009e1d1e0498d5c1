// Test-only C interface to the dynamics core, so that the Pinocchio oracle (pytest, ctypes) can
// call it with plain double arrays. Built into the build directory, never shipped in dist/.
// Every function builds the default model of DESIGN §2 with the given payload (10 parameters in
// our pi order, or NULL for none), takes x = (p_b[3], quat_b[4] (w, x, y, z), q[nj]) and returns
// 0 on success, 1 on error (message in ffdyn_last_error()). Matrices are written row-major.
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "freefloat/dynamics/api.hpp"

using namespace ff::dyn;

namespace {

thread_local std::string lastError;

template <typename M>
void put(const M& m, double* out) {
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out[i * m.cols() + j] = m(i, j);
}

template <typename F>
int guarded(F&& f) {
  try {
    f();
    return 0;
  } catch (const std::exception& e) {
    lastError = e.what();
    return 1;
  }
}

struct Eval {
  Model model;
  Data data;
  VecX v;
  Eval(const double* payload, const double* x, const double* vel)
      : model(make(payload)), data(model), v(VecX::Zero(model.nv)) {
    const Quat Q(x[3], x[4], x[5], x[6]);
    forwardKinematics(model, data, Vec3(x[0], x[1], x[2]), Q,
                      Eigen::Map<const VecX>(x + 7, model.nj));
    if (vel) v = Eigen::Map<const VecX>(vel, model.nv);
  }
  static Model make(const double* payload) {
    Model m = buildModel(RobotParams());
    if (payload) m.payloadPi = Eigen::Map<const Vec10>(payload);
    return m;
  }
  VecX vec(const double* p) const { return Eigen::Map<const VecX>(p, model.nv); }
};

}  // namespace

extern "C" {

const char* ffdyn_last_error() { return lastError.c_str(); }
int ffdyn_nv() { return buildModel(RobotParams()).nv; }

int ffdyn_kinematics(const double* payload, const double* x, double* oMi, double* oMee) {
  return guarded([&] {
    Eval e(payload, x, nullptr);
    for (int k = 0; k <= e.model.nj; ++k) {
      put(e.data.oMi[k].R, oMi + 12 * k);
      put(e.data.oMi[k].p.transpose(), oMi + 12 * k + 9);
    }
    put(e.data.oMee.R, oMee);
    put(e.data.oMee.p.transpose(), oMee + 9);
  });
}

int ffdyn_crba(const double* payload, const double* x, double* M) {
  return guarded([&] {
    Eval e(payload, x, nullptr);
    crba(e.model, e.data);
    put(e.data.M, M);
  });
}

int ffdyn_coriolis(const double* payload, const double* x, const double* v, double* C,
                   double* nle) {
  return guarded([&] {
    Eval e(payload, x, v);
    coriolisMatrix(e.model, e.data, e.v);
    nonLinearEffects(e.model, e.data, e.v);
    put(e.data.C, C);
    put(e.data.nle, nle);
  });
}

int ffdyn_jacobian(const double* payload, const double* x, const double* v, double* J, double* dJ,
                   double* nu) {
  return guarded([&] {
    Eval e(payload, x, v);
    computeJacobianTimeVariation(e.model, e.data, e.v);
    put(e.data.J, J);
    put(e.data.dJ, dJ);
    computeVelocities(e.model, e.data, e.v);
    put(e.data.nu, nu);
  });
}

int ffdyn_ee_acceleration(const double* payload, const double* x, const double* v,
                          const double* vdot, double* aee) {
  return guarded([&] {
    Eval e(payload, x, v);
    computeJacobianTimeVariation(e.model, e.data, e.v);
    put(eeAcceleration(e.model, e.data, e.vec(vdot)), aee);
  });
}

int ffdyn_forward_dynamics(const double* payload, const double* x, const double* v,
                           const double* tau, double* ddq) {
  return guarded([&] {
    Eval e(payload, x, v);
    forwardDynamics(e.model, e.data, e.v, e.vec(tau));
    put(e.data.ddq, ddq);
  });
}

int ffdyn_base_acceleration(const double* payload, const double* x, const double* v,
                            const double* qdd, double* ddq) {
  return guarded([&] {
    Eval e(payload, x, v);
    baseAccelerationFromJoints(e.model, e.data, e.v, Eigen::Map<const VecX>(qdd, e.model.nj));
    put(e.data.ddq, ddq);
  });
}

int ffdyn_momentum(const double* payload, const double* x, const double* v, double* h, double* ke) {
  return guarded([&] {
    Eval e(payload, x, v);
    put(momentum(e.model, e.data, e.v), h);
    *ke = kineticEnergy(e.model, e.data, e.v);
  });
}

int ffdyn_inverted_chain(const double* payload, const double* x, const double* v, double* T,
                         double* dT, double* Hp, double* Cp) {
  return guarded([&] {
    Eval e(payload, x, v);
    crba(e.model, e.data);
    coriolisMatrix(e.model, e.data, e.v);
    computeJacobianTimeVariation(e.model, e.data, e.v);
    invertedChain(e.model, e.data);
    put(e.data.T, T);
    put(e.data.dT, dT);
    put(e.data.Hp, Hp);
    put(e.data.Cp, Cp);
  });
}

int ffdyn_spatial_inertia(const double* pi, const double* v, double* M6, double* C6) {
  return guarded([&] {
    const Vec10 p = Eigen::Map<const Vec10>(pi);
    put(spatialInertia(p), M6);
    put(inertiaCoriolis(Eigen::Map<const Vec6>(v), p), C6);
  });
}

int ffdyn_regressors(const double* nu, const double* eta, const double* deta, const double* a,
                     double* Y, double* W) {
  return guarded([&] {
    const Eigen::Map<const Vec6> n(nu);
    put(regressorY(n, Eigen::Map<const Vec6>(eta), Eigen::Map<const Vec6>(deta)), Y);
    put(regressorW(n, Eigen::Map<const Vec6>(a)), W);
  });
}

int ffdyn_inertia_parameters(double mass, const double* com, const double* inertia6, double* pi) {
  return guarded([&] {
    TargetParams t;
    t.mass = mass;
    std::memcpy(t.com.data(), com, 3 * sizeof(double));
    std::memcpy(t.inertia.data(), inertia6, 6 * sizeof(double));
    put(t.pi(), pi);
  });
}

}  // extern "C"

// ---------------------------------------------------------------- trees
// A tree given in full: nj joints, parent[nj] (0 = the base), eeJoint (1..nj), and spec =
// (basePi[10], per joint (R[9] row-major, p[3] in the parent's frame, linkPi[10]),
// eePlacement (R[9], p[3]) in eeJoint's frame, payloadPi[10]), 10 + 22 nj + 22 doubles.

namespace {

SE3 se3(const double* a) {
  SE3 M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M.R(i, j) = a[3 * i + j];
  M.p = Vec3(a[9], a[10], a[11]);
  return M;
}

Model treeModel(int nj, const int* parent, int eeJoint, const double* spec) {
  std::vector<int> par(parent, parent + (nj > 0 ? nj : 0));
  std::vector<SE3> placements;
  std::vector<Vec10> links;
  for (int i = 0; i < nj; ++i) {
    const double* joint = spec + 10 + 22 * i;
    placements.push_back(se3(joint));
    links.push_back(Eigen::Map<const Vec10>(joint + 12));
  }
  const double* ee = spec + 10 + 22 * nj;
  return buildTreeModel(Eigen::Map<const Vec10>(spec), par, placements, links, eeJoint, se3(ee),
                        Eigen::Map<const Vec10>(ee + 12));
}

}  // namespace

extern "C" {

/// Builds the tree (0, or 1 with the message of the refusal in ffdyn_last_error()).
int ffdyn_tree_build(int nj, const int* parent, int eeJoint, const double* spec) {
  return guarded([&] { treeModel(nj, parent, eeJoint, spec); });
}

/// The tree through RobotParams (parent and eeJoint as RobotParams takes them, the default
/// bodies and placements otherwise): validate() and buildModel(), 0 or 1 with the message.
int ffdyn_tree_params(int nj, const int* parent, int eeJoint) {
  return guarded([&] {
    RobotParams r;
    r.nj = nj;
    for (int i = 0; i < kMaxJoints && i < nj; ++i) r.parent[i] = parent[i];
    r.eeJoint = eeJoint;
    buildModel(r);
  });
}

/// Everything for state x = (p_b[3], quat_b[4] (w, x, y, z), q[nj]), v, vdot and tau (nv each),
/// written one after the other into out: oMi ((nj+1) x 12: R row-major, p), oMee (12), M, C
/// (nv x nv), nle (nv), rnea(v, vdot) (nv), J, dJ (6 x nv), nu (6), aee = J vdot + dJ v (6),
/// forwardDynamics(tau) (nv), baseAccelerationFromJoints(qdd = vdot's joint part) (nv),
/// momentum (6), kinetic energy (1), T, dT, H', C' (nv x nv), the task rows of H' and C' from
/// crbaTopRows, coriolisMatrixTopRows, updateJacobianTimeVariation and invertedChainTaskRows on
/// a fresh Data (6 x nv each), baseTwistFromEe(nu, qd) (6).
int ffdyn_tree_eval(int nj, const int* parent, int eeJoint, const double* spec, const double* x,
                    const double* vel, const double* vdot, const double* tau, double* out) {
  return guarded([&] {
    const Model m = treeModel(nj, parent, eeJoint, spec);
    const int nv = m.nv;
    Data d(m);
    const VecX v = Eigen::Map<const VecX>(vel, nv), a = Eigen::Map<const VecX>(vdot, nv);
    const Vec3 pb(x[0], x[1], x[2]);
    const Quat Q(x[3], x[4], x[5], x[6]);
    const VecX q = Eigen::Map<const VecX>(x + 7, nj);
    double* o = out;
    const auto emit = [&o](const auto& mat) {
      put(mat, o);
      o += mat.size();
    };
    forwardKinematics(m, d, pb, Q, q);
    for (int k = 0; k <= nj; ++k) {
      emit(d.oMi[k].R);
      emit(d.oMi[k].p.transpose());
    }
    emit(d.oMee.R);
    emit(d.oMee.p.transpose());
    crba(m, d);
    emit(d.M);
    coriolisMatrix(m, d, v);
    emit(d.C);
    nonLinearEffects(m, d, v);
    emit(d.nle);
    emit(rnea(m, d, v, a));
    computeJacobianTimeVariation(m, d, v);
    emit(d.J);
    emit(d.dJ);
    emit(d.nu);
    emit(eeAcceleration(m, d, a));
    Data fd(m);
    forwardKinematics(m, fd, pb, Q, q);
    forwardDynamics(m, fd, v, Eigen::Map<const VecX>(tau, nv));
    emit(fd.ddq);
    baseAccelerationFromJoints(m, fd, v, a.tail(nj));
    emit(fd.ddq);
    emit(momentum(m, d, v));
    const Eigen::Matrix<double, 1, 1> ke(kineticEnergy(m, d, v));
    emit(ke);
    crba(m, d);
    coriolisMatrix(m, d, v);
    computeJacobianTimeVariation(m, d, v);
    invertedChain(m, d);
    emit(d.T);
    emit(d.dT);
    emit(d.Hp);
    emit(d.Cp);
    Data top(m);
    forwardKinematics(m, top, pb, Q, q);
    crbaTopRows(m, top);
    coriolisMatrixTopRows(m, top, v);
    computeJacobian(m, top);
    updateJacobianTimeVariation(m, top, v);
    invertedChainTaskRows(m, top);
    emit(top.Hp.topRows(6));
    emit(top.Cp.topRows(6));
    emit(baseTwistFromEe(m, d, d.nu, v.tail(nj)));
  });
}

}  // extern "C"
