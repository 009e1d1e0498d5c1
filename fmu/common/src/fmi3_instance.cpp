#include "fmi3_instance.hpp"

#include <algorithm>
#include <limits>

#include "table.hpp"

namespace ff::fmi {

Instance3::Instance3(std::string name, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                     bool loggingOn, ModelDescription md, std::string guid)
    : core(std::move(name), std::make_unique<Fmi3Log>(env, log), loggingOn, std::move(md),
           std::move(guid)),
      view_(makeView3(core.description())) {}

const Instance3::Plan& Instance3::plan(bool get, const fmi3ValueReference vr[], std::size_t nvr,
                                       Type3 type, std::size_t n) {
  Plan& p = get ? getPlan_ : setPlan_;
  if (p.type == type && p.values == n && p.vrs.size() == nvr &&
      std::equal(vr, vr + nvr, p.vrs.begin()))
    return p;
  p.vrs.clear();  // rebuilt below; left empty (and matching nothing) if the list is refused
  p.values = 0;
  p.scalars.clear();
  p.counts.clear();
  p.hasTime = false;
  std::size_t values = 0;
  for (std::size_t i = 0; i < nvr; ++i) {
    const Variable3& v = view_.at(vr[i], core.description());
    if (v.type != type)
      throw Error("variable '" + v.name + "' (vr " + std::to_string(vr[i]) + ") is a " +
                  toString(v.type) + ", not accessible with " + core.function());
    values += v.count;
    p.counts.push_back(v.independent ? -1 : static_cast<int>(v.count));
    p.hasTime = p.hasTime || v.independent;
    if (v.independent) continue;
    for (unsigned k = 0; k < v.count; ++k) p.scalars.push_back(v.first + k);
  }
  if (values != n)
    throw Error("nValues is " + std::to_string(n) + ", the " + std::to_string(nvr) +
                " variables hold " + std::to_string(values) + " values");
  p.vrs.assign(vr, vr + nvr);
  p.type = type;
  p.values = n;
  return p;
}

void Instance3::getFloat64(const fmi3ValueReference vr[], std::size_t nvr, fmi3Float64 v[],
                           std::size_t n) {
  const Plan& p = plan(true, vr, nvr, Type3::Float64, n);
  if (!p.hasTime) {
    core.getReal(p.scalars.data(), p.scalars.size(), v);
    return;
  }
  reals_.resize(p.scalars.size());
  core.getReal(p.scalars.data(), p.scalars.size(), reals_.data());
  std::size_t from = 0, to = 0;
  for (const int count : p.counts) {
    if (count < 0) {
      v[to++] = core.bk.time;
      continue;
    }
    for (int k = 0; k < count; ++k) v[to++] = reals_[from++];
  }
}

void Instance3::setFloat64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Float64 v[],
                           std::size_t n) {
  const Plan& p = plan(false, vr, nvr, Type3::Float64, n);
  if (p.hasTime) throw Error("variable 'time' cannot be set: it is the independent variable");
  core.setReal(p.scalars.data(), p.scalars.size(), v);
}

void Instance3::getInt32(const fmi3ValueReference vr[], std::size_t nvr, fmi3Int32 v[],
                         std::size_t n) {
  const Plan& p = plan(true, vr, nvr, Type3::Int32, n);
  core.getInteger(p.scalars.data(), p.scalars.size(), v);
}

void Instance3::setInt32(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Int32 v[],
                         std::size_t n) {
  const Plan& p = plan(false, vr, nvr, Type3::Int32, n);
  core.setInteger(p.scalars.data(), p.scalars.size(), v);
}

void Instance3::getInt64(const fmi3ValueReference vr[], std::size_t nvr, fmi3Int64 v[],
                         std::size_t n) {
  const Plan& p = plan(true, vr, nvr, Type3::Enumeration, n);
  ints_.resize(n);
  core.getInteger(p.scalars.data(), n, ints_.data());
  for (std::size_t i = 0; i < n; ++i) v[i] = ints_[i];
}

void Instance3::setInt64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Int64 v[],
                         std::size_t n) {
  const Plan& p = plan(false, vr, nvr, Type3::Enumeration, n);
  ints_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (v[i] < std::numeric_limits<int>::min() || v[i] > std::numeric_limits<int>::max())
      throw Error("value " + std::to_string(v[i]) + " for variable '" +
                  core.description().variables[p.scalars[i]].name +
                  "' is not an item of its enumeration");
    ints_[i] = static_cast<int>(v[i]);
  }
  core.setInteger(p.scalars.data(), n, ints_.data());
}

void Instance3::getUInt64(const fmi3ValueReference vr[], std::size_t nvr, fmi3UInt64 v[],
                          std::size_t n) {
  const Plan& p = plan(true, vr, nvr, Type3::UInt64, n);
  ints_.resize(n);
  core.getInteger(p.scalars.data(), n, ints_.data());
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<fmi3UInt64>(ints_[i]);
}

void Instance3::setUInt64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3UInt64 v[],
                          std::size_t n) {
  const Plan& p = plan(false, vr, nvr, Type3::UInt64, n);
  ints_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    ints_[i] = static_cast<int>(std::min<fmi3UInt64>(v[i], std::numeric_limits<int>::max()));
  core.setInteger(p.scalars.data(), n, ints_.data());  // refused: the joint count is a constant
}

void Instance3::getBoolean(const fmi3ValueReference vr[], std::size_t nvr, fmi3Boolean v[],
                           std::size_t n) {
  const Plan& p = plan(true, vr, nvr, Type3::Boolean, n);
  ints_.resize(n);
  core.getBoolean(p.scalars.data(), n, ints_.data());
  for (std::size_t i = 0; i < n; ++i) v[i] = ints_[i] != 0;
}

void Instance3::setBoolean(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Boolean v[],
                           std::size_t n) {
  const Plan& p = plan(false, vr, nvr, Type3::Boolean, n);
  ints_.resize(n);
  for (std::size_t i = 0; i < n; ++i) ints_[i] = v[i] ? 1 : 0;
  core.setBoolean(p.scalars.data(), n, ints_.data());
}

void Instance3::noVariables(const fmi3ValueReference vr[], std::size_t nvr,
                            const char* type) const {
  if (nvr == 0) return;
  const Variable3& v = view_.at(vr[0], core.description());
  throw Error("variable '" + v.name + "' (vr " + std::to_string(vr[0]) + ") is a " +
              toString(v.type) + ", not a " + type + " (this FMU has no " + type + " variable)");
}

}  // namespace ff::fmi
