#include "rigid_body.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ff::target {

Vec3 angularVelocity(const Body& b, const Motion& m) {
  const Mat3 R = m.Q.toRotationMatrix();
  return R * b.Ic.ldlt().solve(R.transpose() * m.L);
}

FrameMotion bodyFrame(const Body& b, const Motion& m) {
  FrameMotion f;
  const Mat3 R = m.Q.toRotationMatrix();
  f.q = m.Q;
  f.r = m.c - R * b.com;
  f.w = angularVelocity(b, m);
  f.v = m.vc + f.w.cross(f.r - m.c);
  return f;
}

FrameMotion handleFrame(const Body& b, const Motion& m) {
  const FrameMotion o = bodyFrame(b, m);
  const Mat3 R = m.Q.toRotationMatrix();
  FrameMotion f;
  f.r = o.r + R * b.bMh.p;
  f.q = Quat(R * b.bMh.R);
  f.w = o.w;
  f.v = m.vc + f.w.cross(f.r - m.c);
  return f;
}

Vec6 momentum(const Body& b, const Motion& m) {
  Vec6 h;
  h.head<3>() = b.mass * m.vc;
  h.tail<3>() = m.c.cross(h.head<3>()) + m.L;
  return h;
}

double kineticEnergy(const Body& b, const Motion& m) {
  return 0.5 * b.mass * m.vc.squaredNorm() + 0.5 * angularVelocity(b, m).dot(m.L);
}

Motion fromBodyFrame(const Body& b, const FrameMotion& f) {
  Motion m;
  m.Q = f.q.normalized();
  const Mat3 R = m.Q.toRotationMatrix();
  m.c = f.r + R * b.com;
  m.vc = f.v + f.w.cross(m.c - f.r);
  m.L = R * b.Ic * R.transpose() * f.w;
  return m;
}

Motion fromHandleFrame(const Body& b, const FrameMotion& f) {
  const SE3 hMb = b.bMh.inverse();
  FrameMotion o;
  const Quat qh = f.q.normalized();
  const Mat3 Rh = qh.toRotationMatrix();
  o.q = Quat(Rh * hMb.R);
  o.r = f.r + Rh * hMb.p;
  o.w = f.w;
  o.v = f.v + f.w.cross(o.r - f.r);
  return fromBodyFrame(b, o);
}

void TorqueFree::rhs(double, const double* x, double* xdot) {
  const Quat Q = Quat(x[0], x[1], x[2], x[3]).normalized();
  const Vec3 w = IcInv_ * (Q.toRotationMatrix().transpose() * L_);
  const Vec3 qv(x[1], x[2], x[3]);
  const Vec3 qvdot = 0.5 * (x[0] * w + qv.cross(w));
  xdot[0] = -0.5 * qv.dot(w);
  for (int i = 0; i < 3; ++i) xdot[1 + i] = qvdot[i];
}

long stepsFor(const Body& b, const Motion& m, double h, double rtol) {
  const double smallest = Eigen::SelfAdjointEigenSolver<Mat3>(b.Ic).eigenvalues()[0];
  const double turn = m.L.norm() / smallest * h;
  const double perStep = std::pow(rtol, 1.0 / 7.0);
  const double n = std::ceil(turn / perStep);
  return !(n < 1e15) ? 1000000000000000L : std::max(1L, static_cast<long>(n));
}

long advance(const Body& b, Motion& m, double h, double rtol, ff::plant::Integrator& erk) {
  const long steps = stepsFor(b, m, h, rtol);
  if (steps > kMaxSteps)
    throw std::runtime_error("the tumble needs " + std::to_string(steps) +
                             " explicit steps over the step of " + std::to_string(h) +
                             " s, more than " + std::to_string(kMaxSteps));
  double x[4] = {m.Q.w(), m.Q.x(), m.Q.y(), m.Q.z()};
  TorqueFree f(b.Ic, m.L);
  // One explicit step per advance(), from t_k = k h / steps: several steps inside one ARKODE
  // evolve to a stop time ended with an interpolated value and drifted in the energy (3e-10
  // over 100 s at four steps a call, where one step a call kept it to rounding).
  erk.setMinSteps(1);
  const double dt = h / static_cast<double>(steps);
  for (long k = 0; k < steps; ++k) erk.advance(f, k * dt, (k + 1) * dt, x);
  // The quaternion ODE keeps the norm to O(rtol): project back at each communication point.
  m.Q = Quat(x[0], x[1], x[2], x[3]).normalized();
  m.c += h * m.vc;
  return steps;
}

}  // namespace ff::target
