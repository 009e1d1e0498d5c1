// End-effector body Jacobian: nu = J v, its time derivative by central differences along an
// exact trajectory, the ee acceleration as the derivative of nu, and the inverse map v_b(nu).
#include <gtest/gtest.h>

#include <cstdio>

#include "helpers.hpp"

using namespace ff::dyn;
using namespace ff::dyn::test;

TEST(Jacobian, MapsVelocityToEeBodyTwist) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(40);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      computeJacobian(m, d);
      computeVelocities(m, d, st.v);
      EXPECT_LT(relErr(d.J * st.v, d.nu), 1e-13);
      // J_b is the adjoint of eeMb, and the base twist is recovered from (nu, qd)
      EXPECT_LT(relErr(d.J.leftCols<6>(), actionMotion(d.eeMb)), 1e-13);
      EXPECT_LT(relErr(baseTwistFromEe(m, d, d.nu, st.v.tail(m.nj)), st.v.head<6>()), 1e-12);
    }
  }
}

TEST(Jacobian, UpdatedTimeVariationIsTheComputedOne) {
  // Reusing J and the body velocities left by another algorithm: the same numbers.
  forPairedStates(41, 10, [](const Model& m, Data& full, Data& upd, const State& st, int s) {
    computeJacobianTimeVariation(m, full, st.v);
    computeJacobian(m, upd);
    if (s % 2 == 0)
      coriolisMatrixTopRows(m, upd, st.v);
    else
      nonLinearEffects(m, upd, st.v);
    updateJacobianTimeVariation(m, upd, st.v);
    EXPECT_EQ(upd.J, full.J);
    EXPECT_EQ(upd.dJ, full.dJ);
    EXPECT_EQ(upd.nu, full.nu);
    EXPECT_NE(full.dJ.norm(), 0.0);
  });
}

TEST(Jacobian, TimeVariationAndEeAccelerationByFiniteDifferences) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(41);
    for (int s = 0; s < 5; ++s) {
      const Trajectory tr(m, rng);
      const double t = 0.4, h = 1e-4;
      auto J = [&](double ts) {
        tr.kinematics(m, d, ts);
        computeJacobian(m, d);
        return MatX(d.J);
      };
      auto nu = [&](double ts) {
        tr.kinematics(m, d, ts);
        computeVelocities(m, d, tr.v(ts));
        return MatX(d.nu);
      };
      // rounding of J and nu: a chain of ~nj placements and one adjoint, rho = nv eps;
      // the factor 2 covers the remainder of the bound (helpers.hpp).
      const auto [dJfd, bJ] = centralDerivative(J, t, h, m.nv * kEps);
      const auto [afd, bA] = centralDerivative(nu, t, h, m.nv * kEps);
      tr.kinematics(m, d, t);
      computeJacobianTimeVariation(m, d, tr.v(t));
      std::printf("dJ vs FD: %.2e (bound 2 x %.2e)\n", (d.dJ - dJfd).cwiseAbs().maxCoeff(), bJ);
      EXPECT_LT((d.dJ - dJfd).cwiseAbs().maxCoeff(), 2 * bJ);
      EXPECT_LT((eeAcceleration(m, d, tr.vdot(t)) - afd).cwiseAbs().maxCoeff(), 2 * bA);
      EXPECT_GT(d.dJ.cwiseAbs().maxCoeff(), 1e4 * bJ);  // the check is not vacuous
    }
  }
}
