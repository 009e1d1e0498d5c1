// The sensor FMU's variable table (DESIGN §5, §11): modelDescription.xml is generated from it.
#include "sensor_description.hpp"

#include <array>
#include <freefloat/fmi/declarer.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>
#include <string>

namespace ff::sensor {

namespace {

using ff::fmi::linearAngular;
using ff::fmi::Variability;
using S = SensorState;

void declareFt(ff::fmi::Declarer<S>& d) {
  // Tunable: a bias that steps during a run is the sensor fault a scenario scripts; it is read
  // at every evaluation, and the FMI layer refuses a non-finite value when it is set.
  d.real("ft.bias", &S::ftBias)
      .parameter()
      .variability(Variability::Tunable)
      .units(linearAngular("N", "N.m"))
      .description("F/T bias added to the true wrench");
  d.real("ft.noise.force_std", &S::ftForceStd)
      .parameter()
      .unit("N")
      .description(
          "Std of the Gaussian force noise per communication step, before the filter (0 = off)")
      .start(0.0);
  d.real("ft.noise.torque_std", &S::ftTorqueStd)
      .parameter()
      .unit("N.m")
      .description(
          "Std of the Gaussian torque noise per communication step, before the filter (0 = off)")
      .start(0.0);
  d.integer("ft.filter.order", &S::ftOrder)
      .parameter()
      .description("F/T low-pass order: 0 off, 1 first order, 2 Butterworth")
      .start(0);
  d.real("ft.filter.cutoff", &S::ftCutoff)
      .parameter()
      .unit("Hz")
      .description("F/T low-pass cutoff frequency")
      .start(100.0);
  d.real("ft.sample_period", &S::ftSamplePeriod)
      .parameter()
      .unit("s")
      .description(
          "F/T sample period, an integer multiple of the communication step (0 = every step); "
          "zero-order hold between samples")
      .start(0.0);
  d.integer("ft.delay", &S::ftDelay)
      .parameter()
      .description("F/T delay in samples (0.." + std::to_string(kMaxDelay) + ")")
      .start(0);
  d.real("ft.resolution.force", &S::ftResForce)
      .parameter()
      .unit("N")
      .description("F/T force quantization step (0 = off)")
      .start(0.0);
  d.real("ft.resolution.torque", &S::ftResTorque)
      .parameter()
      .unit("N.m")
      .description("F/T torque quantization step (0 = off)")
      .start(0.0);
}

void declareTwistAndAcc(ff::fmi::Declarer<S>& d) {
  d.real("twist.noise.linear_std", &S::twLinStd)
      .parameter()
      .unit("m/s")
      .description("Std of the Gaussian linear-velocity noise per communication step (0 = off)")
      .start(0.0);
  d.real("twist.noise.angular_std", &S::twAngStd)
      .parameter()
      .unit("rad/s")
      .description("Std of the Gaussian angular-velocity noise per communication step (0 = off)")
      .start(0.0);
  d.integer("twist.filter.order", &S::twOrder)
      .parameter()
      .description("Twist low-pass order: 0 off, 1 first order, 2 Butterworth")
      .start(0);
  d.real("twist.filter.cutoff", &S::twCutoff)
      .parameter()
      .unit("Hz")
      .description("Twist low-pass cutoff frequency")
      .start(100.0);
  d.enumType({"AccSource",
              "Where the measured end-effector acceleration comes from",
              {{"plant", "the plant's acceleration (ideal)"},
               {"differentiated", "filtered backward difference of the measured twist"}}});
  d.enumeration("acc.source", &S::accSource, "AccSource")
      .parameter()
      .description("Measured acceleration: plant (ideal) or differentiated")
      .start(kAccPlant);
  // The same setting as an Integer, for importers that skip Enumeration variables (libcosim):
  // both variables are the one State field, so either sets it.
  d.integer("acc.source_code", &S::accSource)
      .parameter()
      .description(
          "Measured acceleration as an Integer (same setting as acc.source): 1 = plant, "
          "2 = differentiated")
      .start(kAccPlant);
  d.integer("acc.filter.order", &S::accOrder)
      .parameter()
      .description("Low-pass order of the differentiated acceleration: 0 off, 1, 2 Butterworth")
      .start(2);
  d.real("acc.filter.cutoff", &S::accCutoff)
      .parameter()
      .unit("Hz")
      .description("Low-pass cutoff of the differentiated acceleration")
      .start(20.0);
  d.integer("noise.seed", &S::seed).parameter().description("Seed of the noise generator").start(1);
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
  md.defaultExperiment = ff::fmi::kTable4Experiment;
  ff::fmi::Declarer<S> d(md);
  declareFt(d);
  declareTwistAndAcc(d);
  declarePorts(d);
  return md;
}

}  // namespace ff::sensor
