// The target's rigid body: frames composed both ways, a symmetric body's steady precession in
// closed form, conservation along a tumble.
#include <gtest/gtest.h>

#include <cmath>

#include "rigid_body.hpp"

namespace {

using namespace ff::target;

Body asymmetric() {
  Body b;
  b.mass = 87.5;
  b.com = Vec3(0.02, -0.01, 0.03);
  Mat3 I;
  I << 11.25, 0.3, 0.1, 0.3, 12.5, -0.2, 0.1, -0.2, 14.0;
  b.setInertia(I);
  b.bMh.R = ff::dyn::rpyToRotation(Vec3(0.1, -0.2, 0.3));
  b.bMh.p = Vec3(0.0, 0.0, -0.5);
  return b;
}

FrameMotion someFrame() {
  FrameMotion f;
  f.r = Vec3(0.1, -0.2, 0.9);
  f.q = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, -0.5).normalized()));
  f.v = Vec3(0.02, -0.01, 0.015);
  f.w = Vec3(0.05, -0.07, 0.03);
  return f;
}

TEST(RigidBody, HandleFrameRoundTrip) {
  const Body b = asymmetric();
  const FrameMotion f = someFrame();
  const FrameMotion g = handleFrame(b, fromHandleFrame(b, f));
  EXPECT_LT((g.r - f.r).norm(), 1e-15);
  EXPECT_LT(g.q.angularDistance(f.q), 1e-15);
  EXPECT_LT((g.v - f.v).norm(), 1e-16);
  EXPECT_LT((g.w - f.w).norm(), 1e-16);
}

TEST(RigidBody, SymmetricBodyPrecessesAtTheClosedFormRate) {
  // I = diag(A, A, C), w_b(0) = (w0, 0, wz): the body rates turn about the body z axis at
  // (C - A)/A wz (Euler's equations in closed form).
  Body b;
  b.mass = 10.0;
  b.setInertia(Vec3(2.0, 2.0, 3.0).asDiagonal());
  FrameMotion f;
  f.w = Vec3(0.1, 0.0, 0.5);
  Motion m = fromBodyFrame(b, f);
  const ExplicitRk rk(kErkTable);
  const double h = 0.01, T = 10.0;
  for (int k = 0; k < 1000; ++k) advance(b, m, h, 1e-13, rk);
  const Vec3 wb = m.Q.toRotationMatrix().transpose() * angularVelocity(b, m);
  const double rate = (3.0 - 2.0) / 2.0 * 0.5;
  // 1000 steps of local error ~1e-13: 1e-10 leaves margin.
  EXPECT_NEAR(wb.x(), 0.1 * std::cos(rate * T), 1e-10);
  EXPECT_NEAR(wb.y(), 0.1 * std::sin(rate * T), 1e-10);
  EXPECT_NEAR(wb.z(), 0.5, 1e-12);
}

TEST(RigidBody, TumbleKeepsMomentumAndEnergy) {
  const Body b = asymmetric();
  Motion m = fromHandleFrame(b, someFrame());
  const Vec6 h0 = momentum(b, m);
  const double e0 = kineticEnergy(b, m);
  const ExplicitRk rk(kErkTable);
  // 100 s in steps of 0.5 s (4 explicit steps each): a local error of ~1e-13 per step in the
  // attitude, 800 steps; the energy to 1e-11, measured at rounding (with one step of 0.045 rad,
  // the turn bound (7! rtol)^(1/7), it drifted by 1.6e-9).
  for (int k = 0; k < 200; ++k) advance(b, m, 0.5, 1e-13, rk);
  EXPECT_LT((momentum(b, m) - h0).norm() / h0.norm(), 1e-12);
  EXPECT_LT(std::abs(kineticEnergy(b, m) - e0) / e0, 1e-11);
}

TEST(RigidBody, TheTableIsVernersOrderSix) {
  const ExplicitRk rk(kErkTable);
  EXPECT_EQ(rk.order(), 6);
  EXPECT_THROW(ExplicitRk("ARKODE_NO_SUCH_TABLE"), std::invalid_argument);
}

TEST(RigidBody, StepsGrowWithTheRate) {
  const Body b = asymmetric();
  FrameMotion f;
  f.w = Vec3(0.0, 0.0, 2.0);
  const Motion m = fromBodyFrame(b, f);
  EXPECT_EQ(stepsFor(b, m, 1e-3, 1e-13), 1);
  // |L| / I_min = |I_c (0, 0, 2)| / 11.2: about 2.5 rad/s; 1 s turns 2.5 rad, 0.0139 rad a step.
  const long n = stepsFor(b, m, 1.0, 1e-13);
  EXPECT_GT(n, 160);
  EXPECT_LT(n, 200);
}

}  // namespace
