// The fuzzer's own model of the FMI 2.0 co-simulation state machine (FMI 2.0.x, section 4.2.4,
// the table of allowed calls per state) and of what may be set where (section 2.2.7). It is
// written from the standard, not from fmu/common, so that it can disagree with the FMUs.
#pragma once

#include <cmath>
#include <string>

#include "model_description.hpp"

namespace ff::fuzz {

enum State : unsigned {
  kInstantiated = 1u << 0,
  kInitializationMode = 1u << 1,
  kStepComplete = 1u << 2,
  kStepInProgress = 1u << 3,
  kStepFailed = 1u << 4,
  kStepCanceled = 1u << 5,
  kTerminated = 1u << 6,
  kErrorState = 1u << 7,
};

inline const char* stateName(unsigned s) {
  switch (s) {
    case kInstantiated:
      return "Instantiated";
    case kInitializationMode:
      return "InitializationMode";
    case kStepComplete:
      return "StepComplete";
    case kStepInProgress:
      return "StepInProgress";
    case kStepFailed:
      return "StepFailed";
    case kStepCanceled:
      return "StepCanceled";
    case kTerminated:
      return "Terminated";
    case kErrorState:
      return "Error";
  }
  return "?";
}

/// Allowed states per function (FMI 2.0 co-simulation state table).
namespace allowed {
constexpr unsigned kAny = kInstantiated | kInitializationMode | kStepComplete | kStepInProgress |
                          kStepFailed | kStepCanceled | kTerminated | kErrorState;
constexpr unsigned kNotInProgress = kAny & ~kStepInProgress;  // free, reset, FMU state
constexpr unsigned kSetupExperiment = kInstantiated;
constexpr unsigned kEnterInit = kInstantiated;
constexpr unsigned kExitInit = kInitializationMode;
constexpr unsigned kTerminate = kStepComplete | kStepFailed;
constexpr unsigned kGet =
    kInitializationMode | kStepComplete | kStepFailed | kStepCanceled | kTerminated | kErrorState;
constexpr unsigned kSet = kInstantiated | kInitializationMode | kStepComplete;
constexpr unsigned kDoStep = kStepComplete;
constexpr unsigned kCancelStep = kStepInProgress;
constexpr unsigned kStatus = kStepComplete | kStepInProgress | kStepFailed | kTerminated;
}  // namespace allowed

/// What the layer of one instance is, as far as the oracle knows.
struct Record {
  unsigned state = kInstantiated;
  double startTime = 0.0;
  double time = 0.0;  ///< instance time: start, then the end of each successful step
  bool stopDefined = false;
  double stopTime = 0.0;
};

/// FMI 2.0 section 2.2.7 / 4.2.4: may v be set in state s?
inline bool settable(const ScalarVariable& v, unsigned s) {
  if (v.variability == "constant" || v.causality == "independent") return false;
  const bool input = v.causality == "input";
  if (s == kInstantiated) return input || v.initial == "exact" || v.initial == "approx";
  if (s == kInitializationMode) return input || v.initial == "exact";
  if (s == kStepComplete)
    return input || (v.causality == "parameter" && v.variability == "tunable");
  return false;
}

/// A step from t of h that the standard requires to be refused: not finite, h <= 0, not at
/// the instance time (well beyond rounding), or past a defined stop time.
inline bool stepIsInvalid(const Record& r, double t, double h) {
  if (!std::isfinite(t) || !std::isfinite(h) || !(h > 0)) return true;
  const double slack = 1e-3 * h + 1e-9 * (1.0 + std::fabs(r.time));
  if (std::fabs(t - r.time) > slack) return true;
  return r.stopDefined && t + h > r.stopTime + slack;
}

}  // namespace ff::fuzz
