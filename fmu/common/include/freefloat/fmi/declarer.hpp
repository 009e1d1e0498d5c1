// Declarer<State>: the one way a model declares its variables (the builder of its
// ModelDescription), and Declared, the chained setters of a declared variable's attributes.
//
//   ff::fmi::Declarer<S> d(md);
//   d.real("k_null", &S::kNull).parameter().unit("1/s").description("...").start(10.0);
//   d.real("q", &S::q, n).input().unit("rad").description("Joint angles");
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// FMI 2.0 (section 2.2.7): whether a variable of this causality, variability and initial has a
/// start value. Outputs and locals are calculated unless declared exact/approx; constants are
/// always exact; the independent variable never has a start.
inline bool hasStartValue(Causality c, Variability v, Initial initial) {
  if (c == Causality::Independent) return false;
  if (v == Variability::Constant) return true;
  return !(
      (c == Causality::Output || c == Causality::Local || c == Causality::CalculatedParameter) &&
      (initial == Initial::Default || initial == Initial::Calculated));
}

/// A variable just declared by Declarer, or all elements name[1..N] of an array, with chained
/// setters for its attributes:
///
///   d.real("ee.twist", &S::eeTwist).input().units({"m/s", "m/s", "m/s", "rad/s", ...})
///       .description("End-effector body twist nu");
///   d.real("Kv", &S::Kv).parameter().unit("1/s").description("...").start(kv);
///
/// Until set: causality local, variability continuous, initial default, no unit, no
/// description, start 0 for every element.
class Declared {
 public:
  Declared(ModelDescription& md, std::size_t first, std::size_t count)
      : md_(md), first_(first), count_(count) {}

  Declared& causality(Causality c) {
    return each([c](Variable& v) { v.causality = c; });
  }
  Declared& variability(Variability x) {
    return each([x](Variable& v) { v.variability = x; });
  }
  Declared& initial(Initial i) {
    return each([i](Variable& v) { v.initial = i; });
  }
  /// Causality parameter, variability fixed: set before initialization, then constant.
  Declared& parameter() { return causality(Causality::Parameter).variability(Variability::Fixed); }
  /// Causality input, variability continuous.
  Declared& input() { return causality(Causality::Input).variability(Variability::Continuous); }
  /// Causality output, variability continuous.
  Declared& output() { return causality(Causality::Output).variability(Variability::Continuous); }

  /// One SI unit symbol for every element ("" = none).
  Declared& unit(const std::string& u) {
    return each([&u](Variable& v) { v.unit = u; });
  }
  /// One unit per element, in element order; as many as there are elements.
  Declared& units(const std::vector<std::string>& u) {
    check(u.size(), "units");
    for (std::size_t i = 0; i < count_; ++i) var(i).unit = u[i];
    return *this;
  }
  Declared& displayUnit(const std::string& u) {
    return each([&u](Variable& v) { v.displayUnit = u; });
  }
  Declared& description(const std::string& text) {
    return each([&text](Variable& v) { v.description = text; });
  }
  /// The same start value for every element.
  Declared& start(double x) {
    return each([x](Variable& v) { v.start = x; });
  }
  /// One start value per element.
  template <std::size_t N>
  Declared& start(const std::array<double, N>& x) {
    check(N, "start values");
    for (std::size_t i = 0; i < count_; ++i) var(i).start = x[i];
    return *this;
  }

  /// One start value per element from x[0 .. elements - 1].
  Declared& starts(const double* x) {
    for (std::size_t i = 0; i < count_; ++i) var(i).start = x[i];
    return *this;
  }

  /// Value reference of the variable (of name[1] for an array; the others follow).
  unsigned valueReference() const { return md_.variables[first_].valueReference; }

 private:
  Variable& var(std::size_t i) { return md_.variables[first_ + i]; }
  template <class F>
  Declared& each(F f) {
    for (std::size_t i = 0; i < count_; ++i) {
      Variable& v = var(i);
      f(v);
      v.hasStart = hasStartValue(v.causality, v.variability, v.initial);
    }
    return *this;
  }
  void check(std::size_t given, const char* what) const {
    if (given != count_)
      throw std::logic_error(md_.variables[first_].name + ": " + std::to_string(given) + " " +
                             what + " for " + std::to_string(count_) + " elements");
  }

  ModelDescription& md_;
  std::size_t first_;
  std::size_t count_;
};

/// Builds a ModelDescription for State. Value references are assigned in declaration order.
///
/// Each variable is declared once, by name and the State member that holds it; the returned
/// Declared sets its attributes with chained setters (see there), the one form of a
/// declaration, so that every attribute is named where it is set.
template <class State>
class Declarer {
  static_assert(std::is_trivially_copyable_v<State>, "model State must be trivially copyable");
  static_assert(std::is_default_constructible_v<State>,
                "model State must be default-constructible");

 public:
  Declarer(ModelDescription& md) : md_(md) { md_.stateSize = sizeof(State); }

  /// Scalar Real held in `member`.
  Declared real(const std::string& name, double State::* member) {
    return realAt(name, offsetOf(member));
  }
  /// Real array name[1..N] held in a C array member.
  template <std::size_t N>
  Declared real(const std::string& name, double (State::*member)[N]) {
    return array(name, Type::Real, offsetOf(member), N, "");
  }
  /// Real array name[1..n] held in the first n elements of a C array member of capacity N (an
  /// array as long as the robot's joint count).
  template <std::size_t N>
  Declared real(const std::string& name, double (State::*member)[N], std::size_t n) {
    if (n > N)
      throw std::logic_error(name + ": " + std::to_string(n) + " elements, the State holds " +
                             std::to_string(N));
    Declared d = array(name, Type::Real, offsetOf(member), n, "");
    for (std::size_t i = md_.variables.size() - n; i < md_.variables.size(); ++i)
      md_.variables[i].jointSized = true;
    return d;
  }
  /// Real array name[1..N] held in a std::array member.
  template <std::size_t N>
  Declared real(const std::string& name, std::array<double, N> State::* member) {
    return array(name, Type::Real, offsetOf(member), N, "");
  }
  /// Scalar Real at a byte offset inside State: for members of nested structs (see
  /// freefloat/robot_fmi/robot_parameters.hpp). Compute the offset with offsetOf() plus the
  /// offset inside the nested struct.
  Declared realAt(const std::string& name, std::size_t offset) {
    return scalar(name, Type::Real, offset, "");
  }
  Declared integer(const std::string& name, int State::* member) {
    return scalar(name, Type::Integer, offsetOf(member), "");
  }
  /// Scalar Integer at a byte offset inside State (a member of a nested struct).
  Declared integerAt(const std::string& name, std::size_t offset) {
    return scalar(name, Type::Integer, offset, "");
  }
  /// Boolean stored as int 0/1.
  Declared boolean(const std::string& name, int State::* member) {
    return scalar(name, Type::Boolean, offsetOf(member), "");
  }
  /// Enumeration variable of a type added with enumType(); the stored int is the item value.
  Declared enumeration(const std::string& name, int State::* member, const std::string& type) {
    return scalar(name, Type::Enumeration, offsetOf(member), type);
  }

  void enumType(EnumType t) { md_.enumTypes.push_back(std::move(t)); }

  /// Declares that output (scalar or array name) depends directly on the listed inputs.
  void feedthrough(const std::string& output, std::vector<std::string> inputs) {
    md_.feedthrough.push_back({output, std::move(inputs)});
  }

  /// Sets a display unit on the last declared variable(s) with this exact name or array name.
  void displayUnit(const std::string& name, const std::string& display) {
    for (auto& var : md_.variables)
      if (var.name == name || var.name.rfind(name + "[", 0) == 0) var.displayUnit = display;
  }

  ModelDescription& description() { return md_; }

  /// Byte offset of a data member inside State.
  template <class M>
  static std::size_t offsetOf(M State::* member) {
    static const State probe{};
    return static_cast<std::size_t>(reinterpret_cast<const char*>(&(probe.*member)) -
                                    reinterpret_cast<const char*>(&probe));
  }

 private:
  Declared scalar(const std::string& name, Type t, std::size_t offset,
                  const std::string& enumTypeName) {
    const std::size_t first = md_.variables.size();
    add(name, t, offset, enumTypeName);
    return Declared(md_, first, 1);
  }

  Declared array(const std::string& name, Type t, std::size_t offset, std::size_t n,
                 const std::string& enumTypeName) {
    const std::size_t first = md_.variables.size();
    for (std::size_t i = 0; i < n; ++i)
      add(name + "[" + std::to_string(i + 1) + "]", t, offset + i * sizeof(double), enumTypeName);
    return Declared(md_, first, n);
  }

  void add(const std::string& name, Type t, std::size_t offset, const std::string& enumTypeName) {
    Variable var;
    var.name = name;
    var.valueReference = static_cast<unsigned>(md_.variables.size());
    var.type = t;
    var.hasStart = hasStartValue(var.causality, var.variability, var.initial);
    var.enumType = enumTypeName;
    var.offset = offset;
    md_.variables.push_back(var);
  }

  ModelDescription& md_;
};

}  // namespace ff::fmi
