// Forward dynamics and the acceleration actuation: M ddq + C v = tau, RNEA(ddq) = tau, the base
// rows of the momentum equations, and conservation of momentum (and of energy without joint
// torques) along integrated free-floating motions.
#include <gtest/gtest.h>

#include <cstdio>

#include "helpers.hpp"

using namespace ff::dyn;
using namespace ff::dyn::test;

namespace {

// Residuals (M ddq + C v vs tau) are backward errors: entries O(1..300) rounded through O(nv)
// products, ~1e-13 relative; 1e-11 leaves a margin of 100.
constexpr double kRel = 1e-11;
// Accelerations themselves (forward errors) carry cond(M) eps: the 3.3 kg links with 0.0056
// kg m^2 against 250 kg give cond(M) up to ~1e5 on random states, i.e. ~2e-11; x50 margin.
constexpr double kSolve = 1e-9;

/// Configuration and velocity of a free-floating motion, integrated by classical RK4.
struct Motion {
  Vec3 p;
  Quat Q;
  VecX q, v;
};

/// d/dt of (p, Q, q, v) with vdot from `accel`: pdot = R v_lin, Qdot = Q (0, w) / 2, qdot = qd.
template <typename Accel>
void rk4Step(const Model& m, Data& d, Motion& x, double h, double t, Accel&& accel) {
  struct D {
    Vec3 p;
    Eigen::Vector4d Q;
    VecX q, v;
  };
  auto f = [&](const Motion& s, double ts) {
    forwardKinematics(m, d, s.p, s.Q, s.q);
    D r;
    r.p = s.Q.toRotationMatrix() * s.v.head<3>();
    r.Q = (s.Q * Quat(0, s.v[3], s.v[4], s.v[5])).coeffs() * 0.5;
    r.q = s.v.tail(m.nj);
    r.v = accel(s, ts);
    return r;
  };
  auto add = [&](const Motion& s, const D& k, double a) {
    return Motion{s.p + a * k.p, Quat(Eigen::Vector4d(s.Q.coeffs() + a * k.Q)), s.q + a * k.q,
                  s.v + a * k.v};
  };
  const D k1 = f(x, t), k2 = f(add(x, k1, h / 2), t + h / 2), k3 = f(add(x, k2, h / 2), t + h / 2),
          k4 = f(add(x, k3, h), t + h);
  x.p += h / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
  x.Q.coeffs() += h / 6 * (k1.Q + 2 * k2.Q + 2 * k3.Q + k4.Q);
  x.Q.normalize();
  x.q += h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q);
  x.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
}

}  // namespace

TEST(ForwardDynamics, SolvesTheEquationsOfMotion) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(30);
    std::normal_distribution<double> n(0.0, 5.0);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      VecX tau(m.nv);
      for (int i = 0; i < m.nv; ++i) tau[i] = n(rng);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      forwardDynamics(m, d, st.v, tau);
      const VecX ddq = d.ddq;
      coriolisMatrix(m, d, st.v);
      EXPECT_LT(relErr(d.M * ddq + d.C * st.v, tau), kRel);
      EXPECT_LT(relErr(rnea(m, d, st.v, ddq), tau), kRel);
    }
  }
}

TEST(ForwardDynamics, BaseAccelerationFromJointsZeroesTheBaseWrench) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(31);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      const VecX qdd = VecX::Random(m.nj);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      baseAccelerationFromJoints(m, d, st.v, qdd);
      const VecX a = d.ddq;
      EXPECT_EQ(a.tail(m.nj), qdd);
      const VecX tau = rnea(m, d, st.v, a);
      // the base wrench vanishes to rounding of O(300) entries
      EXPECT_LT(tau.head<6>().cwiseAbs().maxCoeff(), 1e-10);
      // and forward dynamics with the resulting joint torques reproduces the same motion
      VecX t2 = VecX::Zero(m.nv);
      t2.tail(m.nj) = tau.tail(m.nj);
      forwardDynamics(m, d, st.v, t2);
      EXPECT_LT(relErr(d.ddq, a), kSolve);
    }
  }
}

TEST(Momentum, IsTheBaseRowsOfMvInTheWorld) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(32);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      crba(m, d);
      // (M v)_b is the total momentum at the base origin in base axes
      const Vec6 hb = d.M.topRows<6>() * st.v;
      EXPECT_LT(relErr(momentum(m, d, st.v), actionForce(d.oMi[0]) * hb), 1e-12);
      const double e = 0.5 * st.v.dot(d.M * st.v);
      EXPECT_NEAR(kineticEnergy(m, d, st.v), e, 1e-12 * e);
    }
  }
}

// Free motion (no torques) conserves momentum and energy; imposed joint accelerations with the
// base from the momentum equations conserve momentum. RK4's global error is O(h^4): halving h
// must shrink the drift ~16x (at least 8x), which shows the drift is integration error and not a
// modelling error, and at h = 5 ms over 1 s the drift is below 1e-8 of the momentum scale. The
// tree's free motion is faster (its branch of light links whirls at several rad/s: a drift of
// 1.4e-6 at 5 ms, of order 4 all the same), so it takes h = 1 ms, 5^4 = 625 times less drift.
TEST(Momentum, ConservedAlongIntegratedFreeFloatingMotion) {
  for (const Model& m : propertyModels()) {
    const double step = m.nj == RobotParams::kChapterJoints ? 5e-3 : 1e-3;
    Data d(m);
    std::mt19937 rng(33);
    const State st = randomState(m, rng);
    const VecX zero = VecX::Zero(m.nv);
    auto freeMotion = [&](const Motion& s, double) {
      forwardDynamics(m, d, s.v, zero);
      return VecX(d.ddq);
    };
    auto imposed = [&](const Motion& s, double t) {
      const VecX qdd = VecX::Constant(m.nj, std::sin(3 * t));
      baseAccelerationFromJoints(m, d, s.v, qdd);
      return VecX(d.ddq);
    };
    auto drift = [&](auto&& accel, double h, double& energyDrift) {
      Motion x{st.pb, st.Qb, st.q, st.v};
      forwardKinematics(m, d, x.p, x.Q, x.q);
      const Vec6 h0 = momentum(m, d, x.v);
      const double e0 = kineticEnergy(m, d, x.v);
      const int steps = static_cast<int>(std::lround(1.0 / h));
      for (int k = 0; k < steps; ++k) rk4Step(m, d, x, h, k * h, accel);
      forwardKinematics(m, d, x.p, x.Q, x.q);
      energyDrift = std::abs(kineticEnergy(m, d, x.v) - e0) / e0;
      return (momentum(m, d, x.v) - h0).cwiseAbs().maxCoeff() / h0.cwiseAbs().maxCoeff();
    };
    double e1, e2;
    const double d1 = drift(freeMotion, step, e1), d2 = drift(freeMotion, step / 2, e2);
    std::printf("free motion: momentum drift %.2e (h) %.2e (h/2), energy drift %.2e\n", d1, d2, e1);
    EXPECT_LT(d1, 1e-8);
    EXPECT_LT(e1, 1e-8);
    // Rounding alone: up to 2000 steps, each rounding the momentum by some nv eps ~ 5e-15
    // relative, drift at most ~1e-11 and in practice ~1e-13: the order is checked above 1e-12.
    const double rounding = 1e-12;
    if (d1 > rounding) {
      EXPECT_LT(d2, d1 / 8) << d1 << " " << d2;  // above rounding: order 4
    }
    const double i1 = drift(imposed, step, e1), i2 = drift(imposed, step / 2, e2);
    std::printf("imposed qdd: momentum drift %.2e (h) %.2e (h/2)\n", i1, i2);
    EXPECT_LT(i1, 1e-8);
    if (i1 > rounding) {
      EXPECT_LT(i2, i1 / 8) << i1 << " " << i2;
    }
    EXPECT_GT(std::abs(e1), 1e-6);  // imposed joint motion does change the energy
  }
}
