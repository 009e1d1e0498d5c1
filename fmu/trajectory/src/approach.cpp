#include "approach.hpp"

#include <cmath>

namespace ff::traj {

namespace {

/// sat(x, m) and its time derivative for dx/dt = dx.
void saturate(const Vec3& x, const Vec3& dx, double m, Vec3& y, Vec3& dy) {
  const double n = x.norm();
  if (n <= m) {
    y = x;
    dy = dx;
    return;
  }
  const Vec3 u = x / n;
  y = m * u;
  dy = (m / n) * (dx - u * u.dot(dx));
}

/// The rotation vector of q (angle on the short arc times the unit axis).
Vec3 rotationVector(const Quat& q) {
  const Quat u = q.w() < 0.0 ? Quat(-q.coeffs()) : q;
  const Eigen::AngleAxisd aa(u);
  return aa.angle() * aa.axis();
}

}  // namespace

PoseError poseError(const Handle& h, const Vec3& pd, const Quat& qd) {
  return {(h.p - pd).norm(), rotationVector(h.q * qd.conjugate()).norm()};
}

Sample approach(const Approach& c, const Handle& h, const Vec3& pd, const Quat& qd, double t) {
  const TimeLaw law = quintic(t, c.ramp);
  const Vec3 ep = h.p - pd;
  const Vec3 eo = rotationVector(h.q * qd.conjugate());
  // First pass: the closing terms at the current errors; their rates follow from the errors'
  // rates e' = (handle) - (reference), the rotation vector's rate taken as the angular
  // velocity difference (exact on a fixed axis, first order otherwise).
  Vec3 sp, so, dummy;
  saturate(c.gain * ep, Vec3::Zero(), c.vMax, sp, dummy);
  saturate(c.gain * eo, Vec3::Zero(), c.wMax, so, dummy);
  Sample s;
  s.p = pd;
  s.q = qd;
  s.v = law.s * (h.v + sp);
  s.w = law.s * (h.w + so);
  Vec3 dsp, dso;
  saturate(c.gain * ep, c.gain * (h.v - s.v), c.vMax, sp, dsp);
  saturate(c.gain * eo, c.gain * (h.w - s.w), c.wMax, so, dso);
  s.a = law.ds * (h.v + sp) + law.s * (h.a + dsp);
  s.dw = law.ds * (h.w + so) + law.s * (h.dw + dso);
  return s;
}

void advance(const Sample& s, double dt, Vec3& pd, Quat& qd) {
  pd = s.p + dt * s.v + 0.5 * dt * dt * s.a;
  const Vec3 turn = dt * s.w;
  const double angle = turn.norm();
  const Quat step = angle > 0.0 ? Quat(Eigen::AngleAxisd(angle, turn / angle)) : Quat::Identity();
  qd = (step * s.q).normalized();
}

}  // namespace ff::traj
