// Sensor FMU (DESIGN §11): measured F/T wrench, twist and acceleration from the plant's true
// ones. Outputs at a communication point are a function of the State and the inputs at that
// point (updateOutputs); doStep commits that point (F/T sample, previous twist) and advances
// the filters over the held step. With every effect off each output is its input, bit for bit:
// no arithmetic touches a value whose effect is off.
#include <cmath>
#include <cstdint>
#include <freefloat/fmi/registration.hpp>

#include "sensor_checks.hpp"
#include "sensor_description.hpp"

namespace ff::sensor {

namespace {

/// y rounded to the nearest multiple of res (half to even, as the FPU's default mode).
double quantize(double y, double res) { return res > 0.0 ? res * std::nearbyint(y / res) : y; }

}  // namespace

class SensorModel : public ff::fmi::ModelT<SensorState> {
 public:
  void enterInitialization(ff::fmi::Context&, double startTime) override {
    s.t0 = startTime;
    s.time = startTime;
  }
  void exitInitialization(ff::fmi::Context&) override;
  void doStep(ff::fmi::Context& ctx, double t, double h) override;
  void updateOutputs(ff::fmi::Context&) override;

 private:
  struct Point {  // the values of the current communication point
    double zFt[6], zTw[6], twist[6], diff[6];
    bool sample;
    long j;  ///< sample index
    double q[6];
  };
  void evaluate(Point& p) const;
  void ftInput(double* z) const;
  double ftOutput(const Point& p, int c) const;
  void drawNoise();
};

void SensorModel::drawNoise() {
  for (int i = 0; i < 12; i += 2) nextNormalPair(s.rng, s.noise[i], s.noise[i + 1]);
}

void SensorModel::exitInitialization(ff::fmi::Context&) {
  validateParameters(s);
  // Filters start in steady state at the initial (noise-free) input; the first F/T sample is
  // taken at the start time.
  s.ftFilter = discretize(0, 0.0, 1.0);
  s.twFilter = s.accFilter = s.ftFilter;
  s.hDisc = 0.0;
  for (int c = 0; c < 6; ++c) {
    settle(s.inFt[c] + s.ftBias[c], s.xFt[c]);
    settle(s.inTwist[c], s.xTw[c]);
    settle(0.0, s.xAcc[c]);
  }
  s.hasPrev = 0;
  s.hPrev = 0.0;
  s.nSamples = 0;
  s.rng = seedRng(static_cast<std::uint64_t>(static_cast<std::uint32_t>(s.seed)));
  drawNoise();
}

void SensorModel::ftInput(double* z) const {
  for (int c = 0; c < 6; ++c) {
    double v = s.inFt[c];
    if (s.ftBias[c] != 0.0) v += s.ftBias[c];
    const double std = c < 3 ? s.ftForceStd : s.ftTorqueStd;
    if (std > 0.0) v += std * s.noise[c];
    z[c] = v;
  }
}

void SensorModel::evaluate(Point& p) const {
  ftInput(p.zFt);
  for (int c = 0; c < 6; ++c) {
    const double std = c < 3 ? s.twLinStd : s.twAngStd;
    p.zTw[c] = std > 0.0 ? s.inTwist[c] + std * s.noise[6 + c] : s.inTwist[c];
    p.twist[c] = s.twOrder > 0 ? s.xTw[c][0] : p.zTw[c];
    // Backward difference of the measured twist; 0 at the first point.
    p.diff[c] = s.hasPrev ? (p.twist[c] - s.twPrev[c]) / s.hPrev : 0.0;
  }
  // An F/T sample is due at t0 + j T (every point for T = 0); tolerance: the rounding of
  // t0 + k h that the FMI layer accepts for the time of a step (1e-6 h).
  p.sample = true;
  p.j = s.nSamples;
  if (s.ftSamplePeriod > 0.0) {
    const double r = (s.time - s.t0) / s.ftSamplePeriod;
    const double j = std::round(r);
    p.sample = std::fabs(r - j) * s.ftSamplePeriod <= 1e-6 * (s.hPrev > 0 ? s.hPrev : 1.0) &&
               static_cast<long>(j) >= s.nSamples;
    p.j = static_cast<long>(j);
  }
  for (int c = 0; c < 6; ++c) {
    const double y = s.ftOrder > 0 ? s.xFt[c][0] : p.zFt[c];
    p.q[c] = quantize(y, c < 3 ? s.ftResForce : s.ftResTorque);
  }
}

double SensorModel::ftOutput(const Point& p, int c) const {
  if (!p.sample) return s.held[c];
  // Delay of d samples: sample j - d, the first one while fewer than d were taken.
  const long src = p.j - s.ftDelay;
  if (src >= p.j) return p.q[c];
  if (src <= 0) return p.j == 0 ? p.q[c] : s.first[c];
  return s.line[src % (kMaxDelay + 1)][c];
}

void SensorModel::updateOutputs(ff::fmi::Context&) {
  Point p;
  evaluate(p);
  for (int c = 0; c < 6; ++c) {
    s.outFt[c] = ftOutput(p, c);
    s.outTwist[c] = p.twist[c];
    if (s.accSource == kAccPlant)
      s.outAcc[c] = s.inAcc[c];
    else
      s.outAcc[c] = s.accOrder > 0 ? s.xAcc[c][0] : p.diff[c];
  }
}

void SensorModel::doStep(ff::fmi::Context&, double t, double h) {
  if (h != s.hDisc) {  // first step, or the master changed the step
    validateStep(s, t, h);
    s.ftFilter = discretize(s.ftOrder, s.ftCutoff, h);
    s.twFilter = discretize(s.twOrder, s.twCutoff, h);
    s.accFilter = discretize(s.accSource == kAccDifferentiated ? s.accOrder : 0, s.accCutoff, h);
    s.hDisc = h;
  }
  Point p;
  evaluate(p);
  if (p.sample) {  // commit this point's F/T sample
    for (int c = 0; c < 6; ++c) {
      s.held[c] = ftOutput(p, c);
      s.line[p.j % (kMaxDelay + 1)][c] = p.q[c];
      if (p.j == 0) s.first[c] = p.q[c];
    }
    s.nSamples = static_cast<int>(p.j + 1);
  }
  for (int c = 0; c < 6; ++c) {
    advance(s.ftFilter, p.zFt[c], s.xFt[c]);
    advance(s.twFilter, p.zTw[c], s.xTw[c]);
    advance(s.accFilter, p.diff[c], s.xAcc[c]);
    s.twPrev[c] = p.twist[c];
  }
  s.hasPrev = 1;
  s.hPrev = h;
  s.time = t + h;
  drawNoise();
}

}  // namespace ff::sensor

FF_FMI_REGISTER_MODEL(ff::sensor::SensorModel, ff::sensor::describeSensor)
