// controller_gj.fmu's variable table: the port table of both controllers
// (controller_description.cpp) with its own model name and description.
#include <freefloat/fmi/model.hpp>
#include <string>

#include "controller_state.hpp"

namespace ff::ctrl {

ff::fmi::ModelDescription describeGeneralizedJacobianController(int joints) {
  return describeController(
      joints, "controller_gj",
      "FreeFloat resolved-acceleration controller through the generalized Jacobian of the "
      "robot with the estimated target ahat (baseline with the ports of controller.fmu)",
      "J*, the generalized Jacobian (6 x " + std::to_string(joints) + ") that is pseudo-inverted",
      {"q", "ahat"});
}

}  // namespace ff::ctrl
