// The sensor FMU's parameter checks (DESIGN §5, §11): every failure an ff::fmi::Error naming
// the parameter.
#include "sensor_checks.hpp"

#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <string>

namespace ff::sensor {

namespace {

std::string num(double v) { return ff::fmi::formatNumber(v, 12); }

[[noreturn]] void bad(const std::string& name, const std::string& what) {
  throw ff::fmi::Error("parameter '" + name + "' " + what);
}

void nonNegative(const char* name, double v) {
  if (!std::isfinite(v) || v < 0.0) bad(name, "must be finite and >= 0, got " + num(v));
}

void filterOrder(const char* order, int value, const char* cutoff, double fc) {
  if (value < 0 || value > 2) bad(order, "must be 0 (off), 1 or 2, got " + std::to_string(value));
  if (value > 0 && !(std::isfinite(fc) && fc > 0.0))
    bad(cutoff, "must be finite and > 0 when the filter is on, got " + num(fc));
}

void belowNyquist(const char* cutoff, double fc, double period, const std::string& of) {
  const double nyquist = 0.5 / period;
  if (fc >= nyquist)
    bad(cutoff,
        "= " + num(fc) + " Hz is not below the Nyquist frequency " + num(nyquist) + " Hz of " + of);
}

}  // namespace

void validateParameters(const SensorState& s) {
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(s.ftBias[i]))
      bad("ft.bias[" + std::to_string(i + 1) + "]", "is not finite (" + num(s.ftBias[i]) + ")");
  nonNegative("ft.noise.force_std", s.ftForceStd);
  nonNegative("ft.noise.torque_std", s.ftTorqueStd);
  nonNegative("ft.resolution.force", s.ftResForce);
  nonNegative("ft.resolution.torque", s.ftResTorque);
  nonNegative("ft.sample_period", s.ftSamplePeriod);
  nonNegative("twist.noise.linear_std", s.twLinStd);
  nonNegative("twist.noise.angular_std", s.twAngStd);
  filterOrder("ft.filter.order", s.ftOrder, "ft.filter.cutoff", s.ftCutoff);
  filterOrder("twist.filter.order", s.twOrder, "twist.filter.cutoff", s.twCutoff);
  if (s.accSource != kAccPlant && s.accSource != kAccDifferentiated)
    bad("acc.source",
        "must be plant (1) or differentiated (2), got " + std::to_string(s.accSource));
  if (s.accSource == kAccDifferentiated)
    filterOrder("acc.filter.order", s.accOrder, "acc.filter.cutoff", s.accCutoff);
  if (s.ftDelay < 0 || s.ftDelay > kMaxDelay)
    bad("ft.delay",
        "must be 0.." + std::to_string(kMaxDelay) + " samples, got " + std::to_string(s.ftDelay));
  if (s.ftOrder > 0 && s.ftSamplePeriod > 0.0)
    belowNyquist("ft.filter.cutoff", s.ftCutoff, s.ftSamplePeriod,
                 "ft.sample_period = " + num(s.ftSamplePeriod) + " s");
}

void validateStep(const SensorState& s, double t, double h) {
  const std::string step =
      "the communication step h = " + num(h) + " s (step from t = " + num(t) + ")";
  if (s.ftSamplePeriod > 0.0) {
    const double m = s.ftSamplePeriod / h;
    // Rounding of a period typed in decimal (0.003 / 0.001 = 2.9999999999999996): 1e-9.
    if (m < 1.0 - 1e-9 || std::fabs(m - std::round(m)) > 1e-9 * m)
      bad("ft.sample_period",
          "= " + num(s.ftSamplePeriod) + " s is not an integer multiple of " + step);
  }
  if (s.ftOrder > 0 && s.ftSamplePeriod == 0.0)
    belowNyquist("ft.filter.cutoff", s.ftCutoff, h, step);
  if (s.twOrder > 0) belowNyquist("twist.filter.cutoff", s.twCutoff, h, step);
  if (s.accSource == kAccDifferentiated && s.accOrder > 0)
    belowNyquist("acc.filter.cutoff", s.accCutoff, h, step);
}

}  // namespace ff::sensor
