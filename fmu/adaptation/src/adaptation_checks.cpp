// The adaptation FMU's parameter checks (DESIGN §6): every failure an ff::fmi::Error naming the
// parameter.
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <string>

#include "adaptation_state.hpp"

namespace ff::adapt {
namespace {

std::string str(double v) { return ff::fmi::formatNumber(v); }

std::string item(const char* name, int i) {
  return std::string(name) + "[" + std::to_string(i + 1) + "]";
}

}  // namespace

void validateParameters(const AdaptationState& s) {
  if (s.law < kNone || s.law > kCompositeFiltered)
    throw ff::fmi::Error("parameter 'law' = " + std::to_string(s.law) +
                         " is not one of 0 (none), 1 (gradient), 2 (composite), 3 "
                         "(composite_filtered)");
  if (s.law == kCompositeFiltered && !(s.filter_cutoff > 0.0 && std::isfinite(s.filter_cutoff)))
    throw ff::fmi::Error("parameter 'filter.cutoff' must be finite and > 0 for law 3, got " +
                         str(s.filter_cutoff) + " Hz");
  for (int i = 0; i < 10; ++i) {
    // Zero freezes that parameter; a negative gain would make V = a~^T Gamma a~ indefinite.
    if (!(s.gamma_inv[i] >= 0.0) || !std::isfinite(s.gamma_inv[i]))
      throw ff::fmi::Error("parameter '" + item("gamma_inv", i) +
                           "' must be finite and >= 0, got " + str(s.gamma_inv[i]));
    if (!std::isfinite(s.ahat0[i]))
      throw ff::fmi::Error("parameter '" + item("ahat0", i) + "' is not finite (" +
                           str(s.ahat0[i]) + ")");
  }
  for (int i = 0; i < 6; ++i)
    if (!(s.R[i] > 0.0) || !std::isfinite(s.R[i]))
      throw ff::fmi::Error("parameter '" + item("R", i) + "' must be finite and > 0, got " +
                           str(s.R[i]));
}

}  // namespace ff::adapt
