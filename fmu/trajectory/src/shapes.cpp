#include "shapes.hpp"

#include <algorithm>
#include <cmath>

namespace ff::traj {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TimeLaw quintic(double t, double duration) {
  // sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (DESIGN §7); outside [0, 1] the clipped tau
  // is constant, so both derivatives vanish there.
  TimeLaw law;
  const double tau = std::clamp(t / duration, 0.0, 1.0);
  const double tau2 = tau * tau;
  law.s = tau2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  if (tau <= 0.0 || tau >= 1.0) return law;
  const double omt = 1.0 - tau;
  law.ds = 30.0 * tau2 * omt * omt / duration;                             // sigma' / T
  law.dds = 60.0 * tau * omt * (1.0 - 2.0 * tau) / (duration * duration);  // sigma'' / T^2
  return law;
}

Sample table4(const Table4& c, double t) {
  // p = p0 + u A (1 - cos th)/2 with th = 2 pi n sigma: chain rule for pdot and pddot.
  const TimeLaw law = quintic(t, c.T);
  const double k = 2.0 * kPi * c.n;
  const double th = k * law.s, dth = k * law.ds, ddth = k * law.dds;
  const double half = 0.5 * c.A;
  Sample out;
  out.p = c.p0 + c.u * (half * (1.0 - std::cos(th)));
  out.v = c.u * (half * std::sin(th) * dth);
  out.a = c.u * (half * (std::cos(th) * dth * dth + std::sin(th) * ddth));
  out.q = c.q0;
  return out;
}

Sample minJerk(const MinJerk& c, double t) {
  const TimeLaw law = quintic(t, c.duration);
  Sample out;
  const Vec3 dp = c.p1 - c.p0;
  out.p = c.p0 + dp * law.s;
  out.v = dp * law.ds;
  out.a = dp * law.dds;
  // Relative rotation q0^-1 q1 on the short arc (w >= 0), as angle th about body axis k.
  Quat rel = c.q0.conjugate() * c.q1;
  if (rel.w() < 0.0) rel.coeffs() = -rel.coeffs();
  const Eigen::AngleAxisd aa(rel.normalized());
  const double th = aa.angle();
  // q(t) = q0 (x) rot(k, th sigma). k is fixed in the body and in rot(k, .), so the world
  // angular velocity R0 k th sigma' has a fixed direction: omega = R0 k th sigmadot.
  out.q = (c.q0 * Quat(Eigen::AngleAxisd(th * law.s, aa.axis()))).normalized();
  const Vec3 kWorld = c.q0 * aa.axis();
  out.w = kWorld * (th * law.ds);
  out.dw = kWorld * (th * law.dds);
  return out;
}

Sample circle(const Circle& c, double t) {
  // p = centre - r (cos phi e1 + sin phi e2), centre = p0 + r e1, e2 = e3 x e1, so p(0) = p0
  // and the point turns counter-clockwise about e3.
  const TimeLaw law = quintic(t, c.duration);
  const double k = 2.0 * kPi * c.turns;
  const double phi = k * law.s, dphi = k * law.ds, ddphi = k * law.dds;
  const Vec3 e2 = c.e3.cross(c.e1);
  const Vec3 radial = std::cos(phi) * c.e1 + std::sin(phi) * e2;   // centre -> point is -r radial
  const Vec3 tangent = std::sin(phi) * c.e1 - std::cos(phi) * e2;  // d(-radial)/dphi
  Sample out;
  out.p = c.p0 + c.radius * (c.e1 - radial);
  out.v = c.radius * dphi * tangent;
  out.a = c.radius * (ddphi * tangent + dphi * dphi * radial);
  out.q = c.q0;
  return out;
}

}  // namespace ff::traj
