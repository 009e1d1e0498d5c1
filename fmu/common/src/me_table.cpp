#include "me_table.hpp"

namespace ff::fmi {
namespace {

/// The unit of a derivative: "m" -> "m/s", "rad/s" -> "rad/s2", "" -> "1/s".
std::string perSecond(const std::string& unit) {
  if (unit.empty()) return "1/s";
  if (unit.size() > 2 && unit.compare(unit.size() - 2, 2, "/s") == 0) return unit + "2";
  return unit + "/s";
}

}  // namespace

ModelDescription withContinuousStates(const ModelDescription& md) {
  if (md.continuousStates.empty())
    throw Error("model '" + md.modelName + "' has no continuous states (co-simulation only)");
  ModelDescription me = md;
  me.modelExchange = true;
  const std::size_t first = me.variables.size(), m = md.continuousStates.size();
  for (std::size_t k = 0; k < 2 * m; ++k) {
    const ContinuousState& x = md.continuousStates[k % m];
    Variable v;
    v.name = k < m ? x.name : "der(" + x.name + ")";
    v.valueReference = static_cast<unsigned>(first + k);
    v.type = Type::Real;
    v.causality = Causality::Local;
    v.variability = Variability::Continuous;
    v.initial = Initial::Calculated;
    v.hasStart = false;
    v.unit = k < m ? x.unit : perSecond(x.unit);
    v.description = k < m ? x.description : "Time derivative of " + x.name;
    v.continuousState = k < m;
    v.derivativeOf = k < m ? 0 : static_cast<unsigned>(first + k - m + 1);
    me.variables.push_back(std::move(v));
  }
  return me;
}

std::size_t firstStateReference(const ModelDescription& md) {
  return md.modelExchange ? md.variables.size() - 2 * md.continuousStates.size()
                          : md.variables.size();
}

}  // namespace ff::fmi
