// The sensor FMU's whole instance state as one plain struct (FMU state get/set/serialize is a
// copy): parameters, inputs, outputs, filter states, the delay line and the noise generator.
#pragma once

#include "gaussian_rng.hpp"
#include "lowpass.hpp"

namespace ff::sensor {

/// Longest F/T delay in samples (the delay line is part of the fixed-size State).
constexpr int kMaxDelay = 256;

/// Values of the `acc.source` enumeration.
enum AccSource : int { kAccPlant = 1, kAccDifferentiated = 2 };

struct SensorState {
  // ---- parameters (all fixed)
  double ftBias[6];
  double ftForceStd = 0.0, ftTorqueStd = 0.0;
  int ftOrder = 0;
  double ftCutoff = 0.0;
  double ftSamplePeriod = 0.0;  ///< 0: every communication point
  int ftDelay = 0;              ///< samples
  double ftResForce = 0.0, ftResTorque = 0.0;
  double twLinStd = 0.0, twAngStd = 0.0;
  int twOrder = 0;
  double twCutoff = 0.0;
  int accSource = kAccPlant;
  int accOrder = 0;
  double accCutoff = 0.0;
  int seed = 0;
  // ---- inputs (true signals) and outputs (measured), end-effector body coordinates
  double inFt[6], inTwist[6], inAcc[6];
  double outFt[6], outTwist[6], outAcc[6];
  // ---- time and the step the filters are discretized for (0: none yet)
  double t0 = 0.0, time = 0.0;
  double hDisc = 0.0;
  Lowpass ftFilter, twFilter, accFilter;
  // ---- filter states (y, y') per channel
  double xFt[6][2], xTw[6][2], xAcc[6][2];
  // ---- differentiated acceleration: measured twist at the previous point and that step
  int hasPrev = 0;
  double twPrev[6];
  double hPrev = 0.0;
  // ---- F/T sampling: committed samples, the first one, a ring of the last ones, the held output
  int nSamples = 0;
  double first[6];
  double line[kMaxDelay + 1][6];
  double held[6];
  // ---- noise: generator state and the standard normals held over the current step
  RngState rng;
  double noise[12];  ///< F/T (6), then twist (6)
};

}  // namespace ff::sensor
