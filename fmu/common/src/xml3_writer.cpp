// modelDescription.xml of FMI 3.0 (co-simulation only, DESIGN §19), in the element order of
// fmi3ModelDescription.xsd: CoSimulation, UnitDefinitions, TypeDefinitions, LogCategories,
// DefaultExperiment, ModelVariables, ModelStructure. The variables are the table's through its
// FMI 3.0 view (fmi3_view.hpp).
#include <algorithm>
#include <set>
#include <sstream>

#include "fmi3_view.hpp"
#include "generator.hpp"
#include "me_table.hpp"
#include "table.hpp"

namespace ff::fmi {
namespace {

const auto attr = xmlAttribute;

void writeCoSimulation(std::ostream& o, const ModelDescription& md) {
  // The capabilities of the FMI 2.0 form, in FMI 3.0's words: no event mode, no early return,
  // no intermediate update, no derivatives (the layer has none of them).
  o << "  <CoSimulation" << attr("modelIdentifier", md.modelName)
    << "\n    needsExecutionTool=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\""
       "\n    canGetAndSetFMUState=\"true\"\n    canSerializeFMUState=\"true\""
       "\n    providesDirectionalDerivatives=\"false\"\n    providesAdjointDerivatives=\"false\""
       "\n    providesPerElementDependencies=\"false\""
       "\n    canHandleVariableCommunicationStepSize=\"true\"\n    maxOutputDerivativeOrder=\"0\""
       "\n    providesIntermediateUpdate=\"false\"\n    mightReturnEarlyFromDoStep=\"false\""
       "\n    canReturnEarlyAfterIntermediateUpdate=\"false\"\n    hasEventMode=\"false\""
       "\n    providesEvaluateDiscreteStates=\"false\"/>\n";
}

// The plant's Model Exchange interface (DESIGN §19), in the same FMU as its co-simulation one.
void writeModelExchange(std::ostream& o, const ModelDescription& md) {
  o << "  <ModelExchange" << attr("modelIdentifier", md.modelName)
    << "\n    needsExecutionTool=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\""
       "\n    canGetAndSetFMUState=\"true\"\n    canSerializeFMUState=\"true\""
       "\n    providesDirectionalDerivatives=\"false\"\n    providesAdjointDerivatives=\"false\""
       "\n    providesPerElementDependencies=\"false\"\n    needsCompletedIntegratorStep=\"true\""
       "\n    providesEvaluateDiscreteStates=\"false\"/>\n";
}

void writeTypes(std::ostream& o, const ModelDescription& md) {
  if (md.enumTypes.empty()) return;
  o << "  <TypeDefinitions>\n";
  for (const auto& t : md.enumTypes) {
    o << "    <EnumerationType" << attr("name", t.name);
    if (!t.description.empty()) o << attr("description", t.description);
    o << ">\n";
    for (std::size_t k = 0; k < t.items.size(); ++k) {
      o << "      <Item" << attr("name", t.items[k].name) << attr("value", std::to_string(k + 1));
      if (!t.items[k].description.empty()) o << attr("description", t.items[k].description);
      o << "/>\n";
    }
    o << "    </EnumerationType>\n";
  }
  o << "  </TypeDefinitions>\n";
}

std::string startText(const ModelDescription& md, const Variable3& v) {
  std::string s;
  for (unsigned k = 0; k < v.count; ++k) {
    const Variable& e = md.variables[v.first + k];
    if (!s.empty()) s += ' ';
    if (v.type == Type3::Float64)
      s += formatReal(e.start);
    else if (v.type == Type3::Boolean)
      s += e.start != 0 ? "true" : "false";
    else
      s += std::to_string(static_cast<long long>(e.start));
  }
  return s;
}

void writeVariable(std::ostream& o, const ModelDescription& md, const View3& view,
                   const Variable3& v) {
  o << "    <" << toString(v.type) << attr("name", v.name)
    << attr("valueReference", std::to_string(v.valueReference));
  if (v.independent) {
    o << " description=\"Simulation time\" causality=\"independent\""
         " variability=\"continuous\"/>\n";
    return;
  }
  const Variable& e = md.variables[v.first];
  if (!e.description.empty()) o << attr("description", e.description);
  o << attr("causality", toString(e.causality)) << attr("variability", toString(e.variability));
  if (e.initial != Initial::Default) o << attr("initial", toString(e.initial));
  if (v.type == Type3::Enumeration) o << attr("declaredType", e.enumType);
  if (e.derivativeOf) o << attr("derivative", std::to_string(e.derivativeOf - 1));
  if (!e.unit.empty()) o << attr("unit", e.unit);
  if (!e.displayUnit.empty()) o << attr("displayUnit", e.displayUnit);
  if (e.hasStart) o << attr("start", startText(md, v));
  if (!v.array) {
    o << "/>\n";
    return;
  }
  o << ">\n      <Dimension";
  if (v.jointSized && view.jointsIndex >= 0)
    o << attr("valueReference", std::to_string(view.variables[view.jointsIndex].valueReference));
  else
    o << attr("start", std::to_string(v.count));
  o << "/>\n    </" << toString(v.type) << ">\n";
}

std::string referenceList(const std::set<unsigned>& vrs) {
  std::string s;
  for (unsigned vr : vrs) s += (s.empty() ? "" : " ") + std::to_string(vr);
  return s;
}

// As the FMI 2.0 form (xml_writer.cpp, writeStructure), with FMI 3.0 value references: an
// output depends on the inputs its elements depend on; an initial unknown also on every known
// that is not an input (parameters and other variables with initial exact).
void writeStructure(std::ostream& o, const ModelDescription& md, const View3& view) {
  const auto deps = outputDependencies(md);
  std::vector<unsigned> owner(md.variables.size());
  for (const auto& v : view.variables)
    for (unsigned k = 0; k < v.count && !v.independent; ++k) owner[v.first + k] = v.valueReference;
  std::set<unsigned> exactKnowns;
  for (const auto& v : md.variables)
    if (v.causality != Causality::Input && v.variability != Variability::Constant &&
        effectiveInitial(v) == Initial::Exact)
      exactKnowns.insert(owner[v.valueReference]);
  auto depsOf = [&](const Variable3& v) {
    std::set<unsigned> d;
    for (unsigned k = 0; k < v.count; ++k)
      for (unsigned in : deps[v.first + k]) d.insert(owner[in]);
    return d;
  };
  o << "  <ModelStructure>\n";
  for (const auto& v : view.variables)
    if (!v.independent && md.variables[v.first].causality == Causality::Output)
      o << "    <Output" << attr("valueReference", std::to_string(v.valueReference))
        << attr("dependencies", referenceList(depsOf(v))) << "/>\n";
  for (const auto& v : view.variables)
    if (!v.independent && md.variables[v.first].derivativeOf)
      o << "    <ContinuousStateDerivative"
        << attr("valueReference", std::to_string(v.valueReference)) << "/>\n";
  for (const auto& v : view.variables) {
    if (v.independent) continue;
    const Variable& e = md.variables[v.first];
    const Initial i = effectiveInitial(e);
    const bool unknown =
        (e.causality == Causality::Output && (i == Initial::Calculated || i == Initial::Approx)) ||
        e.causality == Causality::CalculatedParameter;
    if (e.continuousState || e.derivativeOf) {  // from every parameter and input
      o << "    <InitialUnknown" << attr("valueReference", std::to_string(v.valueReference))
        << "/>\n";
      continue;
    }
    if (!unknown) continue;
    std::set<unsigned> d = depsOf(v);
    d.insert(exactKnowns.begin(), exactKnowns.end());
    o << "    <InitialUnknown" << attr("valueReference", std::to_string(v.valueReference))
      << attr("dependencies", referenceList(d)) << "/>\n";
  }
  o << "  </ModelStructure>\n";
}

}  // namespace

std::string modelDescriptionXml3(const ModelDescription& table) {
  // A model with continuous states (the plant) gives both interfaces, of its Model Exchange
  // table (fmi3Functions.cpp instantiates both kinds from it).
  const ModelDescription md = table3(table);
  validateDescription(md);
  const View3 view = makeView3(md);
  std::ostringstream o;
  writeRootStart(o, md, "3.0", "instantiationToken");
  o << ">\n";
  if (md.modelExchange) writeModelExchange(o, md);
  writeCoSimulation(o, md);
  writeUnits(o, md);
  writeTypes(o, md);
  writeLogCategories(o, "fmi3");
  writeDefaultExperiment(o, md);
  o << "  <ModelVariables>\n";
  for (const auto& v : view.variables) writeVariable(o, md, view, v);
  o << "  </ModelVariables>\n";
  writeStructure(o, md, view);
  o << "</fmiModelDescription>\n";
  return o.str();
}

}  // namespace ff::fmi
