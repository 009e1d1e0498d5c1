// The target FMU's variable table (DESIGN §17).
#pragma once

#include <freefloat/fmi/model.hpp>

#include "target_state.hpp"

namespace ff::target {

/// The table, built once; the parameter checks read the parameters through it.
const ff::fmi::ModelDescription& targetTable();

}  // namespace ff::target
