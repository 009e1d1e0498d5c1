// No heap allocation in the hot path: the algorithms run on a Data built beforehand, counted
// by alloc_counter.hpp (its own test binary, because it replaces the allocation functions).
#include <gtest/gtest.h>

#include <algorithm>

#include "../alloc_counter.hpp"
#include "helpers.hpp"

using namespace ff::dyn;
using namespace ff::dyn::test;

TEST(NoAlloc, CountersSeeOperatorNewAndEigen) {
  const long news = g_news, mallocs = g_mallocs;
  auto* x = new Eigen::VectorXd(100);  // the object by operator new, its doubles by malloc
  delete x;
  EXPECT_GE(g_news - news, 1);
  EXPECT_GE(g_mallocs - mallocs, 2);
  // and inside the library: building a Data allocates its seven per-body std::vectors, while its
  // Eigen matrices have a fixed capacity (kMaxJoints) inside it and take no heap at all
  const Model m = defaultModel(true);
  const long beforeNew = g_news, before = g_mallocs;
  {
    const Data d(m);
  }
  // operator new counts one new and the malloc under it; Eigen's storage would be a malloc alone
  EXPECT_GE(g_news - beforeNew, 7);
  EXPECT_LE(g_mallocs - before, g_news - beforeNew);
}

namespace {

void expectNoAlloc(const Model& m) {
  Data d(m);
  std::mt19937 rng(60);
  const State st = randomState(m, rng);
  const VecX tau = VecX::Random(m.nv), qdd = VecX::Random(m.nj), vdot = VecX::Random(m.nv);
  const Vec6 nu = Vec6::Random(), eta = Vec6::Random(), deta = Vec6::Random();
  const Vec10 pi = TargetParams().pi();
  double sink = 0;
  const long news = g_news, mallocs = g_mallocs;
  for (int rep = 0; rep < 3; ++rep) {
    forwardKinematics(m, d, st.pb, st.Qb, st.q);
    computeVelocities(m, d, st.v);
    crba(m, d);
    coriolisMatrix(m, d, st.v);
    nonLinearEffects(m, d, st.v);
    rnea(m, d, st.v, vdot);
    computeJacobian(m, d);
    computeJacobianTimeVariation(m, d, st.v);
    sink += eeAcceleration(m, d, vdot)[0];
    forwardDynamics(m, d, st.v, tau);
    baseAccelerationFromJoints(m, d, st.v, qdd);
    invertedChain(m, d);
    invertedChainTaskRows(m, d);
    sink += baseTwistFromEe(m, d, nu, st.q)[0];
    sink += momentum(m, d, st.v)[0] + kineticEnergy(m, d, st.v);
    sink += regressorY(nu, eta, deta)(0, 0) + regressorW(nu, deta)(0, 0);
    sink += inertiaCoriolis(nu, pi)(0, 0) + spatialInertia(pi)(0, 0);
  }
  EXPECT_EQ(g_news - news, 0);
  EXPECT_EQ(g_mallocs - mallocs, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace

TEST(NoAlloc, HotPathDoesNotAllocate) { expectNoAlloc(defaultModel(true)); }

// The largest tree: four arms of six joints on the base, the ee (and the target) in the middle
// of the third arm, so that every walk over parents, subtrees and the ee chain is exercised.
TEST(NoAlloc, TreeHotPathDoesNotAllocate) {
  RobotParams r;
  r.nj = kMaxJoints;
  for (int i = 0; i < r.nj; ++i) r.parent[i] = i % 6 == 0 ? 0 : i;
  r.eeJoint = 15;
  const Model m = buildModel(r, TargetParams());
  ASSERT_EQ(m.nj, 24);
  ASSERT_EQ(std::count(m.eeChain.begin(), m.eeChain.end(), 1), 3);  // joints 13, 14, 15
  expectNoAlloc(m);
}
