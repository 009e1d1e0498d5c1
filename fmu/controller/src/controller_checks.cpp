// The parameter and output checks of both controller FMUs (DESIGN §6): every failure an
// ff::fmi::Error naming the variable.
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <string>

#include "controller_state.hpp"

namespace ff::ctrl {
namespace {

std::string str(double x) { return ff::fmi::formatNumber(x, 12); }

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

void requirePositive(const std::string& name, double x) {
  if (!positive(x))
    throw ff::fmi::Error("parameter " + name + " = " + str(x) + " must be finite and > 0");
}

}  // namespace

void validateGains(const ControllerState& s) {
  for (int i = 0; i < 6; ++i) {
    // The chapter takes Kv strictly and Lambda positive definite (§3.1, eq. 9). The name is
    // built only for the message (this runs at every evaluation).
    if (!positive(s.Kv[i])) requirePositive("Kv[" + std::to_string(i + 1) + "]", s.Kv[i]);
    if (!positive(s.Lambda[i]))
      requirePositive("Lambda[" + std::to_string(i + 1) + "]", s.Lambda[i]);
  }
  for (int i = 0; i < 6; ++i)  // the second end-effector's task (used if robot.ee2.joint != 0)
    if (!positive(s.Kv2[i]) || !positive(s.Kp2[i]))
      requirePositive((positive(s.Kv2[i]) ? "Kp2[" : "Kv2[") + std::to_string(i + 1) + "]",
                      positive(s.Kv2[i]) ? s.Kp2[i] : s.Kv2[i]);
  // The joint-space task of the joints off the ee's chain: zero gains switch it off.
  if (!(std::isfinite(s.Kq) && s.Kq >= 0.0))
    throw ff::fmi::Error("parameter Kq = " + str(s.Kq) + " must be finite and >= 0");
  if (!(std::isfinite(s.Dq) && s.Dq >= 0.0))
    throw ff::fmi::Error("parameter Dq = " + str(s.Dq) + " must be finite and >= 0");
}

void validateParameters(const ControllerState& s) {
  validateGains(s);
  if (!(std::isfinite(s.kNull) && s.kNull >= 0.0))
    throw ff::fmi::Error("parameter k_null = " + str(s.kNull) + " must be finite and >= 0");
  requirePositive("pinv_damping", s.pinvDamping);
  if (!(std::isfinite(s.condMax) && s.condMax > 1.0))
    throw ff::fmi::Error("parameter cond_max = " + str(s.condMax) + " must be finite and > 1");
  for (int i = 0; i < s.robot.nj; ++i)
    if (!std::isfinite(s.q0[i]))
      throw ff::fmi::Error("parameter q0[" + std::to_string(i + 1) + "] = " + str(s.q0[i]) +
                           " is not finite");
}

void checkOutputsFinite(const ControllerState& s, double t) {
  struct Out {
    const char* name;
    const double* v;
    int n;
  };
  const Out outs[] = {{"qdd_cmd", s.qddCmd, s.robot.nj},
                      {"s", s.s, 6},
                      {"eta", s.eta, 6},
                      {"deta", s.deta, 6},
                      {"e_p", s.eP, 3},
                      {"e_o", s.eO, 3}};
  for (const Out& o : outs)
    for (int i = 0; i < o.n; ++i)
      if (!std::isfinite(o.v[i]))
        throw ff::fmi::Error(std::string("output ") + o.name + "[" + std::to_string(i + 1) +
                             "] is not finite (held over the step from t = " + str(t) + ")");
}

}  // namespace ff::ctrl
