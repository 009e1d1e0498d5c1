#include "fmi3_instance.hpp"

#include <limits>

#include "table.hpp"

namespace ff::fmi {

Instance3::Instance3(std::string name, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                     bool loggingOn, ModelDescription md, std::string guid)
    : core(std::move(name), std::make_unique<Fmi3Log>(env, log), loggingOn, std::move(md),
           std::move(guid)),
      view_(makeView3(core.description())) {}

void Instance3::expand(const fmi3ValueReference vr[], std::size_t nvr, Type3 type, std::size_t n) {
  scalars_.clear();
  std::size_t values = 0;
  for (std::size_t i = 0; i < nvr; ++i) {
    const Variable3& v = view_.at(vr[i], core.description());
    if (v.type != type)
      throw Error("variable '" + v.name + "' (vr " + std::to_string(vr[i]) + ") is a " +
                  toString(v.type) + ", not accessible with " + core.function());
    values += v.count;
    if (v.independent) continue;
    for (unsigned k = 0; k < v.count; ++k) scalars_.push_back(v.first + k);
  }
  if (values != n)
    throw Error("nValues is " + std::to_string(n) + ", the " + std::to_string(nvr) +
                " variables hold " + std::to_string(values) + " values");
}

void Instance3::getFloat64(const fmi3ValueReference vr[], std::size_t nvr, fmi3Float64 v[],
                           std::size_t n) {
  expand(vr, nvr, Type3::Float64, n);
  reals_.resize(scalars_.size());
  core.getReal(scalars_.data(), scalars_.size(), reals_.data());
  std::size_t from = 0, to = 0;
  for (std::size_t i = 0; i < nvr; ++i) {
    const Variable3& var = view_.at(vr[i], core.description());
    if (var.independent) {
      v[to++] = core.bk.time;
      continue;
    }
    for (unsigned k = 0; k < var.count; ++k) v[to++] = reals_[from++];
  }
}

void Instance3::setFloat64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Float64 v[],
                           std::size_t n) {
  for (std::size_t i = 0; i < nvr; ++i)
    if (view_.at(vr[i], core.description()).independent)
      throw Error("variable 'time' (vr " + std::to_string(vr[i]) +
                  ") cannot be set: it is the independent variable");
  expand(vr, nvr, Type3::Float64, n);
  core.setReal(scalars_.data(), scalars_.size(), v);
}

void Instance3::getInt32(const fmi3ValueReference vr[], std::size_t nvr, fmi3Int32 v[],
                         std::size_t n) {
  expand(vr, nvr, Type3::Int32, n);
  core.getInteger(scalars_.data(), scalars_.size(), v);
}

void Instance3::setInt32(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Int32 v[],
                         std::size_t n) {
  expand(vr, nvr, Type3::Int32, n);
  core.setInteger(scalars_.data(), scalars_.size(), v);
}

void Instance3::getInt64(const fmi3ValueReference vr[], std::size_t nvr, fmi3Int64 v[],
                         std::size_t n) {
  expand(vr, nvr, Type3::Enumeration, n);
  ints_.resize(n);
  core.getInteger(scalars_.data(), n, ints_.data());
  for (std::size_t i = 0; i < n; ++i) v[i] = ints_[i];
}

void Instance3::setInt64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Int64 v[],
                         std::size_t n) {
  expand(vr, nvr, Type3::Enumeration, n);
  ints_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (v[i] < std::numeric_limits<int>::min() || v[i] > std::numeric_limits<int>::max())
      throw Error("value " + std::to_string(v[i]) + " for variable '" +
                  core.description().variables[scalars_[i]].name +
                  "' is not an item of its enumeration");
    ints_[i] = static_cast<int>(v[i]);
  }
  core.setInteger(scalars_.data(), n, ints_.data());
}

void Instance3::getUInt64(const fmi3ValueReference vr[], std::size_t nvr, fmi3UInt64 v[],
                          std::size_t n) {
  expand(vr, nvr, Type3::UInt64, n);
  ints_.resize(n);
  core.getInteger(scalars_.data(), n, ints_.data());
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<fmi3UInt64>(ints_[i]);
}

void Instance3::setUInt64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3UInt64 v[],
                          std::size_t n) {
  expand(vr, nvr, Type3::UInt64, n);
  ints_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    ints_[i] = static_cast<int>(std::min<fmi3UInt64>(v[i], std::numeric_limits<int>::max()));
  core.setInteger(scalars_.data(), n, ints_.data());  // refused: the joint count is a constant
}

void Instance3::getBoolean(const fmi3ValueReference vr[], std::size_t nvr, fmi3Boolean v[],
                           std::size_t n) {
  expand(vr, nvr, Type3::Boolean, n);
  ints_.resize(n);
  core.getBoolean(scalars_.data(), n, ints_.data());
  for (std::size_t i = 0; i < n; ++i) v[i] = ints_[i] != 0;
}

void Instance3::setBoolean(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Boolean v[],
                           std::size_t n) {
  expand(vr, nvr, Type3::Boolean, n);
  ints_.resize(n);
  for (std::size_t i = 0; i < n; ++i) ints_[i] = v[i] ? 1 : 0;
  core.setBoolean(scalars_.data(), n, ints_.data());
}

void Instance3::noVariables(const fmi3ValueReference vr[], std::size_t nvr,
                            const char* type) const {
  if (nvr == 0) return;
  const Variable3& v = view_.at(vr[0], core.description());
  throw Error("variable '" + v.name + "' (vr " + std::to_string(vr[0]) + ") is a " +
              toString(v.type) + ", not a " + type + " (this FMU has no " + type + " variable)");
}

}  // namespace ff::fmi
