#include "target_checks.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <string>

#include "target_description.hpp"

namespace ff::target {
namespace {

// A quaternion shorter than this carries no attitude; one typed with 6 decimals (the defaults)
// is off unit length by up to ~3e-6, so only a larger deviation is worth a warning.
constexpr ff::fmi::NormLimits kQuatLimits{1e-9, 1e-5};

std::string str(double v) { return ff::fmi::formatNumber(v); }

void requireFiniteParameters(const TargetState& s) {
  const char* base = reinterpret_cast<const char*>(&s);
  for (const auto& var : targetTable().variables) {
    if (var.causality != ff::fmi::Causality::Parameter || var.type != ff::fmi::Type::Real) continue;
    const double value = *reinterpret_cast<const double*>(base + var.offset);
    if (!std::isfinite(value))
      throw ff::fmi::Error("parameter '" + var.name + "' is not finite (" + str(value) + ")");
  }
}

Quat quaternion(ff::fmi::Context& ctx, const std::string& subject, const double* x, int* offUnit) {
  const Quat q(x[0], x[1], x[2], x[3]);
  ff::fmi::checkNorm(ctx, subject, "quaternion", q.norm(), kQuatLimits, 17, offUnit);
  return q.normalized();
}

}  // namespace

Body bodyOf(const TargetState& s) {
  requireFiniteParameters(s);
  if (!(s.mass > 0.0)) throw ff::fmi::Error("parameter 'mass' must be > 0, got " + str(s.mass));
  const double* I = s.inertia;
  Body b;
  b.mass = s.mass;
  b.com = Vec3(s.com[0], s.com[1], s.com[2]);
  Mat3 Ic;
  Ic << I[0], I[3], I[5], I[3], I[1], I[4], I[5], I[4], I[2];
  b.setInertia(Ic);
  const Vec3 l = Eigen::SelfAdjointEigenSolver<Mat3>(b.Ic).eigenvalues();  // ascending
  if (!(l[0] > 0.0))
    throw ff::fmi::Error(
        "parameter 'inertia' must be positive definite, smallest principal "
        "moment " +
        str(l[0]));
  // Rounding of moments given to ~1e-12 is admitted (as the plant's check of its target).
  if (l[0] + l[1] < l[2] - 1e-12 * l[2])
    throw ff::fmi::Error(
        "parameter 'inertia' violates the triangle inequality (principal "
        "moments " +
        str(l[0]) + ", " + str(l[1]) + ", " + str(l[2]) + ")");
  if (!(s.rtol > 0.0 && s.rtol <= 1e-3))
    throw ff::fmi::Error("parameter 'rtol' must be in (0, 1e-3], got " + str(s.rtol));
  b.bMh.R = ff::dyn::rpyToRotation(Vec3(s.handleRpy[0], s.handleRpy[1], s.handleRpy[2]));
  b.bMh.p = Vec3(s.handleXyz[0], s.handleXyz[1], s.handleXyz[2]);
  return b;
}

Motion initialMotion(ff::fmi::Context& ctx, const Body& b, const TargetState& s) {
  FrameMotion f;
  f.r = Vec3(s.r0[0], s.r0[1], s.r0[2]);
  f.q = quaternion(ctx, "parameter 'quat0'", s.quat0, nullptr);
  f.v = Vec3(s.v0[0], s.v0[1], s.v0[2]);
  f.w = Vec3(s.w0[0], s.w0[1], s.w0[2]);
  return fromBodyFrame(b, f);
}

FrameMotion heldHandle(ff::fmi::Context& ctx, const TargetState& s, int* offUnit) {
  FrameMotion f;
  f.r = Vec3(s.heldR[0], s.heldR[1], s.heldR[2]);
  f.q = quaternion(ctx, "input held.quat", s.heldQuat, offUnit);
  f.v = Vec3(s.heldTwist[0], s.heldTwist[1], s.heldTwist[2]);
  f.w = Vec3(s.heldTwist[3], s.heldTwist[4], s.heldTwist[5]);
  return f;
}

}  // namespace ff::target
