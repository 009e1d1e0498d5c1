#include "fmi3_model.hpp"

#include <map>
#include <sstream>
#include <stdexcept>

#include "xml_file.hpp"

namespace ff::fuzz3 {
namespace {

const auto attr = fuzz::xml::attribute;

struct Parser {
  Model md;
  bool inVariables = false;
  std::vector<std::vector<unsigned>> dimensionRefs;  // per variable: Dimension valueReferences
  std::vector<unsigned> fixedSize;

  void start(const std::string& e, const char** atts) {
    if (e == "fmiModelDescription") {
      if (const char* t = attr(atts, "instantiationToken")) md.token = t;
    } else if (e == "ModelExchange" || e == "CoSimulation") {
      (e == "ModelExchange" ? md.modelExchange : md.coSimulation) = true;
      if (const char* m = attr(atts, "modelIdentifier")) md.identifier = m;
    } else if (e == "ModelVariables") {
      inVariables = true;
    } else if (e == "ContinuousStateDerivative") {
      ++md.states;
    } else if (inVariables && e == "Dimension") {
      if (const char* s = attr(atts, "start")) fixedSize.back() *= std::stoul(s);
      if (const char* r = attr(atts, "valueReference"))
        dimensionRefs.back().push_back(std::stoul(r));
    } else if (inVariables) {
      Variable v;
      v.type = e;
      v.name = attr(atts, "name") ? attr(atts, "name") : "";
      v.vr = static_cast<unsigned>(std::stoul(attr(atts, "valueReference")));
      if (const char* c = attr(atts, "causality")) v.causality = c;
      if (const char* x = attr(atts, "variability")) v.variability = x;
      if (const char* i = attr(atts, "initial")) v.initial = i;
      if (const char* s = attr(atts, "start")) {
        std::istringstream in(s);
        for (std::string w; in >> w;)
          v.start.push_back(w == "true" ? 1 : w == "false" ? 0 : std::stod(w));
      }
      md.variables.push_back(v);
      dimensionRefs.emplace_back();
      fixedSize.push_back(1);
    }
  }
  void end(const std::string& e) {
    if (e == "ModelVariables") inVariables = false;
  }
  void sizes() {
    std::map<unsigned, double> constants;
    for (const auto& v : md.variables)
      if (!v.start.empty()) constants[v.vr] = v.start[0];
    for (std::size_t k = 0; k < md.variables.size(); ++k) {
      unsigned n = fixedSize[k];
      for (unsigned r : dimensionRefs[k]) n *= static_cast<unsigned>(constants.at(r));
      md.variables[k].size = n;
    }
  }
};

}  // namespace

Model readModel(const std::string& dir) {
  const std::string path = dir + "/modelDescription.xml";
  std::string text;
  if (!fuzz::xml::readFile(path, text)) throw std::runtime_error("cannot read " + path);
  Parser p;
  std::string error;
  unsigned long line = 0;
  if (!fuzz::xml::parse(text, p, error, line)) throw std::runtime_error(path + ": " + error);
  p.sizes();
  return p.md;
}

}  // namespace ff::fuzz3
