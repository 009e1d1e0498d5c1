// Coriolis matrix: C v = nle (RNEA), dM/dt - 2C skew-symmetric (dM/dt by central differences
// along an exact trajectory), and a hand-computed single-joint case.
#include <gtest/gtest.h>

#include <cstdio>

#include "helpers.hpp"
#include "single_joint.hpp"

using namespace ff::dyn;
using namespace ff::dyn::test;

TEST(Coriolis, TimesVelocityIsRneaNonlinearEffects) {
  for (bool target : {false, true}) {
    const Model m = defaultModel(target);
    Data d(m);
    std::mt19937 rng(20);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      coriolisMatrix(m, d, st.v);
      nonLinearEffects(m, d, st.v);
      // two algorithms, same quantity, entries O(100): rounding ~1e-13 relative
      EXPECT_LT(relErr(d.C * st.v, d.nle), 1e-12);
    }
  }
}

TEST(Coriolis, TopRowsAreThoseOfTheFullMatrix) {
  // The same arithmetic for the base rows: the same numbers, not just to rounding.
  forPairedStates(22, 10, [](const Model& m, Data& full, Data& top, const State& st, int) {
    coriolisMatrix(m, full, st.v);
    coriolisMatrixTopRows(m, top, st.v);
    EXPECT_EQ(top.C.topRows(6), full.C.topRows(6));
    EXPECT_NE(full.C.topRows(6).norm(), 0.0);
  });
}

TEST(Coriolis, MassMatrixDerivativeMinusTwiceCIsSkew) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(21);
    for (int s = 0; s < 5; ++s) {
      const Trajectory tr(m, rng);
      auto M = [&](double t) {
        tr.kinematics(m, d, t);
        crba(m, d);
        return MatX(d.M);
      };
      const double t = 0.7, h = 1e-4;
      // rounding of M: CRBA sums nv products of O(|M|) terms: rho = nv eps
      const auto [dM, bound] = centralDerivative(M, t, h, m.nv * kEps);
      tr.kinematics(m, d, t);
      coriolisMatrix(m, d, tr.v(t));
      const MatX S = dM - 2 * d.C;
      // C itself is exact to rounding, so the symmetric part of S is bounded by the FD error;
      // the factor 2 covers the remainder of the bound (helpers.hpp).
      const double sym = (0.5 * (S + S.transpose())).cwiseAbs().maxCoeff();
      std::printf("dM/dt - 2C: max|sym| = %.2e, bound 2 x %.2e\n", sym, bound);
      EXPECT_LT(sym, 2 * bound);
      // and the identity is not trivially satisfied: dM/dt is far above the bound
      EXPECT_GT(dM.cwiseAbs().maxCoeff(), 1e4 * bound);
    }
  }
}

TEST(Coriolis, SingleJointByHand) {
  const SingleJoint p;
  const Model m = p.model();
  Data d(m);
  const double th = 0.3, qd = 2.0;
  forwardKinematics(m, d, Vec3::Zero(), Quat::Identity(), VecX::Constant(1, th));
  VecX v = VecX::Zero(7);
  v[6] = qd;
  nonLinearEffects(m, d, v);
  // base at rest: the base rows carry the centripetal force of the link CoM,
  // -m l qd^2 (cos th, sin th, 0), with no moment about the origin; the joint row is zero.
  VecX ref = VecX::Zero(7);
  ref.head<2>() << -p.m * p.l * qd * qd * std::cos(th), -p.m * p.l * qd * qd * std::sin(th);
  EXPECT_LT((d.nle - ref).cwiseAbs().maxCoeff(), 1e-14);
  coriolisMatrix(m, d, v);
  EXPECT_LT((d.C * v - ref).cwiseAbs().maxCoeff(), 1e-14);
}
