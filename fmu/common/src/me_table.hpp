// The Model Exchange table of a model with continuous states (DESIGN §19): its co-simulation
// table followed by one local variable per continuous state (initial calculated: the model
// computes them from its parameters at initialization) and one per derivative, "der(<state>)".
// Neither kind has storage in the model's State: Instance serves them from the model's
// getContinuousStates() and derivatives().
#pragma once

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// The table with the state and derivative variables appended and modelExchange set. Throws
/// Error if md has no continuous states.
ModelDescription withContinuousStates(const ModelDescription& md);

/// The table of the FMI 3.0 form: the Model Exchange table for a model with continuous states
/// (its FMU gives both interfaces), else md.
inline ModelDescription table3(const ModelDescription& md) {
  return md.continuousStates.empty() ? md : withContinuousStates(md);
}

/// Value reference of the first state variable of a Model Exchange table (the derivatives
/// follow the m states); the variable count for a co-simulation table.
std::size_t firstStateReference(const ModelDescription& md);

}  // namespace ff::fmi
