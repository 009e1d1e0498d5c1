// Mass matrix (CRBA): against the columns of RNEA, symmetric positive definite, and a
// hand-computed single-joint case.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "helpers.hpp"
#include "single_joint.hpp"

using namespace ff::dyn;
using namespace ff::dyn::test;

// M entries reach ~300 (total mass 250.6 plus lever arms); two independent algorithms agree to
// rounding, ~1e-13 of that scale. 1e-12 relative leaves a margin of ten.
constexpr double kRel = 1e-12;

TEST(Crba, EqualsRneaColumnsAndIsSymmetricPositiveDefinite) {
  for (const Model& m : propertyModels()) {
    Data d(m);
    std::mt19937 rng(10);
    const VecX zero = VecX::Zero(m.nv);
    for (int s = 0; s < 20; ++s) {
      const State st = randomState(m, rng);
      forwardKinematics(m, d, st.pb, st.Qb, st.q);
      crba(m, d);
      MatX Mr(m.nv, m.nv);
      for (int j = 0; j < m.nv; ++j) Mr.col(j) = rnea(m, d, zero, VecX::Unit(m.nv, j));
      EXPECT_LT(relErr(d.M, Mr), kRel);
      EXPECT_EQ(d.M.transpose(), d.M);  // filled symmetric, not just to rounding
      const double lmin = Eigen::SelfAdjointEigenSolver<MatX>(d.M).eigenvalues().minCoeff();
      EXPECT_GT(lmin, 0.0);
    }
  }
}

TEST(Crba, TopRowsAreThoseOfTheFullMatrix) {
  // The same arithmetic for the base rows and columns: the same numbers, not just to rounding.
  forPairedStates(11, 10, [](const Model& m, Data& full, Data& top, const State&, int) {
    crba(m, full);
    crbaTopRows(m, top);
    EXPECT_EQ(top.M.topRows(6), full.M.topRows(6));
    EXPECT_EQ(top.M.leftCols(6), full.M.leftCols(6));
  });
}

TEST(Crba, SingleJointByHand) {
  const SingleJoint p;
  const Model m = p.model();
  Data d(m);
  const double th = 0.3;
  forwardKinematics(m, d, Vec3::Zero(), Quat::Identity(), VecX::Constant(1, th));
  crba(m, d);
  // joint row: the link's inertia about the joint axis
  EXPECT_NEAR(d.M(6, 6), p.c + p.m * p.l * p.l, 1e-14);
  // base-joint coupling: momentum of the link per unit rate, base frame at the joint origin,
  // CoM r = l (cos th, sin th, 0): linear m z x r, angular (c + m l^2) z
  Vec6 ref;
  ref << -p.m * p.l * std::sin(th), p.m * p.l * std::cos(th), 0, 0, 0, p.c + p.m * p.l * p.l;
  EXPECT_LT((d.M.col(6).head<6>() - ref).cwiseAbs().maxCoeff(), 1e-14);
  // base block: total mass, and the first moment of the link
  EXPECT_LT((d.M.topLeftCorner<3, 3>() - (p.mb + p.m) * Mat3::Identity()).norm(), 1e-14);
  const Vec3 r(p.l * std::cos(th), p.l * std::sin(th), 0);
  EXPECT_LT((d.M.block<3, 3>(3, 0) - p.m * skew(r)).norm(), 1e-14);
}
