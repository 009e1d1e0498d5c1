#include "model_description.hpp"

#include <stdexcept>
#include <string>

#include "xml_file.hpp"

namespace ff::fuzz {
namespace {

struct Parser {
  ModelDescription md;
  std::map<std::string, int> enumItems;  // SimpleType name -> number of Items
  std::string simpleType;                // inside <SimpleType name=...>
  ScalarVariable* current = nullptr;     // inside <ScalarVariable>
  std::vector<std::string> typeOfVar;    // declaredType of each variable's Enumeration

  static const char* attr(const char** atts, const char* name) {
    return xml::attribute(atts, name);
  }

  void start(const char* el, const char** atts) {
    const std::string e = el;
    if (e == "fmiModelDescription") {
      if (const char* g = attr(atts, "guid")) md.guid = g;
    } else if (e == "CoSimulation" || e == "ModelExchange") {  // ModelExchange: the ME plant
      if (const char* m = attr(atts, "modelIdentifier")) md.modelIdentifier = m;
    } else if (e == "SimpleType") {
      simpleType = attr(atts, "name") ? attr(atts, "name") : "";
    } else if (e == "Item" && !simpleType.empty()) {
      ++enumItems[simpleType];
    } else if (e == "ScalarVariable") {
      md.variables.emplace_back();
      typeOfVar.emplace_back();
      current = &md.variables.back();
      current->name = attr(atts, "name") ? attr(atts, "name") : "";
      current->vr = static_cast<unsigned>(std::stoul(attr(atts, "valueReference")));
      if (const char* c = attr(atts, "causality")) current->causality = c;
      if (const char* v = attr(atts, "variability")) current->variability = v;
      if (const char* i = attr(atts, "initial")) current->initial = i;
    } else if (current && (e == "Real" || e == "Integer" || e == "Boolean" || e == "Enumeration" ||
                           e == "String")) {
      current->type = e == "Real"      ? VarType::Real
                      : e == "Integer" ? VarType::Integer
                      : e == "Boolean" ? VarType::Boolean
                      : e == "String"  ? VarType::String
                                       : VarType::Enumeration;
      if (const char* s = attr(atts, "start")) {
        current->hasStart = true;
        const std::string v = s;
        current->start = v == "true" ? 1.0 : v == "false" ? 0.0 : std::stod(v);
      }
      if (const char* d = attr(atts, "declaredType")) typeOfVar.back() = d;
    }
  }

  void end(const char* el) {
    const std::string e = el;
    if (e == "SimpleType") simpleType.clear();
    if (e == "ScalarVariable") current = nullptr;
  }

  // FMI 2.0 section 2.2.7, the default of `initial` by causality and variability.
  static std::string defaultInitial(const ScalarVariable& v) {
    if (v.causality == "input" || v.causality == "independent") return "";
    if (v.causality == "parameter") return "exact";
    if (v.causality == "calculatedParameter") return "calculated";
    return v.variability == "constant" ? "exact" : "calculated";
  }

  void finish() {
    for (std::size_t i = 0; i < md.variables.size(); ++i) {
      ScalarVariable& v = md.variables[i];
      if (v.initial.empty()) v.initial = defaultInitial(v);
      if (v.type == VarType::Enumeration) v.enumItems = enumItems[typeOfVar[i]];
    }
  }
};

}  // namespace

ModelDescription readModelDescription(const std::string& dir) {
  const std::string path = dir + "/modelDescription.xml";
  std::string xml;
  if (!xml::readFile(path, xml)) throw std::runtime_error(path + ": cannot be read");

  Parser p;
  std::string err;
  unsigned long line = 0;
  if (!xml::parse(xml, p, err, line))
    throw std::runtime_error(path + ":" + std::to_string(line) + ": " + err);
  if (p.md.guid.empty() || p.md.modelIdentifier.empty())
    throw std::runtime_error(path + ": no guid or no modelIdentifier");
  p.finish();
  return p.md;
}

}  // namespace ff::fuzz
