// Parameter validation at exitInitializationMode: every error names the FMI variable.
#pragma once

#include <string>

#include "plant_state.hpp"

namespace ff::plant {

/// Throws ff::fmi::Error naming the offending parameter (robot.*, target.*, base.quat0,
/// actuation, servo.gain, rtol, atol).
void validateParameters(const PlantState& s);

/// The checks of the tunable parameters (servo.gain), also run before each step.
void validateTunables(const PlantState& s);

/// Rewrites a dynamics-core field name at the start of `message` ("RobotParams.linkMass[2]
/// (link 3): ...") into the FMI parameter name ("robot.link[3].mass: ..."); other messages are
/// returned unchanged.
std::string toParameterName(const std::string& message);

}  // namespace ff::plant
