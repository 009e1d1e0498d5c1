// modelDescription.xml of FMI 2.0 (co-simulation; the plant's Model Exchange form for a table
// of withContinuousStates, DESIGN §19), element order of the schema fmi2ModelDescription.xsd:
// CoSimulation or ModelExchange, UnitDefinitions, TypeDefinitions, LogCategories,
// DefaultExperiment, ModelVariables, ModelStructure.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "generator.hpp"
#include "table.hpp"
#include "units.hpp"

namespace ff::fmi {

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

std::string formatReal(double x) {
  char buf[64];
  // Shortest text that reads back exactly; locale-independent.
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string xmlAttribute(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + xmlEscape(value) + "\"";
}

namespace {

const auto attr = xmlAttribute;

// The end of the interface element: with <SourceFiles> (FMI 2.0, 4.3.1: the files of sources/
// to compile; a CMakeLists.txt there builds them) when there are any.
void closeInterface(std::ostream& o, const char* element,
                    const std::vector<std::string>& sourceFiles) {
  if (sourceFiles.empty()) {
    o << "/>\n";
    return;
  }
  o << ">\n    <SourceFiles>\n";
  for (const auto& f : sourceFiles) o << "      <File" << attr("name", f) << "/>\n";
  o << "    </SourceFiles>\n  </" << element << ">\n";
}

// The Model Exchange form (DESIGN §19): the same capabilities; the importer integrates, and
// fmi2CompletedIntegratorStep is needed (the model projects its states there).
void writeModelExchange(std::ostream& o, const ModelDescription& md,
                        const std::vector<std::string>& sourceFiles) {
  o << "  <ModelExchange" << attr("modelIdentifier", md.modelName)
    << "\n    needsExecutionTool=\"false\"\n    completedIntegratorStepNotNeeded=\"false\""
       "\n    canBeInstantiatedOnlyOncePerProcess=\"false\""
       "\n    canNotUseMemoryManagementFunctions=\"true\"\n    canGetAndSetFMUstate=\"true\""
       "\n    canSerializeFMUstate=\"true\"\n    providesDirectionalDerivative=\"false\"";
  closeInterface(o, "ModelExchange", sourceFiles);
}

void writeCoSimulation(std::ostream& o, const ModelDescription& md,
                       const std::vector<std::string>& sourceFiles) {
  // Capabilities, honestly: any step size, FMU state get/set/serialize, no input
  // interpolation, no output or directional derivatives, synchronous steps only, no use of
  // the importer's memory callbacks (the layer uses new/delete).
  if (md.modelExchange) {
    writeModelExchange(o, md, sourceFiles);
    return;
  }
  o << "  <CoSimulation" << attr("modelIdentifier", md.modelName)
    << "\n    needsExecutionTool=\"false\"\n    canHandleVariableCommunicationStepSize=\"true\""
       "\n    canInterpolateInputs=\"false\"\n    maxOutputDerivativeOrder=\"0\""
       "\n    canRunAsynchronuously=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\""
       "\n    canNotUseMemoryManagementFunctions=\"true\"\n    canGetAndSetFMUstate=\"true\""
       "\n    canSerializeFMUstate=\"true\"\n    providesDirectionalDerivative=\"false\"";
  closeInterface(o, "CoSimulation", sourceFiles);
}

void writeTypes(std::ostream& o, const ModelDescription& md) {
  if (md.enumTypes.empty()) return;
  o << "  <TypeDefinitions>\n";
  for (const auto& t : md.enumTypes) {
    o << "    <SimpleType" << attr("name", t.name);
    if (!t.description.empty()) o << attr("description", t.description);
    o << ">\n      <Enumeration>\n";
    for (std::size_t k = 0; k < t.items.size(); ++k) {
      o << "        <Item" << attr("name", t.items[k].name) << attr("value", std::to_string(k + 1));
      if (!t.items[k].description.empty()) o << attr("description", t.items[k].description);
      o << "/>\n";
    }
    o << "      </Enumeration>\n    </SimpleType>\n";
  }
  o << "  </TypeDefinitions>\n";
}

void writeVariable(std::ostream& o, const Variable& v) {
  o << "    <!-- " << v.valueReference + 1 << " -->\n    <ScalarVariable" << attr("name", v.name)
    << attr("valueReference", std::to_string(v.valueReference));
  if (!v.description.empty()) o << attr("description", v.description);
  o << attr("causality", toString(v.causality)) << attr("variability", toString(v.variability));
  if (v.initial != Initial::Default) o << attr("initial", toString(v.initial));
  o << ">\n      <" << (v.type == Type::Enumeration ? "Enumeration" : toString(v.type));
  if (v.type == Type::Enumeration) o << attr("declaredType", v.enumType);
  if (v.derivativeOf) o << attr("derivative", std::to_string(v.derivativeOf));
  if (!v.unit.empty()) o << attr("unit", v.unit);
  if (!v.displayUnit.empty()) o << attr("displayUnit", v.displayUnit);
  if (v.hasStart) {
    if (v.type == Type::Real)
      o << attr("start", formatReal(v.start));
    else if (v.type == Type::Boolean)
      o << attr("start", v.start != 0 ? "true" : "false");
    else
      o << attr("start", std::to_string(static_cast<long long>(v.start)));
  }
  o << "/>\n    </ScalarVariable>\n";
}

std::string indexList(const std::vector<unsigned>& vrs) {
  std::string s;
  for (unsigned vr : vrs) s += (s.empty() ? "" : " ") + std::to_string(vr + 1);
  return s;
}

// FMI 2.0 section 2.2.8. Outputs: the inputs they depend on directly (declared feedthrough;
// dependencies="" for none). InitialUnknowns (outputs with initial calculated/approx and
// calculated parameters): those inputs plus every known that is not an input (parameters
// and other variables with initial exact), since initial outputs come from parameters.
void writeStructure(std::ostream& o, const ModelDescription& md) {
  const auto deps = outputDependencies(md);
  std::vector<unsigned> exactKnowns;
  for (const auto& v : md.variables)
    if (v.causality != Causality::Input && v.variability != Variability::Constant &&
        effectiveInitial(v) == Initial::Exact)
      exactKnowns.push_back(v.valueReference);
  o << "  <ModelStructure>\n";
  bool any = false;
  for (const auto& v : md.variables) {
    if (v.causality != Causality::Output) continue;
    if (!any) o << "    <Outputs>\n";
    any = true;
    o << "      <Unknown" << attr("index", std::to_string(v.valueReference + 1))
      << attr("dependencies", indexList(deps[v.valueReference])) << "/>\n";
  }
  if (any) o << "    </Outputs>\n";
  any = false;
  for (const auto& v : md.variables) {  // Model Exchange: depends on every state and input
    if (!v.derivativeOf) continue;
    if (!any) o << "    <Derivatives>\n";
    any = true;
    o << "      <Unknown" << attr("index", std::to_string(v.valueReference + 1)) << "/>\n";
  }
  if (any) o << "    </Derivatives>\n";
  any = false;
  for (const auto& v : md.variables) {
    const Initial i = effectiveInitial(v);
    const bool unknown =
        (v.causality == Causality::Output && (i == Initial::Calculated || i == Initial::Approx)) ||
        v.causality == Causality::CalculatedParameter;
    const bool continuous = v.continuousState || v.derivativeOf;
    if (!unknown && !continuous) continue;
    if (!any) o << "    <InitialUnknowns>\n";
    any = true;
    if (continuous) {  // from every parameter and input
      o << "      <Unknown" << attr("index", std::to_string(v.valueReference + 1)) << "/>\n";
      continue;
    }
    std::vector<unsigned> d = deps[v.valueReference];
    d.insert(d.end(), exactKnowns.begin(), exactKnowns.end());
    std::sort(d.begin(), d.end());
    o << "      <Unknown" << attr("index", std::to_string(v.valueReference + 1))
      << attr("dependencies", indexList(d)) << "/>\n";
  }
  if (any) o << "    </InitialUnknowns>\n";
  o << "  </ModelStructure>\n";
}

}  // namespace

void writeUnits(std::ostream& o, const ModelDescription& md) {
  std::map<std::string, std::set<std::string>> units;  // unit -> display units used with it
  for (const auto& v : md.variables) {
    if (v.unit.empty()) continue;
    units[v.unit];
    if (!v.displayUnit.empty()) units[v.unit].insert(v.displayUnit);
  }
  if (units.empty()) return;
  o << "  <UnitDefinitions>\n";
  for (const auto& [unit, displays] : units) {
    const BaseUnitExponents e = parseUnit(unit);
    o << "    <Unit" << xmlAttribute("name", unit) << ">\n      <BaseUnit";
    for (std::size_t b = 0; b < e.e.size(); ++b)
      if (e.e[b] != 0) o << xmlAttribute(baseUnitNames()[b], std::to_string(e.e[b]));
    o << "/>\n";
    for (const auto& d : knownDisplayUnits(unit))
      o << "      <DisplayUnit" << xmlAttribute("name", d.name)
        << xmlAttribute("factor", formatReal(d.factor))
        << xmlAttribute("offset", formatReal(d.offset)) << "/>\n";
    o << "    </Unit>\n";
  }
  o << "  </UnitDefinitions>\n";
}

void writeLogCategories(std::ostream& o, const char* fmi) {
  o << "  <LogCategories>\n";
  for (int k = 0; k < static_cast<int>(Category::Count); ++k) {
    std::string text = categoryDescription(static_cast<Category>(k));
    if (const auto at = text.find("fmi2"); at != std::string::npos) text.replace(at, 4, fmi);
    o << "    <Category" << xmlAttribute("name", categoryName(static_cast<Category>(k)))
      << xmlAttribute("description", text) << "/>\n";
  }
  o << "    <Category name=\"logAll\" description=\"Switches every category\"/>\n";
  o << "  </LogCategories>\n";
}

void writeDefaultExperiment(std::ostream& o, const ModelDescription& md) {
  const auto& de = md.defaultExperiment;
  o << "  <DefaultExperiment" << xmlAttribute("startTime", formatReal(de.startTime))
    << xmlAttribute("stopTime", formatReal(de.stopTime))
    << xmlAttribute("stepSize", formatReal(de.stepSize));
  if (de.tolerance > 0) o << xmlAttribute("tolerance", formatReal(de.tolerance));
  o << "/>\n";
}

void writeRootStart(std::ostream& o, const ModelDescription& md, const char* fmiVersion,
                    const char* tokenName) {
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Generated by FreeFloat from the model's variable table; do not edit. -->\n"
    << "<fmiModelDescription\n  fmiVersion=\"" << fmiVersion << "\"\n "
    << xmlAttribute("modelName", md.modelName) << "\n " << xmlAttribute(tokenName, computeGuid(md));
  if (!md.description.empty()) o << "\n " << xmlAttribute("description", md.description);
  o << "\n " << xmlAttribute("version", md.version)
    << "\n  generationTool=\"FreeFloat\"\n  variableNamingConvention=\"structured\"";
}

std::string modelDescriptionXml(const ModelDescription& md,
                                const std::vector<std::string>& sourceFiles) {
  validateDescription(md);
  std::ostringstream o;
  writeRootStart(o, md, "2.0", "guid");
  o << "\n  numberOfEventIndicators=\"0\">\n";
  writeCoSimulation(o, md, sourceFiles);
  writeUnits(o, md);
  writeTypes(o, md);
  writeLogCategories(o, "fmi2");
  writeDefaultExperiment(o, md);
  o << "  <ModelVariables>\n";
  for (const auto& v : md.variables) writeVariable(o, v);
  o << "  </ModelVariables>\n";
  writeStructure(o, md);
  o << "</fmiModelDescription>\n";
  return o.str();
}

}  // namespace ff::fmi
