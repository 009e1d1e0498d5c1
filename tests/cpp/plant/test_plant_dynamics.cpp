// Identities of the plant's momentum formulation (plant_dynamics.hpp) against the dynamics
// core's direct forms: the base twist recovered from the momentum, and its rate along the
// flow, equal what forward dynamics / the momentum equations give.
#include <gtest/gtest.h>

#include <cmath>

#include "plant_dynamics.hpp"

using namespace ff::plant;
using ff::dyn::Vec6;
using ff::dyn::VecX;

namespace {

// The chapter's arm (the build's table; other counts: tests/py/test_robot_any_joints.py).
constexpr int kJoints = ff::dyn::RobotParams::kChapterJoints;

PlantState movingState(int actuation) {
  PlantState s{};
  const auto q0 = ff::dyn::defaultQ0();
  for (int i = 0; i < kJoints; ++i) {
    s.q0[i] = q0[i];
    s.qd0[i] = 0.1 * std::sin(1.0 + i);
    s.qddCmd[i] = 0.3 * std::cos(0.5 * i);
    s.tau[i] = 2.0 * std::sin(0.7 * i + 0.2);
  }
  const double twist[6] = {0.01, -0.02, 0.015, 0.02, -0.01, 0.03};
  for (int i = 0; i < 6; ++i) s.baseTwist0[i] = twist[i];
  s.baseR0[0] = 0.1, s.baseR0[1] = -0.2, s.baseR0[2] = 0.3;
  const double n = std::sqrt(0.9 * 0.9 + 0.1 * 0.1 + 0.3 * 0.3 + 0.2 * 0.2);
  s.baseQuat0[0] = 0.9 / n, s.baseQuat0[1] = 0.1 / n, s.baseQuat0[2] = -0.3 / n,
  s.baseQuat0[3] = 0.2 / n;
  s.actuation = actuation;
  s.servoGain = 500.0;
  return s;
}

/// Central difference of the base twist along the flow: d/dt v_b(x(t)) at x.
Vec6 baseTwistRate(PlantDynamics& dyn, const double* x, const PlantInputs& in, int n) {
  double xdot[ix::sizeServo(kJoints)], xp[ix::sizeServo(kJoints)], xm[ix::sizeServo(kJoints)];
  dyn.rhs(x, in, xdot);
  // eps = 1e-5 s: truncation ~eps^2 |v_b'''| ~ 1e-11, rounding ~1e-16 |v_b| / eps ~ 1e-12.
  const double eps = 1e-5;
  for (int i = 0; i < n; ++i) {
    xp[i] = x[i] + eps * xdot[i];
    xm[i] = x[i] - eps * xdot[i];
  }
  dyn.evaluate(xp, in);
  const Vec6 vp = dyn.v().head<6>();
  dyn.evaluate(xm, in);
  const Vec6 vm = dyn.v().head<6>();
  return (vp - vm) / (2 * eps);
}

class PlantDynamicsTest : public ::testing::TestWithParam<int> {};

}  // namespace

TEST(PlantDynamics, InitialMomentumGivesBackTheInitialBaseTwist) {
  PlantState s = movingState(kTorque);
  PlantDynamics dyn(ff::dyn::buildModel(s.robot, s.target));
  double x[ix::sizeServo(kJoints)];
  dyn.initialState(s, x);
  dyn.evaluate(x, inputsOf(s));
  // v_b = M_bb^-1 (X* h - M_bm qd) with cond(M_bb) ~ 1e2 and |v| ~ 0.1: rounding ~1e-14.
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(dyn.v()[i], s.baseTwist0[i], 1e-12) << i;
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(dyn.momentum()[i], x[ix::momentum(kJoints) + i], 1e-11) << i;
}

TEST_P(PlantDynamicsTest, BaseTwistRateAlongTheFlowEqualsTheDirectBaseAcceleration) {
  const int actuation = GetParam();
  PlantState s = movingState(actuation);
  // A base wrench as well: its momentum rate h' = X* w_b must give the same v_b' as the
  // wrench entering M vdot + C v = (w_b, tau) (torque/servo) or the momentum equations.
  const double wb[6] = {3.0, -2.0, 1.0, 0.5, 0.8, -0.4};
  for (int i = 0; i < 6; ++i) s.baseWrench[i] = wb[i];
  PlantDynamics dyn(ff::dyn::buildModel(s.robot, s.target));
  const int n = (actuation == kServo ? ix::sizeServo(kJoints) : ix::sizeNoServo(kJoints));
  double x[ix::sizeServo(kJoints)];
  dyn.initialState(s, x);
  if (actuation == kServo)
    for (int i = 0; i < kJoints; ++i) x[ix::servoRef(kJoints) + i] += 0.01 * (i + 1);
  const PlantInputs in = inputsOf(s);
  const Vec6 fd = baseTwistRate(dyn, x, in, n);
  dyn.evaluate(x, in);
  const Vec6 direct = dyn.vdot().head<6>();
  // Relative 1e-7 covers the difference errors estimated in baseTwistRate with margin.
  EXPECT_LT((fd - direct).norm(), 1e-7 * direct.norm())
      << "fd " << fd.transpose() << "\ndirect " << direct.transpose();
  EXPECT_GT(direct.norm(), 1e-3);  // the check is not vacuous
}

INSTANTIATE_TEST_SUITE_P(AllModes, PlantDynamicsTest,
                         ::testing::Values(int(kAcceleration), int(kTorque), int(kServo)));

TEST(PlantDynamics, ServoIsTorqueModeWithTheServoTorque) {
  PlantState servo = movingState(kServo);
  PlantDynamics dyn(ff::dyn::buildModel(servo.robot, servo.target));
  double x[ix::sizeServo(kJoints)], xdotServo[ix::sizeServo(kJoints)],
      xdotTorque[ix::sizeServo(kJoints)];
  dyn.initialState(servo, x);
  for (int i = 0; i < kJoints; ++i) x[ix::servoRef(kJoints) + i] += 0.02 * (i - 3);
  dyn.rhs(x, inputsOf(servo), xdotServo);
  PlantState torque = servo;
  torque.actuation = kTorque;
  for (int i = 0; i < kJoints; ++i) torque.tau[i] = servo.tau[i] + servo.servoGain * 0.02 * (i - 3);
  dyn.rhs(x, inputsOf(torque), xdotTorque);
  for (int i = 0; i < ix::sizeNoServo(kJoints); ++i)
    EXPECT_NEAR(xdotServo[i], xdotTorque[i], 1e-12 * (1 + std::abs(xdotTorque[i]))) << i;
  for (int i = 0; i < kJoints; ++i)
    EXPECT_EQ(xdotServo[ix::servoRef(kJoints) + i], servo.qddCmd[i]);
}

TEST(PlantDynamics, AccelerationModeImposesTheCommandAndKeepsMomentumWithoutWrench) {
  PlantState s = movingState(kAcceleration);
  PlantDynamics dyn(ff::dyn::buildModel(s.robot, s.target));
  double x[ix::sizeServo(kJoints)], xdot[ix::sizeServo(kJoints)];
  dyn.initialState(s, x);
  dyn.rhs(x, inputsOf(s), xdot);
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_EQ(xdot[ix::jointVel(kJoints) + i], s.qddCmd[i]);
    EXPECT_EQ(xdot[ix::kJointPos + i], s.qd0[i]);
  }
  for (int i = 0; i < 6; ++i) EXPECT_EQ(xdot[ix::momentum(kJoints) + i], 0.0);
}

TEST(PlantDynamics, NonFiniteInputIsAnExceptionNotANaN) {
  PlantState s = movingState(kTorque);
  s.tau[3] = std::nan("");
  PlantDynamics dyn(ff::dyn::buildModel(s.robot, s.target));
  double x[ix::sizeServo(kJoints)], xdot[ix::sizeServo(kJoints)];
  dyn.initialState(s, x);
  EXPECT_ANY_THROW(dyn.rhs(x, inputsOf(s), xdot));
}
