#include "plant_checks.hpp"

#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <freefloat/fmi/model.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <regex>
#include <stdexcept>

namespace ff::plant {
namespace {

[[noreturn]] void bad(const std::string& name, const std::string& what) {
  throw ff::fmi::Error("parameter " + name + ": " + what);
}

void checkPositive(const std::string& name, double value, bool allowZero) {
  if (!std::isfinite(value) || value < 0.0 || (!allowZero && value == 0.0))
    bad(name, std::string("must be finite and ") + (allowZero ? ">= 0" : "> 0") + ", got " +
                  ff::fmi::formatNumber(value, 12));
}

template <std::size_t N>
void checkFinite(const std::string& name, const double (&values)[N]) {
  for (std::size_t i = 0; i < N; ++i)
    if (!std::isfinite(values[i])) bad(name + "[" + std::to_string(i + 1) + "]", "is not finite");
}

}  // namespace

void validateTunables(const PlantState& s) {
  checkPositive("servo.gain", s.servoGain, s.actuation != kServo);
}

std::string toParameterName(const std::string& message) {
  if (std::string tree = ff::fmi::treeParameterName(message); !tree.empty()) return tree;
  struct Rule {
    std::regex pattern;
    std::string name;  // $1 = 0-based index in the dynamics core, replaced below by index + 1
  };
  static const Rule rules[] = {
      {std::regex(R"(^RobotParams\.baseMass)"), "robot.base.mass"},
      {std::regex(R"(^RobotParams\.baseCom)"), "robot.base.com"},
      {std::regex(R"(^RobotParams\.baseInertia)"), "robot.base.inertia"},
      {std::regex(R"(^RobotParams\.linkMass\[(\d+)\]( \(link \d+\))?)"), "robot.link[#].mass"},
      {std::regex(R"(^RobotParams\.linkCom\[(\d+)\]( \(link \d+\))?)"), "robot.link[#].com"},
      {std::regex(R"(^RobotParams\.linkInertia\[(\d+)\]( \(link \d+\))?)"),
       "robot.link[#].inertia"},
      {std::regex(R"(^RobotParams\.jointXyz\[(\d+)\]( \(link \d+\))?)"), "robot.joint[#].xyz"},
      {std::regex(R"(^RobotParams\.jointRpy\[(\d+)\]( \(link \d+\))?)"), "robot.joint[#].rpy"},
      {std::regex(R"(^RobotParams\.eeXyz)"), "robot.ee.xyz"},
      {std::regex(R"(^RobotParams\.eeRpy)"), "robot.ee.rpy"},
      {std::regex(R"(^TargetParams\.mass)"), "target.mass"},
      {std::regex(R"(^TargetParams\.com)"), "target.com"},
      {std::regex(R"(^TargetParams\.inertia)"), "target.inertia"},
  };
  for (const Rule& rule : rules) {
    std::smatch m;
    if (!std::regex_search(message, m, rule.pattern)) continue;
    std::string name = rule.name;
    const auto hash = name.find('#');
    if (hash != std::string::npos) name.replace(hash, 1, std::to_string(std::stoi(m[1]) + 1));
    return name + message.substr(static_cast<std::size_t>(m.length(0)));
  }
  return message;
}

void validateParameters(const PlantState& s) {
  try {
    ff::dyn::validate(s.robot);
    ff::dyn::validate(s.target);
  } catch (const std::invalid_argument& e) {
    throw ff::fmi::Error("parameter " + toParameterName(e.what()));
  }
  // The dynamics core admits a massless payload (no target); a massless body with rotational
  // inertia is not physical.
  if (s.target.mass == 0.0)
    for (double I : s.target.inertia)
      if (I != 0.0) bad("target.inertia", "must be zero when target.mass is 0 (no target)");
  double norm2 = 0.0;
  for (double c : s.baseQuat0) norm2 += c * c;
  if (!std::isfinite(norm2) || norm2 < 1e-12)
    bad("base.quat0", "must be a nonzero quaternion (it is normalized), got norm " +
                          ff::fmi::formatNumber(std::sqrt(norm2), 12));
  if (s.actuation < kAcceleration || s.actuation > kServo)
    bad("actuation",
        "must be 1 (acceleration), 2 (torque) or 3 (servo), got " + std::to_string(s.actuation));
  if (s.limitsMode != kIgnore && s.limitsMode != kSaturate)
    bad("limits.mode", "must be 1 (ignore) or 2 (saturate), got " + std::to_string(s.limitsMode));
  checkFinite("limits.lower", s.lower);
  checkFinite("limits.upper", s.upper);
  for (int i = 0; i < s.robot.nj; ++i) {
    const std::string k = "[" + std::to_string(i + 1) + "]";
    checkPositive("limits.effort" + k, s.effort[i], false);
    if (!(s.lower[i] <= s.upper[i]))
      bad("limits.lower" + k, "must be <= limits.upper" + k + ", got " +
                                  ff::fmi::formatNumber(s.lower[i], 12) + " > " +
                                  ff::fmi::formatNumber(s.upper[i], 12));
  }
  checkFinite("q0", s.q0);
  checkFinite("qd0", s.qd0);
  checkFinite("base.twist0", s.baseTwist0);
  checkFinite("base.r0", s.baseR0);
  validateTunables(s);
  checkPositive("rtol", s.rtol, false);
  checkPositive("atol", s.atol, false);
  checkPositive("capture.tol_r", s.captureTolR, true);
  checkPositive("capture.tol_angle", s.captureTolAngle, true);
  checkPositive("capture.tol_v", s.captureTolV, true);
}

}  // namespace ff::plant
