// The sensor FMU's parameter checks (DESIGN §5, §11).
#pragma once

#include <freefloat/fmi/model.hpp>

#include "sensor_state.hpp"

namespace ff::sensor {

/// The checks that need no step size, at exitInitialization: finite values, stds and
/// resolutions >= 0, orders 0..2, cutoffs > 0 where a filter is on, sample period >= 0, delay
/// 0..kMaxDelay, acc.source, and the F/T cutoff below the Nyquist frequency of a set sample
/// period. Throws ff::fmi::Error naming the parameter.
void validateParameters(const SensorState& s);

/// The checks against the communication step h of the step from t (when h first appears or
/// changes): the sample period an integer multiple of h, each cutoff below the Nyquist
/// frequency of the rate its filter's output is sampled at.
void validateStep(const SensorState& s, double t, double h);

}  // namespace ff::sensor
