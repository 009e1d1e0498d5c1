#include "freefloat/fmi/checks.hpp"

#include <cmath>
#include <sstream>

namespace ff::fmi {

std::string formatNumber(double x, int digits) {
  std::ostringstream os;
  os.precision(digits);
  os << x;
  return os.str();
}

bool checkNorm(Context& ctx, const std::string& subject, const char* what, double norm,
               const NormLimits& limits, int digits, int* offUnit) {
  if (!std::isfinite(norm)) throw Error(subject + " is not finite");
  if (norm <= limits.zeroNorm)
    throw Error(subject + " is a zero " + what + " (norm " + formatNumber(norm, digits) +
                "): it has no direction");
  const bool off = std::abs(norm - 1.0) > limits.unitTolerance;
  const bool wasOff = offUnit && *offUnit;
  if (off && !wasOff)
    ctx.warning(subject + " has norm " + formatNumber(norm, digits) +
                ", not 1: normalized to a unit " + what +
                (offUnit ? " (not repeated while it stays non-unit)" : ""));
  if (!off && wasOff) ctx.info(subject + " is a unit " + what + " again");
  if (offUnit) *offUnit = off ? 1 : 0;
  return off;
}

}  // namespace ff::fmi
