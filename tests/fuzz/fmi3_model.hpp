// What fmi3_fuzz needs of an FMI 3.0 modelDescription.xml (read with expat), and its own model
// of the FMI 3.0 state machine of co-simulation without event mode and of Model Exchange
// without events (FMI 3.0.2, sections 3.2 and 4.2; what may be set where, 2.4.7.4). Written
// from the standard, not from fmu/common, so that it can disagree with the FMUs.
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace ff::fuzz3 {

struct Variable {
  std::string name, type, causality = "local", variability = "continuous", initial;
  unsigned vr = 0;
  unsigned size = 1;  ///< elements (the product of its dimensions)
  std::vector<double> start;
};

struct Model {
  std::string token, identifier;
  bool modelExchange = false, coSimulation = false;
  std::size_t states = 0;  ///< ContinuousStateDerivative entries
  std::vector<Variable> variables;
};

/// Parses <dir>/modelDescription.xml; throws std::runtime_error naming the problem.
Model readModel(const std::string& dir);

enum State : unsigned {
  kInstantiated = 1u << 0,
  kInitializationMode = 1u << 1,
  kStepMode = 1u << 2,
  kEventMode = 1u << 3,
  kContinuousTimeMode = 1u << 4,
  kTerminated = 1u << 5,
  kErrorState = 1u << 6,
};

namespace allowed {
constexpr unsigned kAny = kInstantiated | kInitializationMode | kStepMode | kEventMode |
                          kContinuousTimeMode | kTerminated | kErrorState;
constexpr unsigned kGet =
    kInitializationMode | kStepMode | kEventMode | kContinuousTimeMode | kTerminated | kErrorState;
constexpr unsigned kSet =
    kInstantiated | kInitializationMode | kStepMode | kEventMode | kContinuousTimeMode;
constexpr unsigned kTerminate = kStepMode | kEventMode | kContinuousTimeMode;
constexpr unsigned kStates = kInitializationMode | kEventMode | kContinuousTimeMode | kTerminated;
}  // namespace allowed

/// May v be set in state s (FMI 3.0, 2.4.7.4 and the state tables)?
inline bool settable(const Variable& v, unsigned s) {
  if (v.variability == "constant" || v.causality == "independent") return false;
  const bool input = v.causality == "input";
  const std::string initial = !v.initial.empty() ? v.initial
                              : (v.causality == "parameter" || v.causality == "structuralParameter")
                                  ? "exact"
                              : input ? ""
                                      : "calculated";
  if (s == kInstantiated) return input || initial == "exact" || initial == "approx";
  if (s == kInitializationMode) return input || initial == "exact";
  if (s == kStepMode || s == kEventMode)
    return input || (v.causality == "parameter" && v.variability == "tunable");
  if (s == kContinuousTimeMode) return input;
  return false;
}

}  // namespace ff::fuzz3
