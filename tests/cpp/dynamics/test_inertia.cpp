// Single rigid body: pi, M_t(pi), C_t, and the regressors Y and W (DESIGN §3).
#include <gtest/gtest.h>

#include "helpers.hpp"

using namespace ff::dyn;

namespace {

// A consistent body: mass, CoM, rotated principal inertia about the CoM.
Vec10 randomPi(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 10.0);
  const Mat3 R = Quat(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
  const Mat3 Ic = R * Vec3(u(rng), u(rng), u(rng)).asDiagonal() * R.transpose();
  return inertiaParameters(5.0 * u(rng), Vec3(n(rng), n(rng), n(rng)), Ic);
}

Vec6 randomVec6(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec6 v;
  for (int i = 0; i < 6; ++i) v[i] = n(rng);
  return v;
}

// Entries are O(100) (m up to 50, h up to ~100); one or two products round to ~1e-13.
constexpr double kTol = 1e-11;

}  // namespace

TEST(Inertia, TrueTargetParametersOfDesign) {
  Vec10 ref;
  ref << 87.5, 0, 0, 43.75, 33.125, 34.375, 12.5, 0, 0, 0;
  EXPECT_LT((TargetParams().pi() - ref).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Inertia, SpatialInertiaIsKineticEnergyOfThePointCloud) {
  // A body of point masses: m_k at r_k. M_t(pi) v . v / 2 must be the kinetic energy.
  const double m[3] = {1.0, 2.0, 0.5};
  const Vec3 r[3] = {Vec3(0.1, 0.2, 0.3), Vec3(-0.4, 0.1, 0.0), Vec3(0.2, -0.3, 0.5)};
  Vec10 pi = Vec10::Zero();
  for (int k = 0; k < 3; ++k) pi += inertiaParameters(m[k], r[k], Mat3::Zero());
  const Vec6 v = (Vec6() << 0.3, -0.2, 0.5, 1.1, -0.7, 0.4).finished();
  double e = 0;
  for (int k = 0; k < 3; ++k)
    e += 0.5 * m[k] * (v.head<3>() + v.tail<3>().cross(r[k])).squaredNorm();
  EXPECT_NEAR(0.5 * v.dot(spatialInertia(pi) * v), e, 1e-14);
}

TEST(Inertia, LinearInPiAndNoDivisionByMass) {
  std::mt19937 rng(3);
  const Vec10 a = randomPi(rng), b = randomPi(rng);
  const Vec6 v = randomVec6(rng);
  const Mat6 lin = 2.0 * spatialInertia(a) - 0.5 * spatialInertia(b);
  EXPECT_LT((spatialInertia(2.0 * a - 0.5 * b) - lin).cwiseAbs().maxCoeff(), kTol);
  EXPECT_LT((inertiaCoriolis(v, a + b) - inertiaCoriolis(v, a) - inertiaCoriolis(v, b))
                .cwiseAbs()
                .maxCoeff(),
            kTol);
  // the adaptation starts from pi = 0: everything must stay finite and zero
  EXPECT_TRUE(spatialInertia(Vec10::Zero()).isZero(0));
  EXPECT_TRUE(inertiaCoriolis(v, Vec10::Zero()).isZero(0));
  EXPECT_TRUE(inertiaParameters(0.0, Vec3(1, 2, 3), Mat3::Zero()).isZero(0));
}

TEST(Inertia, CoriolisFactorIsSkewAndGivesTheGyroscopicWrench) {
  std::mt19937 rng(4);
  for (int k = 0; k < 20; ++k) {
    const Vec10 pi = randomPi(rng);
    const Vec6 v = randomVec6(rng);
    const Mat6 C = inertiaCoriolis(v, pi);
    EXPECT_LT((C + C.transpose()).cwiseAbs().maxCoeff(), kTol);
    EXPECT_LT((C * v - crossForce(v) * spatialInertia(pi) * v).cwiseAbs().maxCoeff(), kTol);
  }
}

TEST(Inertia, RegressorsYAndW) {
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const Vec10 pi = randomPi(rng);
    const Vec6 nu = randomVec6(rng), eta = randomVec6(rng), deta = randomVec6(rng),
               a = randomVec6(rng);
    const Mat6 Mt = spatialInertia(pi);
    EXPECT_LT((regressorY(nu, eta, deta) * pi - (Mt * deta + inertiaCoriolis(nu, pi) * eta))
                  .cwiseAbs()
                  .maxCoeff(),
              kTol);
    EXPECT_LT((regressorW(nu, a) * pi - (Mt * a + crossForce(nu) * Mt * nu)).cwiseAbs().maxCoeff(),
              kTol);
    // with eta = nu, deta = a the two regressors coincide: C_t(nu) nu = nu x* M_t nu
    EXPECT_LT((regressorY(nu, nu, a) - regressorW(nu, a)).cwiseAbs().maxCoeff(), kTol);
    // linear in (eta, deta) for fixed nu
    EXPECT_LT(
        (regressorY(nu, 2 * eta, 2 * deta) - 2 * regressorY(nu, eta, deta)).cwiseAbs().maxCoeff(),
        kTol);
  }
}
