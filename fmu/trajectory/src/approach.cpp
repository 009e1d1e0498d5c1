#include "approach.hpp"

#include <algorithm>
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

double detumbleDuration(const Vec3& v, const Vec3& w, double aMax, double alphaMax) {
  constexpr double kPeakRate = 1.875;  // max of dσ/dτ = 30 τ² (1 − τ)², at τ = 1/2
  return kPeakRate * std::max(v.norm() / aMax, w.norm() / alphaMax);
}

Sample detumble(const Detumble& c, double t) {
  Sample s;
  // G(τ) = ∫₀^τ (1 − σ) dτ' = τ − 5/2 τ⁴ + 3 τ⁵ − τ⁶ (1/2 at τ = 1), times the duration.
  double g = 0.0, rest = 0.0, rate = 0.0;
  if (c.duration > 0.0) {
    const double tau = std::clamp(t / c.duration, 0.0, 1.0);
    const double tau4 = tau * tau * tau * tau;
    g = c.duration * (tau + tau4 * (-2.5 + tau * (3.0 - tau)));
    const TimeLaw law = quintic(t, c.duration);
    rest = 1.0 - law.s;
    rate = -law.ds;
  }
  s.p = c.p + g * c.v;
  const Vec3 turn = g * c.w;
  const double angle = turn.norm();
  s.q = angle > 0.0 ? (Quat(Eigen::AngleAxisd(angle, turn / angle)) * c.q).normalized() : c.q;
  s.v = rest * c.v;
  s.w = rest * c.w;
  s.a = rate * c.v;
  s.dw = rate * c.w;
  return s;
}

}  // namespace ff::traj
