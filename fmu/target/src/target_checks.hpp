// Parameter and input checks of the target FMU: every failure is an ff::fmi::Error naming the
// variable.
#pragma once

#include <freefloat/fmi/model.hpp>

#include "rigid_body.hpp"
#include "target_state.hpp"

namespace ff::target {

/// The body of the parameters: every Real parameter finite, mass > 0, the inertia positive
/// definite and within the triangle inequality, rtol in (0, 1e-3]. quat0 is checked by
/// initialMotion.
Body bodyOf(const TargetState& s);
/// The motion of r0, quat0, v0, w0 (quat0 normalized, a warning if off unit).
Motion initialMotion(ff::fmi::Context& ctx, const Body& b, const TargetState& s);
/// The held handle's pose and twist of the inputs (held.quat normalized; Error if it is zero).
FrameMotion heldHandle(ff::fmi::Context& ctx, const TargetState& s, int* offUnit);

}  // namespace ff::target
