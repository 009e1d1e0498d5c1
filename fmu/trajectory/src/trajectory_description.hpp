// The trajectory FMU's variable table (DESIGN §5, §7).
#pragma once

#include <freefloat/fmi/model.hpp>

#include "trajectory_state.hpp"

namespace ff::traj {

/// The table, built once (also where the FMI layer is not linked: bench/monolithic.cpp); the
/// parameter checks read the parameters through it.
const ff::fmi::ModelDescription& trajectoryTable();

}  // namespace ff::traj
