#include "trajectory_checks.hpp"

#include <Eigen/Core>
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <string>

namespace ff::traj {

namespace {
// A direction or quaternion shorter than this carries no direction: an error, not a warning.
constexpr double kZeroNorm = 1e-9;
// Values typed with 6 decimals (the DESIGN defaults) are off unit length by up to ~3e-6; only a
// larger deviation is worth a warning. The value is normalized in either case.
constexpr double kUnitTolerance = 1e-5;

std::string str(double v) { return ff::fmi::formatNumber(v); }

template <int N>
void normalized(ff::fmi::Context& ctx, const char* name, const double* in, double* out,
                const char* what) {
  const Eigen::Map<const Eigen::Matrix<double, N, 1>> x(in);
  const double norm = x.norm();
  ff::fmi::checkNorm(ctx, std::string("parameter '") + name + "'", what, norm,
                     {kZeroNorm, kUnitTolerance}, 17);
  Eigen::Map<Eigen::Matrix<double, N, 1>> y(out);
  y = x / norm;
}
}  // namespace

void requireFiniteParameters(const ff::fmi::ModelDescription& md, const void* state) {
  const char* base = static_cast<const char*>(state);
  for (const auto& var : md.variables) {
    if (var.causality != ff::fmi::Causality::Parameter || var.type != ff::fmi::Type::Real) continue;
    const double value = *reinterpret_cast<const double*>(base + var.offset);
    if (!std::isfinite(value))
      throw ff::fmi::Error("parameter '" + var.name + "' is not finite (" + str(value) + ")");
  }
}

void requirePositive(const char* name, double value) {
  if (!(value > 0.0))
    throw ff::fmi::Error(std::string("parameter '") + name + "' must be > 0, got " + str(value));
}

void normalizedQuaternion(ff::fmi::Context& ctx, const char* name, const double in[4],
                          double out[4]) {
  normalized<4>(ctx, name, in, out, "quaternion");
}

void normalizedDirection(ff::fmi::Context& ctx, const char* name, const double in[3],
                         double out[3]) {
  normalized<3>(ctx, name, in, out, "direction");
}

void circlePlane(ff::fmi::Context& ctx, const double normal[3], const double dir[3], double e3[3],
                 double e1[3]) {
  normalizedDirection(ctx, "circle.normal", normal, e3);
  double d[3];
  normalizedDirection(ctx, "circle.dir", dir, d);
  const Eigen::Map<const Eigen::Vector3d> n(e3), v(d);
  const Eigen::Vector3d inPlane = v - n * n.dot(v);
  // Below this the in-plane direction is dominated by the rounding of dir (angle < ~0.06 deg).
  if (inPlane.norm() < 1e-3)
    throw ff::fmi::Error(
        "parameter 'circle.dir' is parallel to 'circle.normal'; it must point "
        "from p0 towards the centre, inside the plane of the circle");
  Eigen::Map<Eigen::Vector3d> u1(e1);
  u1 = inPlane.normalized();
}

}  // namespace ff::traj
