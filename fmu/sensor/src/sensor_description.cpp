// The sensor FMU's variable table (modelDescription.xml is generated from it) and its parameter
// checks (DESIGN §5, §11).
#include "sensor_description.hpp"

#include <array>
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>
#include <string>

namespace ff::sensor {

namespace {

using ff::fmi::Causality;
using ff::fmi::linearAngular;
using ff::fmi::Variability;
using S = SensorState;

constexpr auto P = Causality::Parameter;
constexpr auto F = Variability::Fixed;

void declareFt(ff::fmi::Declarer<S>& d) {
  // Tunable: a bias that steps during a run is the sensor fault a scenario scripts; it is read
  // at every evaluation, and the FMI layer refuses a non-finite value when it is set.
  d.real("ft.bias", &S::ftBias)
      .parameter()
      .variability(Variability::Tunable)
      .units(linearAngular("N", "N.m"))
      .description("F/T bias added to the true wrench");
  d.real("ft.noise.force_std", &S::ftForceStd, P, F, "N",
         "Std of the Gaussian force noise per communication step, before the filter (0 = off)",
         0.0);
  d.real("ft.noise.torque_std", &S::ftTorqueStd, P, F, "N.m",
         "Std of the Gaussian torque noise per communication step, before the filter (0 = off)",
         0.0);
  d.integer("ft.filter.order", &S::ftOrder, P, F,
            "F/T low-pass order: 0 off, 1 first order, 2 Butterworth", 0);
  d.real("ft.filter.cutoff", &S::ftCutoff, P, F, "Hz", "F/T low-pass cutoff frequency", 100.0);
  d.real("ft.sample_period", &S::ftSamplePeriod, P, F, "s",
         "F/T sample period, an integer multiple of the communication step (0 = every step); "
         "zero-order hold between samples",
         0.0);
  d.integer("ft.delay", &S::ftDelay, P, F,
            "F/T delay in samples (0.." + std::to_string(kMaxDelay) + ")", 0);
  d.real("ft.resolution.force", &S::ftResForce, P, F, "N", "F/T force quantization step (0 = off)",
         0.0);
  d.real("ft.resolution.torque", &S::ftResTorque, P, F, "N.m",
         "F/T torque quantization step (0 = off)", 0.0);
}

void declareTwistAndAcc(ff::fmi::Declarer<S>& d) {
  d.real("twist.noise.linear_std", &S::twLinStd, P, F, "m/s",
         "Std of the Gaussian linear-velocity noise per communication step (0 = off)", 0.0);
  d.real("twist.noise.angular_std", &S::twAngStd, P, F, "rad/s",
         "Std of the Gaussian angular-velocity noise per communication step (0 = off)", 0.0);
  d.integer("twist.filter.order", &S::twOrder, P, F,
            "Twist low-pass order: 0 off, 1 first order, 2 Butterworth", 0);
  d.real("twist.filter.cutoff", &S::twCutoff, P, F, "Hz", "Twist low-pass cutoff frequency", 100.0);
  d.enumType({"AccSource",
              "Where the measured end-effector acceleration comes from",
              {{"plant", "the plant's acceleration (ideal)"},
               {"differentiated", "filtered backward difference of the measured twist"}}});
  d.enumeration("acc.source", &S::accSource, "AccSource", P, F,
                "Measured acceleration: plant (ideal) or differentiated", kAccPlant);
  d.integer("acc.filter.order", &S::accOrder, P, F,
            "Low-pass order of the differentiated acceleration: 0 off, 1, 2 Butterworth", 2);
  d.real("acc.filter.cutoff", &S::accCutoff, P, F, "Hz",
         "Low-pass cutoff of the differentiated acceleration", 20.0);
  d.integer("noise.seed", &S::seed, P, F, "Seed of the noise generator", 1);
}

void declarePorts(ff::fmi::Declarer<S>& d) {
  const auto wrench = linearAngular("N", "N.m");
  const auto twist = linearAngular("m/s", "rad/s");
  const auto acc = linearAngular("m/s2", "rad/s2");
  // FMI 2.0 names are unique within an FMU: the outputs carry the plant's names (what the
  // adaptation reads), the inputs the prefix 'true.'.
  d.real("true.ft.wrench", &S::inFt).input().units(wrench).description("True F/T wrench, ee axes");
  d.real("true.ee.twist", &S::inTwist).input().units(twist).description("True ee body twist nu");
  d.real("true.ee.acc", &S::inAcc).input().units(acc).description("True ee body acceleration");
  d.real("ft.wrench", &S::outFt).output().units(wrench).description("Measured F/T wrench, ee axes");
  d.real("ee.twist", &S::outTwist).output().units(twist).description("Measured ee body twist");
  d.real("ee.acc", &S::outAcc).output().units(acc).description("Measured ee body acceleration");
  d.feedthrough("ft.wrench", {"true.ft.wrench"});
  d.feedthrough("ee.twist", {"true.ee.twist"});
  d.feedthrough("ee.acc", {"true.ee.acc", "true.ee.twist"});
}

}  // namespace

ff::fmi::ModelDescription describeSensor() {
  ff::fmi::ModelDescription md;
  md.modelName = "sensor";
  md.description =
      "FreeFloat sensing: measured F/T wrench, twist and acceleration from the true ones "
      "(identity by default)";
  md.defaultExperiment = {0.0, 20.0, 1e-3, 0.0};
  ff::fmi::Declarer<S> d(md);
  declareFt(d);
  declareTwistAndAcc(d);
  declarePorts(d);
  return md;
}

}  // namespace ff::sensor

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
