// Shared helpers of the dynamics tests: default model, random states, an exactly consistent
// analytic trajectory (for finite differences in time), and error measures.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "freefloat/dynamics/api.hpp"

namespace ff::dyn::test {

constexpr double kEps = 2.220446049250313e-16;

inline Model defaultModel(bool withTarget) {
  return withTarget ? buildModel(RobotParams(), TargetParams()) : buildModel(RobotParams());
}

/// A tree of 14 joints (tests/py/pinmodel.py's TWO_ARMS): two arms of 7 and 5 joints on the
/// base and a 2-joint branch off joint 4 of the first, numbered depth first (arm A 1-4, the
/// branch 5-6, arm A 7-9, arm B 10-14); the chapter's links and placements in turn, the ee and
/// the target on the branch's last joint (6), so that joints on and off the ee chain both hang
/// off every kind of ancestor.
inline Model treeModel() {
  RobotParams r;
  const int parent[14] = {0, 1, 2, 3, 4, 5, 4, 7, 8, 0, 10, 11, 12, 13};
  r.nj = 14;
  for (int i = 0; i < r.nj; ++i) {
    const int k = i % RobotParams::kChapterJoints;
    r.parent[i] = parent[i];
    r.linkMass[i] = r.linkMass[k];
    r.linkCom[i] = r.linkCom[k];
    r.jointXyz[i] = r.jointXyz[k];
    r.jointRpy[i] = r.jointRpy[k];
  }
  r.jointXyz[9] = {-0.3, 0.1, 0.5};  // arm B on the other side of the base
  r.eeJoint = 6;
  return buildModel(r, TargetParams());
}

/// The models the property tests hold for: the chapter's robot with its target, and the tree.
inline std::vector<Model> propertyModels() { return {defaultModel(true), treeModel()}; }

inline VecX q0() {
  const auto a = defaultQ0();
  return Eigen::Map<const VecX>(a.data(), 7);
}

/// A configuration and velocity: base pose anywhere, angles over the full circle.
struct State {
  Vec3 pb;
  Quat Qb;
  VecX q, v;
};

inline State randomState(const Model& m, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  State s;
  s.pb = Vec3(n(rng), n(rng), n(rng));
  s.Qb = Quat(n(rng), n(rng), n(rng), n(rng)).normalized();
  s.q = VecX(m.nj);
  for (int i = 0; i < m.nj; ++i) s.q[i] = u(rng);
  s.v = VecX(m.nv);
  for (int i = 0; i < m.nv; ++i) s.v[i] = (i < 6 ? 0.5 : 1.0) * n(rng);
  return s;
}

/// The tests that compare a cheaper pass with the full one: two Data of each of
/// propertyModels() at the same n random states (seeded), forward kinematics done on both, then
/// check(model, full, part, state, index).
template <typename F>
void forPairedStates(unsigned seed, int n, F&& check) {
  for (const Model& m : propertyModels()) {
    Data full(m), part(m);
    std::mt19937 rng(seed);
    for (int s = 0; s < n; ++s) {
      const State st = randomState(m, rng);
      forwardKinematics(m, full, st.pb, st.Qb, st.q);
      forwardKinematics(m, part, st.pb, st.Qb, st.q);
      check(m, full, part, st, s);
    }
  }
}

/// An analytic motion whose velocity is exactly consistent with its configuration:
/// p_b(t) = p0 + c1 t + c2 t^2 / 2, R_b(t) = R0 exp(t [w]x) (constant body angular rate w),
/// q(t) = q0 + A sin(W t + phi). Then v(t) = (R_b^T pdot_b, w, qdot).
struct Trajectory {
  Vec3 p0, c1, c2, w;
  Quat Q0;
  VecX q0, A, W, phi;

  Trajectory(const Model& m, std::mt19937& rng) {
    const State s = randomState(m, rng);
    std::normal_distribution<double> n(0.0, 1.0);
    p0 = s.pb, Q0 = s.Qb, q0 = s.q;
    c1 = 0.3 * Vec3(n(rng), n(rng), n(rng));
    c2 = 0.3 * Vec3(n(rng), n(rng), n(rng));
    w = 0.5 * Vec3(n(rng), n(rng), n(rng));
    A = VecX(m.nj), W = VecX(m.nj), phi = VecX(m.nj);
    for (int i = 0; i < m.nj; ++i) A[i] = 0.8 * n(rng), W[i] = 1.0 + 0.5 * n(rng), phi[i] = n(rng);
  }
  Quat Qb(double t) const {
    const double a = w.norm() * t;
    return Q0 * Quat(Eigen::AngleAxisd(a, w.normalized()));
  }
  Vec3 pb(double t) const { return p0 + c1 * t + 0.5 * c2 * t * t; }
  VecX q(double t) const { return q0 + A.cwiseProduct((W * t + phi).array().sin().matrix()); }
  VecX v(double t) const {
    VecX v(6 + q0.size());
    v.head<3>() = Qb(t).toRotationMatrix().transpose() * (c1 + c2 * t);
    v.segment<3>(3) = w;
    v.tail(q0.size()) = A.cwiseProduct(W).cwiseProduct((W * t + phi).array().cos().matrix());
    return v;
  }
  /// dv/dt: d/dt (R^T pdot) = R^T pddot - w x (R^T pdot).
  VecX vdot(double t) const {
    VecX a(6 + q0.size());
    const Mat3 Rt = Qb(t).toRotationMatrix().transpose();
    a.head<3>() = Rt * c2 - w.cross(Rt * (c1 + c2 * t));
    a.segment<3>(3).setZero();
    a.tail(q0.size()) =
        -A.cwiseProduct(W).cwiseProduct(W).cwiseProduct((W * t + phi).array().sin().matrix());
    return a;
  }
  void kinematics(const Model& m, Data& d, double t) const {
    forwardKinematics(m, d, pb(t), Qb(t), q(t));
  }
};

/// Largest absolute entry difference relative to the largest entry of ref.
template <typename A, typename B>
double relErr(const A& a, const B& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / std::max(ref.cwiseAbs().maxCoeff(), 1e-300);
}

/// Bound of the central-difference error of d/dt X at t for a smooth X(t) evaluated with
/// relative rounding rho. The error of (X(t+h) - X(t-h)) / 2h is h^2/6 X'''(t) + O(h^4 X^(5))
/// plus rounding rho |X| / h. X''' is estimated by the five-point third difference with the
/// coarser step k = 1e-2, whose own error is O(k^2 X^(5)), i.e. ~1e-4 relative on motions of
/// ~1 rad/s. So the returned bound h^2/6 max|X'''| + rho max|X| / h is nearly exact for the
/// largest entry (the tests print it); callers allow twice it, which covers both remainders.
/// Returns (d/dt X, bound).
template <typename F>
std::pair<MatX, double> centralDerivative(F&& X, double t, double h, double rho) {
  const double k = 1e-2;
  const MatX d1 = (X(t + h) - X(t - h)) / (2 * h);
  const MatX d3 = (X(t + 2 * k) - 2 * X(t + k) + 2 * X(t - k) - X(t - 2 * k)) / (2 * k * k * k);
  const double scale = X(t).cwiseAbs().maxCoeff();
  return {d1, h * h / 6 * d3.cwiseAbs().maxCoeff() + rho * scale / h};
}

}  // namespace ff::dyn::test
