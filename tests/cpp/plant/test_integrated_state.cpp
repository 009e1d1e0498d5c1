// The split between CVODE-integrated and closed-form components (integrated_state.hpp), and
// the servo Jacobian handed to CVODE's Newton iteration.
#include <gtest/gtest.h>

#include <cmath>

#include "integrated_state.hpp"
#include "plant_dynamics.hpp"

using namespace ff::plant;

// The chapter's arm.
constexpr int kJoints = ff::dyn::RobotParams::kChapterJoints;

TEST(IntegratedState, AccelerationModeIntegratesBasePoseAndMomentumOnly) {
  EXPECT_EQ(integratedSize(kAcceleration, kJoints), 13);
  EXPECT_EQ(integratedSize(kTorque, kJoints), ix::sizeNoServo(kJoints));
  EXPECT_EQ(integratedSize(kServo, kJoints), ix::sizeServo(kJoints));
  double x[ix::sizeServo(kJoints)], z[ix::sizeServo(kJoints)], back[ix::sizeServo(kJoints)];
  for (int i = 0; i < ix::sizeServo(kJoints); ++i) x[i] = 0.1 * i + 1.0;
  packState(kAcceleration, kJoints, x, z);
  const double qdd[kJoints] = {1, -2, 3, -4, 5, -6, 7};
  unpackState(kAcceleration, kJoints, z, x, qdd, 0.0, back);
  for (int i = 0; i < ix::sizeNoServo(kJoints); ++i)
    EXPECT_EQ(back[i], x[i]) << i;  // s = 0: identity
  const double s = 0.25;
  unpackState(kAcceleration, kJoints, z, x, qdd, s, back);
  for (int i = 0; i < kJoints; ++i) {
    const double q = x[ix::kJointPos + i], qd = x[ix::jointVel(kJoints) + i];
    EXPECT_DOUBLE_EQ(back[ix::kJointPos + i], q + qd * s + 0.5 * qdd[i] * s * s);
    EXPECT_DOUBLE_EQ(back[ix::jointVel(kJoints) + i], qd + qdd[i] * s);
  }
  for (int i = 0; i < 7; ++i) EXPECT_EQ(back[i], x[i]);
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(back[ix::momentum(kJoints) + i], x[ix::momentum(kJoints) + i]);
}

TEST(IntegratedState, OtherModesIntegrateEverything) {
  double x[ix::sizeServo(kJoints)], z[ix::sizeServo(kJoints)], back[ix::sizeServo(kJoints)];
  for (int i = 0; i < ix::sizeServo(kJoints); ++i) x[i] = std::sin(i + 1.0);
  for (int mode : {int(kTorque), int(kServo)}) {
    packState(mode, kJoints, x, z);
    const double qdd[kJoints] = {};
    unpackState(mode, kJoints, z, x, qdd, 0.5, back);
    for (int i = 0; i < integratedSize(mode, kJoints); ++i) EXPECT_EQ(back[i], x[i]);
  }
}

TEST(ServoJacobian, EqualsTheFiniteDifferenceJacobianAtRest) {
  // At rest (v = 0, h = 0) the velocity-dependent terms have zero derivative, so the servo
  // Jacobian's blocks are the exact df/dx there; central differences with eps = 1e-6 are exact
  // for the linear servo terms up to rounding ~1e-16 |f| / eps ~ 1e-9 relative.
  PlantState s{};
  const auto q0 = ff::dyn::defaultQ0();
  for (int i = 0; i < kJoints; ++i) s.q0[i] = q0[i];
  s.baseQuat0[0] = 1.0;
  s.actuation = kServo;
  s.servoGain = 1000.0;
  PlantDynamics dyn(ff::dyn::buildModel(s.robot, s.target));
  const int n = ix::sizeServo(kJoints);
  double x[n], J[n * n] = {}, fp[n], fm[n];
  dyn.initialState(s, x);
  dyn.servoJacobian(x, s.servoGain, J);
  const PlantInputs in = inputsOf(s);
  const double eps = 1e-6;
  double maxAbs = 0.0;
  for (int col = ix::jointVel(kJoints); col < n; ++col) {
    if (col >= ix::jointVel(kJoints) + kJoints && col < ix::servoRef(kJoints))
      continue;  // momentum columns
    double xp[n], xm[n];
    for (int i = 0; i < n; ++i) xp[i] = xm[i] = x[i];
    xp[col] += eps;
    xm[col] -= eps;
    dyn.rhs(xp, in, fp);
    dyn.rhs(xm, in, fm);
    for (int row = ix::kJointPos; row < ix::jointVel(kJoints) + kJoints; ++row) {
      const double fd = (fp[row] - fm[row]) / (2 * eps);
      maxAbs = std::max(maxAbs, std::abs(fd));
      EXPECT_NEAR(J[col * n + row], fd, 1e-6 * (1.0 + std::abs(fd))) << row << "," << col;
    }
  }
  EXPECT_GT(maxAbs, 1000.0);  // K Minv_jj: the block is the stiff one
}
