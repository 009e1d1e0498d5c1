#include "table.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <sstream>

#include "units.hpp"

namespace ff::fmi {

const Variable& ModelDescription::find(const std::string& name) const {
  for (const auto& v : variables)
    if (v.name == name) return v;
  throw std::out_of_range("model '" + modelName + "' has no variable '" + name + "'");
}

const char* toString(Causality c) {
  switch (c) {
    case Causality::Parameter:
      return "parameter";
    case Causality::CalculatedParameter:
      return "calculatedParameter";
    case Causality::Input:
      return "input";
    case Causality::Output:
      return "output";
    case Causality::Local:
      return "local";
    case Causality::Independent:
      return "independent";
  }
  return "?";
}
const char* toString(Variability v) {
  switch (v) {
    case Variability::Constant:
      return "constant";
    case Variability::Fixed:
      return "fixed";
    case Variability::Tunable:
      return "tunable";
    case Variability::Discrete:
      return "discrete";
    case Variability::Continuous:
      return "continuous";
  }
  return "?";
}
const char* toString(Initial i) {
  switch (i) {
    case Initial::Default:
      return "";
    case Initial::Exact:
      return "exact";
    case Initial::Approx:
      return "approx";
    case Initial::Calculated:
      return "calculated";
  }
  return "?";
}
const char* toString(Type t) {
  switch (t) {
    case Type::Real:
      return "Real";
    case Type::Integer:
      return "Integer";
    case Type::Boolean:
      return "Boolean";
    case Type::Enumeration:
      return "Enumeration";
  }
  return "?";
}

const char* categoryName(Category c) {
  static const char* const names[] = {"logEvents", "logStatusWarning", "logStatusDiscard",
                                      "logStatusError", "logStatusFatal"};
  return names[static_cast<int>(c)];
}

const char* categoryDescription(Category c) {
  static const char* const text[] = {
      "Information from the model and the layer (initialization, steps)",
      "Messages of calls that return fmi2Warning", "Messages of calls that return fmi2Discard",
      "Messages of calls that return fmi2Error", "Messages of calls that return fmi2Fatal"};
  return text[static_cast<int>(c)];
}

Initial effectiveInitial(const Variable& v) {
  if (v.causality == Causality::Input || v.causality == Causality::Independent)
    return Initial::Default;
  if (v.initial != Initial::Default) return v.initial;
  if (v.variability == Variability::Constant || v.causality == Causality::Parameter)
    return Initial::Exact;
  return Initial::Calculated;  // calculatedParameter, output, local (FMI 2.0 table 2.2.7)
}

bool requiresStart(const Variable& v) {
  const Initial i = effectiveInitial(v);
  return v.causality == Causality::Input || i == Initial::Exact || i == Initial::Approx;
}

namespace {

using V = Variability;
using I = Initial;

// FMI 2.0 section 2.2.7: the causality/variability pairs that exist, and for each the values
// `initial` may take (Default meaning "attribute absent").
bool combinationAllowed(Causality c, Variability v) {
  switch (c) {
    case Causality::Parameter:
    case Causality::CalculatedParameter:
      return v == V::Fixed || v == V::Tunable;
    case Causality::Input:
      return v == V::Discrete || v == V::Continuous;
    case Causality::Output:
      return v == V::Constant || v == V::Discrete || v == V::Continuous;
    case Causality::Local:
      return true;
    case Causality::Independent:
      return v == V::Continuous;
  }
  return false;
}

std::vector<Initial> allowedInitials(Causality c, Variability v) {
  if (c == Causality::Input || c == Causality::Independent) return {I::Default};
  if (v == V::Constant) return {I::Default, I::Exact};
  if (c == Causality::Parameter) return {I::Default, I::Exact};
  if (c == Causality::CalculatedParameter) return {I::Default, I::Calculated, I::Approx};
  if (c == Causality::Output) return {I::Default, I::Calculated, I::Exact};
  if (v == V::Fixed || v == V::Tunable) return {I::Default, I::Calculated, I::Approx};
  return {I::Default, I::Calculated, I::Exact, I::Approx};
}

// Structured names (FMI 2.0 section 2.2.9): identifiers joined by '.', each optionally
// followed by [n] subscripts with n >= 1.
bool validStructuredName(const std::string& s) {
  // FMI 2.0 section 2.2.9: der(name) names the derivative of a state (Model Exchange).
  if (s.size() > 5 && s.compare(0, 4, "der(") == 0 && s.back() == ')')
    return validStructuredName(s.substr(4, s.size() - 5));
  std::size_t k = 0;
  while (true) {
    if (k >= s.size() || !(std::isalpha(static_cast<unsigned char>(s[k])) || s[k] == '_'))
      return false;
    while (k < s.size() && (std::isalnum(static_cast<unsigned char>(s[k])) || s[k] == '_')) ++k;
    while (k < s.size() && s[k] == '[') {
      const std::size_t close = s.find(']', k);
      if (close == std::string::npos || close == k + 1 || s[k + 1] == '0') return false;
      for (std::size_t j = k + 1; j < close; ++j)
        if (!std::isdigit(static_cast<unsigned char>(s[j]))) return false;
      k = close + 1;
    }
    if (k == s.size()) return true;
    if (s[k] != '.') return false;
    ++k;
  }
}

bool validIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
  });
}

std::size_t storageSize(Type t) { return t == Type::Real ? sizeof(double) : sizeof(int); }

const EnumType* findEnum(const ModelDescription& md, const std::string& name) {
  for (const auto& e : md.enumTypes)
    if (e.name == name) return &e;
  return nullptr;
}

void checkStart(const ModelDescription& md, const Variable& v, const std::string& where) {
  if (v.hasStart != requiresStart(v))
    throw Error(where + std::string(v.hasStart ? " has" : " lacks") +
                " a start value, which FMI 2.0 " + (v.hasStart ? "forbids" : "requires") +
                " for causality " + toString(v.causality) + ", initial " +
                toString(effectiveInitial(v)));
  if (!v.hasStart) return;
  if (!std::isfinite(v.start)) throw Error(where + ": start value is not finite");
  if (v.type != Type::Real && v.start != std::floor(v.start))
    throw Error(where + ": start value of a " + toString(v.type) + " must be integral");
  if (v.type == Type::Boolean && v.start != 0.0 && v.start != 1.0)
    throw Error(where + ": Boolean start must be 0 or 1");
  if (v.type == Type::Enumeration) {
    const EnumType* e = findEnum(md, v.enumType);
    if (v.start < 1 || v.start > static_cast<double>(e->items.size()))
      throw Error(where + ": start " + std::to_string(static_cast<int>(v.start)) +
                  " is not an item of enumeration '" + v.enumType + "'");
  }
}

void checkUnits(const Variable& v, const std::string& where) {
  if (v.type != Type::Real) {
    if (!v.unit.empty() || !v.displayUnit.empty())
      throw Error(where + ": only Real variables carry a unit");
    return;
  }
  if (!v.unit.empty()) {
    try {
      parseUnit(v.unit);
    } catch (const std::invalid_argument& e) {
      throw Error(where + ": " + e.what());
    }
  }
  if (v.displayUnit.empty()) return;
  for (const auto& d : knownDisplayUnits(v.unit))
    if (d.name == v.displayUnit) return;
  throw Error(where + ": display unit '" + v.displayUnit + "' is not defined for unit '" + v.unit +
              "'");
}

void checkVariable(const ModelDescription& md, const Variable& v, std::size_t index) {
  const std::string where = "model '" + md.modelName + "', variable '" + v.name + "'";
  if (!validStructuredName(v.name)) throw Error(where + ": not a valid structured name");
  if (v.valueReference != index)
    throw Error(where + ": value reference " + std::to_string(v.valueReference) +
                " is not its index " + std::to_string(index));
  if (!combinationAllowed(v.causality, v.variability))
    throw Error(where + ": causality " + toString(v.causality) + " with variability " +
                toString(v.variability) + " does not exist in FMI 2.0");
  if (v.type != Type::Real && v.variability == Variability::Continuous)
    throw Error(where + ": a " + toString(v.type) +
                " cannot be continuous in FMI 2.0 (use discrete)");
  if (v.causality == Causality::Independent && v.type != Type::Real)
    throw Error(where + ": the independent variable must be a Real");
  const auto allowed = allowedInitials(v.causality, v.variability);
  if (std::find(allowed.begin(), allowed.end(), v.initial) == allowed.end())
    throw Error(where + ": initial '" + toString(v.initial) + "' is not allowed for causality " +
                toString(v.causality) + ", variability " + toString(v.variability));
  if (v.offset % storageSize(v.type) != 0 || v.offset + storageSize(v.type) > md.stateSize)
    throw Error(where + ": offset " + std::to_string(v.offset) + " outside the State (" +
                std::to_string(md.stateSize) + " bytes) or misaligned");
  if (v.type == Type::Enumeration && !findEnum(md, v.enumType))
    throw Error(where + ": unknown enumeration type '" + v.enumType + "'");
  if (v.type != Type::Enumeration && !v.enumType.empty())
    throw Error(where + ": only an Enumeration has an enumeration type");
  checkStart(md, v, where);
  checkUnits(v, where);
}

void checkFeedthrough(const ModelDescription& md) {
  for (const auto& f : md.feedthrough) {
    const std::string where = "model '" + md.modelName + "', feedthrough of '" + f.output + "'";
    const auto outs = resolveName(md, f.output);
    if (outs.empty()) throw Error(where + ": no such variable");
    for (unsigned vr : outs)
      if (md.variables[vr].causality != Causality::Output)
        throw Error(where + ": '" + md.variables[vr].name + "' is not an output");
    for (const auto& in : f.inputs) {
      const auto ins = resolveName(md, in);
      if (ins.empty()) throw Error(where + ": no such input '" + in + "'");
      for (unsigned vr : ins)
        if (md.variables[vr].causality != Causality::Input)
          throw Error(where + ": '" + md.variables[vr].name + "' is not an input");
    }
  }
}

}  // namespace

std::uint64_t fnv1a(const std::string& s, std::uint64_t hash) {
  for (unsigned char ch : s) {
    hash ^= ch;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

void validateDescription(const ModelDescription& md) {
  if (!validIdentifier(md.modelName))
    throw Error("model name '" + md.modelName + "' is not a C identifier (it names the binary)");
  if (md.stateSize == 0) throw Error("model '" + md.modelName + "': stateSize is 0");
  std::set<std::string> names;
  for (const auto& e : md.enumTypes) {
    if (e.items.empty() || !names.insert("type:" + e.name).second)
      throw Error("model '" + md.modelName + "': enumeration type '" + e.name +
                  "' is empty or declared twice");
  }
  names.clear();
  for (std::size_t i = 0; i < md.variables.size(); ++i) {
    const Variable& v = md.variables[i];
    if (!names.insert(v.name).second)
      throw Error("model '" + md.modelName + "': variable '" + v.name + "' declared twice");
    checkVariable(md, v, i);
  }
  checkFeedthrough(md);
  const auto& de = md.defaultExperiment;
  if (!(de.stopTime > de.startTime) || !(de.stepSize > 0) || !(de.tolerance >= 0))
    throw Error("model '" + md.modelName +
                "': DefaultExperiment needs stopTime > startTime, "
                "stepSize > 0 and tolerance >= 0");
}

std::vector<unsigned> resolveName(const ModelDescription& md, const std::string& name) {
  std::vector<unsigned> out;
  for (const auto& v : md.variables) {
    if (v.name == name) return {v.valueReference};
    // name[k] with a numeric k only, so that "q" does not match "q0[1]" or "q[1].x"
    if (v.name.size() > name.size() + 2 && v.name.compare(0, name.size(), name) == 0 &&
        v.name[name.size()] == '[' && v.name.back() == ']' &&
        v.name.find_first_not_of("0123456789", name.size() + 1) == v.name.size() - 1)
      out.push_back(v.valueReference);
  }
  return out;
}

std::vector<std::vector<unsigned>> outputDependencies(const ModelDescription& md) {
  std::vector<std::vector<unsigned>> deps(md.variables.size());
  for (const auto& f : md.feedthrough) {
    std::vector<unsigned> ins;
    for (const auto& in : f.inputs) {
      const auto r = resolveName(md, in);
      ins.insert(ins.end(), r.begin(), r.end());
    }
    for (unsigned out : resolveName(md, f.output))
      deps[out].insert(deps[out].end(), ins.begin(), ins.end());
  }
  for (auto& d : deps) {
    std::sort(d.begin(), d.end());
    d.erase(std::unique(d.begin(), d.end()), d.end());
  }
  return deps;
}

std::string canonicalForm(const ModelDescription& md) {
  std::ostringstream o;
  char num[64];
  auto exact = [&num](double x) {  // %a: the exact binary value, locale-independent
    std::snprintf(num, sizeof num, "%a", x);
    return std::string(num);
  };
  o << "FreeFloat FMI table 1\n"
    << md.modelName << '\n'
    << md.version << '\n'
    << md.description << '\n'
    << md.stateSize << '\n';
  for (const auto& e : md.enumTypes) {
    o << "enum " << e.name << '|' << e.description;
    for (const auto& it : e.items) o << '|' << it.name << '=' << it.description;
    o << '\n';
  }
  for (const auto& v : md.variables)
    o << v.valueReference << '|' << v.name << '|' << toString(v.type) << '|'
      << toString(v.causality) << '|' << toString(v.variability) << '|' << toString(v.initial)
      << '|' << v.unit << '|' << v.displayUnit << '|' << v.description << '|'
      << (v.hasStart ? exact(v.start) : "-") << '|' << v.enumType << '|' << v.offset << '\n';
  for (const auto& f : md.feedthrough) {
    o << "ft " << f.output;
    for (const auto& in : f.inputs) o << '|' << in;
    o << '\n';
  }
  const auto& de = md.defaultExperiment;
  o << exact(de.startTime) << '|' << exact(de.stopTime) << '|' << exact(de.stepSize) << '|'
    << exact(de.tolerance) << '\n';
  return o.str();
}

std::string computeGuid(const ModelDescription& md) { return guidOfText(canonicalForm(md)); }

std::string guidOfText(const std::string& text) {
  const std::uint64_t a = fnv1a(text, 0xcbf29ce484222325ULL);  // the standard offset basis
  const std::uint64_t b = fnv1a(text, a ^ 0x9e3779b97f4a7c15ULL);
  char buf[48];
  std::snprintf(buf, sizeof buf, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xffff), static_cast<unsigned>(a & 0xffff),
                static_cast<unsigned>(b >> 48),
                static_cast<unsigned long long>(b & 0xffffffffffffULL));
  return buf;
}

}  // namespace ff::fmi
