// Spatial algebra: composition and inverse of placements, the duality of motion and force
// transforms and cross products, and the rotation convention of DESIGN §2.
#include <gtest/gtest.h>

#include "helpers.hpp"

using namespace ff::dyn;

namespace {

SE3 randomPlacement(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  SE3 M;
  M.R = Quat(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
  M.p = Vec3(n(rng), n(rng), n(rng));
  return M;
}

// Every identity below is exact in real arithmetic; products of O(1) entries round to ~1e-15.
constexpr double kTol = 1e-13;

}  // namespace

TEST(Spatial, RpyIsRxRyRzInRadians) {
  const Mat3 R = rpyToRotation(Vec3(0.1, -0.2, 0.3));
  const Mat3 ref = (Eigen::AngleAxisd(0.1, Vec3::UnitX()) * Eigen::AngleAxisd(-0.2, Vec3::UnitY()) *
                    Eigen::AngleAxisd(0.3, Vec3::UnitZ()))
                       .toRotationMatrix();
  EXPECT_LT((R - ref).norm(), kTol);
  // -90 deg about x maps the local z axis onto +y of the parent (joint 2 of DESIGN §2).
  EXPECT_LT((rpyToRotation(Vec3(-M_PI / 2, 0, 0)) * Vec3::UnitZ() - Vec3::UnitY()).norm(), kTol);
}

TEST(Spatial, ComposeAndInverse) {
  std::mt19937 rng(1);
  const SE3 aMb = randomPlacement(rng), bMc = randomPlacement(rng);
  const Vec3 xc(0.3, -0.7, 1.1);
  const SE3 aMc = aMb * bMc;
  EXPECT_LT((aMc.R * xc + aMc.p - (aMb.R * (bMc.R * xc + bMc.p) + aMb.p)).norm(), kTol);
  const SE3 id = aMb * aMb.inverse();
  EXPECT_LT((id.R - Mat3::Identity()).norm(), kTol);
  EXPECT_LT(id.p.norm(), kTol);
  EXPECT_LT((actionMotion(aMc) - actionMotion(aMb) * actionMotion(bMc)).norm(), kTol);
}

TEST(Spatial, ForceTransformIsDualOfMotionTransform) {
  std::mt19937 rng(2);
  const SE3 aMb = randomPlacement(rng);
  EXPECT_LT((actionForce(aMb) - actionMotion(aMb).inverse().transpose()).norm(), kTol);
  // power is frame independent: f_a . v_a = f_b . v_b
  const Vec6 v = Vec6::Random(), f = Vec6::Random();
  EXPECT_NEAR((actionForce(aMb) * f).dot(actionMotion(aMb) * v), f.dot(v), kTol);
}

TEST(Spatial, CrossProducts) {
  const Vec6 v = (Vec6() << 0.1, -0.5, 0.3, 0.7, 0.2, -0.9).finished();
  const Vec6 m = (Vec6() << -0.4, 0.8, 0.6, 0.1, -0.3, 0.5).finished();
  // v x m = (w x m_v + v_l x m_w, w x m_w)
  Vec6 ref;
  ref << v.tail<3>().cross(m.head<3>()) + v.head<3>().cross(m.tail<3>()),
      v.tail<3>().cross(m.tail<3>());
  EXPECT_LT((crossMotion(v) * m - ref).norm(), kTol);
  EXPECT_LT((crossForce(v) + crossMotion(v).transpose()).norm(), kTol);
  EXPECT_LT((crossMotion(v) * v).norm(), kTol);  // v x v = 0
  EXPECT_LT((skew(v.head<3>()) * m.head<3>() - v.head<3>().cross(m.head<3>())).norm(), kTol);
}
