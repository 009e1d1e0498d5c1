// Checks shared by the models' validation code: numbers in messages, and the norm of a
// quaternion or direction that a model normalizes (an input read at every step, or a parameter
// read at initialization). Each caller keeps its own tolerances, justified where it is used.
#pragma once

#include <string>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// x with `digits` significant digits (17 round-trips a double), for messages.
std::string formatNumber(double x, int digits = 17);

/// Where the norm of a quaternion or direction counts as "no direction" and as "not unit".
struct NormLimits {
  double zeroNorm;       ///< |v| <= zeroNorm: the numbers carry no direction -> Error
  double unitTolerance;  ///< ||v| - 1| > unitTolerance: normalized with a warning
};

/// Checks `norm` = |v| of a quaternion or direction that the caller then divides by it.
/// `subject` names it in messages ("input ee.quat", "parameter 'quat0'"), `what` is its kind
/// ("quaternion", "direction"), norms print with `digits` significant digits.
/// Throws Error if the norm is not finite or <= limits.zeroNorm. If it is off unit, logs a
/// warning. With `offUnit` (a flag kept in the model State, for an input read at every step)
/// the warning is logged only when the value goes off unit, and an info when it comes back;
/// *offUnit is updated. Returns whether the norm is off unit.
bool checkNorm(Context& ctx, const std::string& subject, const char* what, double norm,
               const NormLimits& limits, int digits, int* offUnit = nullptr);

}  // namespace ff::fmi
