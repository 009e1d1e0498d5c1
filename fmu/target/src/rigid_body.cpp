#include "rigid_body.hpp"

#include <arkode/arkode_butcher_erk.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ff::target {

void Body::setInertia(const Mat3& I) {
  Ic = I;
  IcInv = I.inverse();
  IcMin = Eigen::SelfAdjointEigenSolver<Mat3>(I).eigenvalues()[0];  // ascending
}

Vec3 angularVelocity(const Body& b, const Motion& m) {
  const Mat3 R = m.Q.toRotationMatrix();
  return R * (b.IcInv * (R.transpose() * m.L));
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

Eigen::Vector4d attitudeRate(const Mat3& IcInv, const Vec3& L, const Eigen::Vector4d& Q) {
  const Eigen::Vector4d u = Q.normalized();
  const Quat q(u[0], u[1], u[2], u[3]);
  const Vec3 w = IcInv * (q.toRotationMatrix().transpose() * L);
  const Vec3 qv(Q[1], Q[2], Q[3]);
  const Vec3 qvdot = 0.5 * (Q[0] * w + qv.cross(w));
  return Eigen::Vector4d(-0.5 * qv.dot(w), qvdot[0], qvdot[1], qvdot[2]);
}

ExplicitRk::ExplicitRk(const char* table) {
  ARKodeButcherTable bt = ARKodeButcherTable_LoadERKByName(table);
  if (!bt) throw std::invalid_argument(std::string("no ARKODE ERK table ") + table);
  stages_ = bt->stages;
  order_ = bt->q;
  a_.resize(static_cast<std::size_t>(stages_ * stages_));
  b_.resize(static_cast<std::size_t>(stages_));
  for (int i = 0; i < stages_; ++i) {
    b_[i] = bt->b[i];
    for (int j = 0; j < stages_; ++j) a_[i * stages_ + j] = bt->A[i][j];
  }
  ARKodeButcherTable_Free(bt);
}

Eigen::Vector4d ExplicitRk::step(const Mat3& IcInv, const Vec3& L, const Eigen::Vector4d& Q,
                                 double dt) const {
  // The ODE is autonomous: the nodes c are not needed.
  Eigen::Vector4d k[16];
  Eigen::Vector4d out = Q;
  for (int i = 0; i < stages_; ++i) {
    Eigen::Vector4d x = Q;
    for (int j = 0; j < i; ++j) x += dt * a_[i * stages_ + j] * k[j];
    k[i] = attitudeRate(IcInv, L, x);
    out += dt * b_[i] * k[i];
  }
  return out;
}

long stepsFor(const Body& b, const Motion& m, double h, double rtol) {
  const double turn = m.L.norm() / b.IcMin * h;
  const double perStep = std::pow(rtol, 1.0 / 7.0);
  const double n = std::ceil(turn / perStep);
  return !(n < 1e15) ? 1000000000000000L : std::max(1L, static_cast<long>(n));
}

long advance(const Body& b, Motion& m, double h, double rtol, const ExplicitRk& rk) {
  const long steps = stepsFor(b, m, h, rtol);
  if (steps > kMaxSteps)
    throw std::runtime_error("the tumble needs " + std::to_string(steps) +
                             " explicit steps over the step of " + std::to_string(h) +
                             " s, more than " + std::to_string(kMaxSteps));
  Eigen::Vector4d x(m.Q.w(), m.Q.x(), m.Q.y(), m.Q.z());
  const double dt = h / static_cast<double>(steps);
  for (long k = 0; k < steps; ++k) x = rk.step(b.IcInv, m.L, x, dt);
  // The quaternion ODE keeps the norm to O(rtol): project back at each communication point.
  m.Q = Quat(x[0], x[1], x[2], x[3]).normalized();
  m.c += h * m.vc;
  return steps;
}

}  // namespace ff::target
