#include "fmi3_view.hpp"

#include <cstddef>

namespace ff::fmi {

const char* toString(Type3 t) {
  switch (t) {
    case Type3::Float64:
      return "Float64";
    case Type3::Int32:
      return "Int32";
    case Type3::UInt64:
      return "UInt64";
    case Type3::Boolean:
      return "Boolean";
    case Type3::Enumeration:
      return "Enumeration";
  }
  return "?";
}

void View3::unknown(unsigned vr, const ModelDescription& md) const {
  throw Error("value reference " + std::to_string(vr) + " does not exist (model '" + md.modelName +
              "' has " + std::to_string(variables.size()) + " FMI 3.0 variables)");
}

namespace {

/// The array name of an element name[1], "" for any other name.
std::string firstElementBase(const std::string& name) {
  const std::string tail = "[1]";
  if (name.size() <= tail.size() || name.compare(name.size() - tail.size(), tail.size(), tail))
    return "";
  return name.substr(0, name.size() - tail.size());
}

bool sameKind(const Variable& a, const Variable& b) {
  return a.type == b.type && a.causality == b.causality && a.variability == b.variability &&
         a.initial == b.initial && a.jointSized == b.jointSized && a.hasStart == b.hasStart;
}

Type3 type3(const ModelDescription& md, const Variable& v) {
  switch (v.type) {
    case Type::Real:
      return Type3::Float64;
    case Type::Boolean:
      return Type3::Boolean;
    case Type::Enumeration:
      return Type3::Enumeration;
    case Type::Integer:
      break;
  }
  if (md.joints > 0 && v.name == kJointsVariable) {
    if (v.variability != Variability::Constant)
      throw Error("model '" + md.modelName + "': '" + v.name + "' must be a constant");
    return Type3::UInt64;
  }
  return Type3::Int32;
}

/// Elements i .. of the array that starts at scalar i (1 for a scalar).
std::size_t elements(const ModelDescription& md, std::size_t i) {
  // A continuous state and its derivative stay scalars: each derivative names its one state.
  if (md.variables[i].continuousState || md.variables[i].derivativeOf) return 1;
  const std::string base = firstElementBase(md.variables[i].name);
  if (base.empty()) return 1;
  std::size_t n = 1;
  while (i + n < md.variables.size()) {
    const Variable& e = md.variables[i + n];
    if (e.name != base + "[" + std::to_string(n + 1) + "]" || !sameKind(e, md.variables[i])) break;
    ++n;
  }
  return n;
}

bool oneUnit(const ModelDescription& md, std::size_t i, std::size_t n) {
  for (std::size_t k = 1; k < n; ++k)
    if (md.variables[i + k].unit != md.variables[i].unit ||
        md.variables[i + k].displayUnit != md.variables[i].displayUnit)
      return false;
  return true;
}

}  // namespace

View3 makeView3(const ModelDescription& md) {
  View3 view;
  const std::size_t nScalars = md.variables.size();
  view.byReference.assign(nScalars + 1, -1);
  auto add = [&view](Variable3 v) {
    view.byReference[v.valueReference] = static_cast<int>(view.variables.size());
    view.variables.push_back(std::move(v));
  };
  for (std::size_t i = 0; i < nScalars;) {
    const Variable& v = md.variables[i];
    const std::size_t n = elements(md, i);
    const bool whole = n > 1 || v.jointSized;
    if (whole && oneUnit(md, i, n)) {
      Variable3 a{firstElementBase(v.name),
                  v.valueReference,
                  type3(md, v),
                  v.valueReference,
                  static_cast<unsigned>(n),
                  true,
                  v.jointSized,
                  false};
      add(std::move(a));
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        const Variable& e = md.variables[i + k];
        add({e.name, e.valueReference, type3(md, e), e.valueReference, 1, false, false, false});
      }
    }
    i += n;
  }
  view.timeReference = static_cast<unsigned>(nScalars);
  add({"time", view.timeReference, Type3::Float64, 0, 1, false, false, true});
  if (md.joints > 0) {
    for (std::size_t k = 0; k < view.variables.size(); ++k)
      if (view.variables[k].type == Type3::UInt64) view.jointsIndex = static_cast<int>(k);
    if (view.jointsIndex < 0)
      throw Error("model '" + md.modelName + "' has a robot but no '" +
                  std::string(kJointsVariable) + "'");
  }
  return view;
}

}  // namespace ff::fmi
