// Inverted chain (DESIGN §3): Property 1 (H' SPD), Property 2 (dH'/dt - 2C' skew, dH'/dt by
// central differences), the equations of motion in (nu, qd), the block structure of what the
// target adds, and how that compares with C_t.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "helpers.hpp"

using namespace ff::dyn;
using namespace ff::dyn::test;

namespace {

void allInvertedChain(const Model& m, Data& d, const VecX& v) {
  crba(m, d);
  coriolisMatrix(m, d, v);
  computeJacobianTimeVariation(m, d, v);
  invertedChain(m, d);
}

/// [f]x̄ with [f]x̄ m = m x* f.
Mat6 forceBar(const Vec6& f) {
  Mat6 X = Mat6::Zero();
  X.topRightCorner<3, 3>() = -skew(f.head<3>());
  X.bottomLeftCorner<3, 3>() = -skew(f.head<3>());
  X.bottomRightCorner<3, 3>() = -skew(f.tail<3>());
  return X;
}

}  // namespace

TEST(InvertedChain, Property1SymmetricPositiveDefinite) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(50);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      allInvertedChain(m, d, st.v);
      EXPECT_LT(relErr(d.Hp.transpose(), d.Hp), 1e-13);
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatX>(d.Hp).eigenvalues().minCoeff(), 0.0);
      // T maps (nu, qd) to v
      VecX zeta(m.nv);
      zeta << d.nu, st.v.tail(m.nj);
      EXPECT_LT(relErr(d.T * zeta, st.v), 1e-12);
    }
  }
}

TEST(InvertedChain, Property2SkewSymmetryAlongATrajectory) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(51);
    for (int s = 0; s < 5; ++s) {
      const Trajectory tr(m, rng);
      auto H = [&](double t) {
        tr.kinematics(m, d, t);
        allInvertedChain(m, d, tr.v(t));
        return MatX(d.Hp);
      };
      auto T = [&](double t) {
        H(t);
        return MatX(d.T);
      };
      const double t = 0.9, h = 1e-4;
      // H' = T^T M T: three chained products of nv terms each, rho = 3 nv eps (helpers.hpp
      // derives the bound; the factor 2 covers its remainder).
      const auto [dH, bound] = centralDerivative(H, t, h, 3 * m.nv * kEps);
      const auto [dTfd, bT] = centralDerivative(T, t, h, m.nv * kEps);
      H(t);
      const MatX S = dH - 2 * d.Cp;
      const double sym = (0.5 * (S + S.transpose())).cwiseAbs().maxCoeff();
      std::printf("Property 2: max|sym(dH'-2C')| = %.2e, bound 2 x %.2e, max|dH'| = %.2e\n", sym,
                  bound, dH.cwiseAbs().maxCoeff());
      EXPECT_LT(sym, 2 * bound);
      EXPECT_GT(dH.cwiseAbs().maxCoeff(), 1e4 * bound);
      EXPECT_LT((d.dT - dTfd).cwiseAbs().maxCoeff(), 2 * bT);
    }
  }
}

TEST(InvertedChain, EquationsOfMotionInEeCoordinates) {
  // H' zetadot + C' zeta = T^T tau with zeta = (nu, qd), zetadot = (a_e, qdd).
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(52);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      const VecX tau = 5.0 * VecX::Random(m.nv);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      forwardDynamics(m, d, st.v, tau);
      const VecX ddq = d.ddq;
      allInvertedChain(m, d, st.v);
      VecX zeta(m.nv), zetadot(m.nv);
      zeta << d.nu, st.v.tail(m.nj);
      zetadot << eeAcceleration(m, d, ddq), ddq.tail(m.nj);
      const VecX rhs = d.T.transpose() * tau;
      EXPECT_LT(relErr(d.Hp * zetadot + d.Cp * zeta, rhs), 1e-10);
    }
  }
}

// The target is fixed to the root of the inverted chain: in (nu, qd) its Jacobian is the
// constant [1 0]. So it adds M_t to H_e and a 6x6 block to c_e, nothing else. With the
// factorization of the core (Pinocchio's), that block is 1/2 C_t + 1/2 [M_t nu]x̄, not C_t:
// they differ by N = 1/2 (C_t - [M_t nu]x̄) with N nu = 0. Both are skew, so c_e,robot + C_t
// is an equally valid Christoffel-consistent factorization (what the controller uses).
TEST(InvertedChain, TargetEntersOnlyTheEeBlocks) {
  const Model robot = defaultModel(false), full = defaultModel(true);
  Data dr(robot), df(full);
  const Mat6 Mt = spatialInertia(full.payloadPi);
  std::mt19937 rng(53);
  for (int s = 0; s < 20; ++s) {
    const State st = randomState(full, rng);
    forwardKinematics(robot, dr, st.pb, st.Qb, st.q);
    forwardKinematics(full, df, st.pb, st.Qb, st.q);
    allInvertedChain(robot, dr, st.v);
    allInvertedChain(full, df, st.v);
    const MatX dH = df.Hp - dr.Hp, dC = df.Cp - dr.Cp;
    // differences of O(1e3) quantities: rounding ~1e-12 absolute
    const double tol = 1e-10;
    EXPECT_LT((dH.topLeftCorner<6, 6>() - Mt).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT(dH.rightCols(7).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT(dH.bottomRows(7).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT(dC.rightCols(7).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT(dC.bottomRows(7).cwiseAbs().maxCoeff(), tol);
    const Vec6 nu = df.nu;
    const Mat6 Ct = inertiaCoriolis(nu, full.payloadPi);
    const Mat6 Cpin = dC.topLeftCorner<6, 6>();
    EXPECT_LT((Cpin * nu - crossForce(nu) * Mt * nu).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT((Cpin - 0.5 * (Ct + forceBar(Mt * nu))).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT((Cpin + Cpin.transpose()).cwiseAbs().maxCoeff(), tol);
    const Mat6 N = Ct - Cpin;
    EXPECT_LT((N * nu).cwiseAbs().maxCoeff(), tol);
    EXPECT_GT(N.cwiseAbs().maxCoeff(), 1e-3 * Ct.cwiseAbs().maxCoeff());  // N is not zero
    // the robot-only model with C_t added still satisfies the equations of motion in nu
    EXPECT_LT(((dr.Cp.topLeftCorner<6, 6>() + Ct) * nu - df.Cp.topLeftCorner<6, 6>() * nu)
                  .cwiseAbs()
                  .maxCoeff(),
              tol);
  }
}

TEST(InvertedChain, TaskRowsEqualTheTopRowsOfTheFullProduct) {
  // The controller's cheaper pass: the first six rows of H' and C' from the top rows of M, C.
  forPairedStates(51, 10, [](const Model& m, Data& full, Data& rows, const State& st, int) {
    allInvertedChain(m, full, st.v);
    // the controller's sequence: base rows of M and C only, dJ from what they leave
    computeJacobian(m, rows);
    crbaTopRows(m, rows);
    coriolisMatrixTopRows(m, rows, st.v);
    updateJacobianTimeVariation(m, rows, st.v);
    invertedChainTaskRows(m, rows);
    // The same sums in another order: rounding of |H'| ~ 1e3 entries, 1e-12 relative.
    const double h = full.Hp.topRows<6>().norm(), c = full.Cp.topRows<6>().norm();
    EXPECT_LT((rows.Hp.topRows<6>() - full.Hp.topRows<6>()).norm(), 1e-12 * h);
    EXPECT_LT((rows.Cp.topRows<6>() - full.Cp.topRows<6>()).norm(), 1e-12 * c);
    EXPECT_GT(c, 0.0);
  });
}
