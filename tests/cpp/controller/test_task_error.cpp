// The analytic derivatives of the task error (README, "Quaternion error") against central
// differences along smooth motions, and the error's defining identities.
#include <gtest/gtest.h>

#include <cmath>

#include "task_error.hpp"

namespace ff::ctrl {
namespace {

// Attitude at time t under a constant world angular velocity w: Q(t) = exp(t w / 2) Q0.
Quat rotateConst(const Quat& Q0, const Vec3& w, double t) {
  const double a = w.norm() * t;
  return Quat(Eigen::AngleAxisd(a, w.normalized())) * Q0;
}

// A smooth test motion: ee and desired pose, twists and accelerations at time t.
struct Motion {
  Quat Q0 = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  Quat Qd0 = Quat(Eigen::AngleAxisd(-0.4, Vec3(-1, 0.5, 2).normalized()));
  Vec3 w{0.3, -0.8, 0.5}, wd{-0.2, 0.4, 0.9};
  Vec3 p0{0.1, -0.2, 0.3}, v0{0.5, 0.1, -0.3}, a0{-0.4, 0.7, 0.2};
  Vec3 pd0{-0.5, 0.4, 0.6}, vd0{0.2, -0.6, 0.1}, ad0{0.3, 0.2, -0.9};

  TaskInputs at(double t) const {
    TaskInputs in;
    in.Q = rotateConst(Q0, w, t);
    in.Qd = rotateConst(Qd0, wd, t);
    in.p = p0 + v0 * t + 0.5 * a0 * t * t;
    in.pd = pd0 + vd0 * t + 0.5 * ad0 * t * t;
    const Mat3 R = in.Q.toRotationMatrix();
    in.nu << R.transpose() * (v0 + a0 * t), R.transpose() * w;
    in.refTwist << vd0 + ad0 * t, wd;
    in.refAcc << ad0, Vec3::Zero();
    return in;
  }
};

// Central difference with step d: truncation d^2/6 |x'''| ~ 1e-11 for these O(1) motions and
// gains up to 10, rounding eps |x| / d ~ 1e-10; 1e-7 leaves a wide margin yet catches any
// wrong sign or factor (those are O(1)).
constexpr double kStep = 1e-5;
constexpr double kTol = 1e-7;

TEST(TaskError, OrientationErrorRateMatchesFiniteDifference) {
  const Motion m;
  for (double t : {0.0, 0.8, 2.5}) {
    const TaskInputs a = m.at(t - kStep), b = m.at(t + kStep), c = m.at(t);
    const Vec3 fd =
        (orientationError(b.Q, b.Qd, m.w, m.wd).eo - orientationError(a.Q, a.Qd, m.w, m.wd).eo) /
        (2 * kStep);
    EXPECT_LT((orientationError(c.Q, c.Qd, m.w, m.wd).deo - fd).norm(), kTol) << "t = " << t;
  }
}

TEST(TaskError, EtaDerivativeIsDetaOfBodyComponents) {
  const Motion m;
  Vec6 Kv;
  Kv << 2, 3, 4, 5, 6, 7;
  for (double t : {0.0, 1.3}) {
    const Vec6 fd =
        (taskReference(m.at(t + kStep), Kv).eta - taskReference(m.at(t - kStep), Kv).eta) /
        (2 * kStep);
    const TaskReference r = taskReference(m.at(t), Kv);
    EXPECT_LT((r.deta - fd).norm(), kTol * 10) << "t = " << t;  // Kv up to 7 scales the error
    EXPECT_LT((r.s - (r.eta - m.at(t).nu)).norm(), 1e-15);
  }
}

TEST(TaskError, ErrorIsVectorPartOfQdQconjAndSignInvariant) {
  const Motion m;
  const Quat Q = m.Q0, Qd = m.Qd0;
  const Quat err = Qd * Q.conjugate();
  const double sign = err.w() >= 0 ? 1.0 : -1.0;
  const OrientationError e = orientationError(Q, Qd, Vec3::Zero(), Vec3::Zero());
  EXPECT_LT((e.eo - sign * err.vec()).norm(), 1e-15);
  EXPECT_GE(e.xi, 0.0);
  // -Q_d is the same attitude: the same error, not its mirror image.
  Quat minusQd = Qd;
  minusQd.coeffs() *= -1.0;
  EXPECT_LT((orientationError(Q, minusQd, m.w, m.wd).eo - e.eo).norm(), 1e-15);
  EXPECT_LT(
      (orientationError(Q, minusQd, m.w, m.wd).deo - orientationError(Q, Qd, m.w, m.wd).deo).norm(),
      1e-15);
}

TEST(TaskError, ZeroErrorAtTheReference) {
  TaskInputs in;
  in.Q = Quat(Eigen::AngleAxisd(1.1, Vec3(0, 1, 1).normalized()));
  in.Qd = in.Q;
  in.p = in.pd = Vec3(1, 2, 3);
  const Mat3 R = in.Q.toRotationMatrix();
  in.refTwist << 0.1, 0.2, 0.3, -0.3, 0.2, 0.1;
  in.nu << R.transpose() * in.refTwist.head<3>(), R.transpose() * in.refTwist.tail<3>();
  Vec6 Kv = Vec6::Constant(10.0);
  const TaskReference r = taskReference(in, Kv);
  EXPECT_LT(r.ep.norm() + r.eo.norm() + r.dep.norm() + r.deo.norm(), 1e-15);
  EXPECT_LT(r.s.norm(), 1e-15);
}

}  // namespace
}  // namespace ff::ctrl
