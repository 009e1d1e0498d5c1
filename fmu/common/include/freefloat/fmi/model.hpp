// The model-facing side of the FreeFloat FMI 2.0 co-simulation layer.
//
// A model never sees an fmi2* type. It provides:
//   - a trivially copyable State struct holding *all* of its instance state (parameters, inputs,
//     outputs, continuous and discrete states, RNG state, ...) as plain doubles/ints/arrays, so
//     that FMU state get/set/serialize is a copy of that struct;
//   - a static ModelDescription built with Declarer<State>: the one variable table from which
//     the build generates modelDescription.xml and documentation/index.html, and through which the
//     layer reads and writes values;
//   - a class derived from ModelT<State> with the callbacks below.
// Errors are exceptions: ff::fmi::Error -> fmi2Error (message logged with the instance name),
// ff::fmi::Discard -> fmi2Discard (doStep only), anything else -> fmi2Error as well.
//
// Each FMU's sources define, once, the two factory functions at the bottom of this file
// (use FF_FMI_REGISTER_MODEL).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace ff::fmi {

enum class Causality { Parameter, CalculatedParameter, Input, Output, Local, Independent };
enum class Variability { Constant, Fixed, Tunable, Discrete, Continuous };
/// Default: the standard's default for the causality/variability combination (attribute omitted).
enum class Initial { Default, Exact, Approx, Calculated };
/// Storage in State: Real -> double, Integer/Enumeration -> int, Boolean -> int (0/1).
enum class Type { Real, Integer, Boolean, Enumeration };

struct EnumItem {
  std::string name;
  std::string description;
};
/// An enumeration type of the modelDescription; item k (0-based) has the value k + 1.
struct EnumType {
  std::string name;
  std::string description;
  std::vector<EnumItem> items;
};

/// One scalar variable. Arrays are declared as scalars named name[1] ... name[N].
struct Variable {
  std::string name;
  unsigned valueReference = 0;
  Type type = Type::Real;
  Causality causality = Causality::Local;
  Variability variability = Variability::Continuous;
  Initial initial = Initial::Default;
  std::string unit;         ///< SI unit symbol, e.g. "m", "rad/s2", "N.m", "kg.m2"; "" = none
  std::string displayUnit;  ///< optional, e.g. "deg" for a "rad" variable
  std::string description;
  double start = 0.0;      ///< start value (cast for Integer/Boolean/Enumeration)
  bool hasStart = true;    ///< false for outputs/locals whose initial is calculated
  std::string enumType;    ///< name of the EnumType for Type::Enumeration
  std::size_t offset = 0;  ///< byte offset of the value inside State
};

/// Declared direct feedthrough: `output` (a scalar or array name) depends directly on `inputs`
/// (scalar or array names). Outputs not listed have no direct dependency on any input.
struct Feedthrough {
  std::string output;
  std::vector<std::string> inputs;
};

struct DefaultExperiment {
  double startTime = 0.0;
  double stopTime = 1.0;
  double stepSize = 1e-3;
  double tolerance = 0.0;  ///< 0: not written
};

struct ModelDescription {
  std::string modelName;  ///< also the modelIdentifier and the binary's name
  std::string description;
  std::string version = "0.1.0";
  std::vector<EnumType> enumTypes;
  std::vector<Variable> variables;  ///< value references are indices into this vector
  std::vector<Feedthrough> feedthrough;
  DefaultExperiment defaultExperiment;
  std::size_t stateSize = 0;  ///< sizeof(State)
  /// The robot's joint count the table was built for (q[1..joints], ...); 0 for a model whose
  /// table does not depend on a robot (see FF_FMI_REGISTER_ROBOT_MODEL).
  int joints = 0;

  /// Index of a variable by exact scalar name; throws std::out_of_range naming it.
  const Variable& find(const std::string& name) const;
};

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
/// Declared sets its attributes (see there). The positional forms real(name, member,
/// causality, variability, unit, description, start) and the like are shorthands for the same.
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
    return array(name, Type::Real, offsetOf(member), n, "");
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

  // Positional shorthands of the above; each returns the value reference (of name[1]).
  unsigned real(const std::string& name, double State::* member, Causality c, Variability v,
                const std::string& unit, const std::string& description, double start,
                Initial initial = Initial::Default) {
    return set(real(name, member), c, v, initial, description)
        .unit(unit)
        .start(start)
        .valueReference();
  }
  template <std::size_t N>
  unsigned real(const std::string& name, double (State::*member)[N], Causality c, Variability v,
                const std::string& unit, const std::string& description,
                const std::array<double, N>& start, Initial initial = Initial::Default) {
    return set(real(name, member), c, v, initial, description)
        .unit(unit)
        .start(start)
        .valueReference();
  }
  template <std::size_t N>
  unsigned real(const std::string& name, std::array<double, N> State::* member, Causality c,
                Variability v, const std::string& unit, const std::string& description,
                const std::array<double, N>& start, Initial initial = Initial::Default) {
    return set(real(name, member), c, v, initial, description)
        .unit(unit)
        .start(start)
        .valueReference();
  }
  unsigned realAt(const std::string& name, std::size_t offset, Causality c, Variability v,
                  const std::string& unit, const std::string& description, double start,
                  Initial initial = Initial::Default) {
    return set(realAt(name, offset), c, v, initial, description)
        .unit(unit)
        .start(start)
        .valueReference();
  }
  unsigned integer(const std::string& name, int State::* member, Causality c, Variability v,
                   const std::string& description, int start, Initial initial = Initial::Default) {
    return set(integer(name, member), c, v, initial, description).start(start).valueReference();
  }
  unsigned boolean(const std::string& name, int State::* member, Causality c, Variability v,
                   const std::string& description, bool start, Initial initial = Initial::Default) {
    return set(boolean(name, member), c, v, initial, description)
        .start(start ? 1.0 : 0.0)
        .valueReference();
  }
  unsigned enumeration(const std::string& name, int State::* member, const std::string& type,
                       Causality c, Variability v, const std::string& description, int start,
                       Initial initial = Initial::Default) {
    return set(enumeration(name, member, type), c, v, initial, description)
        .start(start)
        .valueReference();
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
  static Declared& set(Declared&& d, Causality c, Variability v, Initial initial,
                       const std::string& description) {
    return d.causality(c).variability(v).initial(initial).description(description);
  }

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

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// From doStep only: the step could not be completed; fmi2Discard with fmi2LastSuccessfulTime.
class Discard : public std::runtime_error {
 public:
  Discard(const std::string& what, double lastSuccessfulTime)
      : std::runtime_error(what), lastSuccessfulTime(lastSuccessfulTime) {}
  double lastSuccessfulTime;
};

/// What the layer hands to model callbacks: logging with the instance name and categories.
class Context {
 public:
  virtual ~Context() = default;
  virtual const std::string& instanceName() const = 0;
  /// Logged as fmi2Warning in category "logStatusWarning" (if enabled).
  virtual void warning(const std::string& message) = 0;
  /// Logged as fmi2OK in category "logEvents" (if enabled).
  virtual void info(const std::string& message) = 0;
};

/// Type-erased model instance, owned by the layer's instance object.
class ModelBase {
 public:
  virtual ~ModelBase() = default;
  virtual void* state() = 0;  ///< pointer to the State struct (ModelDescription::stateSize bytes)

  /// Called after State was set to its start values (instantiate and fmi2Reset).
  virtual void onReset(Context&) {}
  /// fmi2EnterInitializationMode.
  virtual void enterInitialization(Context&, double /*startTime*/) {}
  /// fmi2ExitInitializationMode: validate parameters (throw Error naming the variable), set
  /// up the initial state from parameters, compute outputs.
  /// Also called by the layer before a get in Initialization Mode after any set (then
  /// updateOutputs), so that outputs there are those of the initial state the current
  /// parameters and inputs give (the master propagates them). It may therefore run several
  /// times and must depend only on parameters and inputs.
  virtual void exitInitialization(Context&) = 0;
  /// Advance the State from t to t + h with the inputs held constant. Throw Error/Discard.
  virtual void doStep(Context&, double t, double h) = 0;
  /// Recompute every output from State (parameters, inputs, states). The layer calls it lazily
  /// before a get after any set, after exitInitialization and after each doStep.
  virtual void updateOutputs(Context&) = 0;
  /// After the layer copied a State in (fmi2SetFMUstate / deserialize): rebuild any derived,
  /// non-State data (caches, solver memory) from it.
  virtual void onStateRestored(Context&) {}
};

/// Convenience base holding the State.
template <class S>
class ModelT : public ModelBase {
 public:
  using State = S;
  void* state() override { return &s; }

 protected:
  S s{};
};

/// The joint counts a model's table can be built for (all 0: its table has no robot).
struct JointCounts {
  int min = 0, max = 0;
  int build = 0;  ///< the count of the build's own table (modelDescription()), the chapter's 7
};

/// Each FMU defines these four (FF_FMI_REGISTER_MODEL or FF_FMI_REGISTER_ROBOT_MODEL does it).
/// The table of the build: its modelDescription.xml in dist/.
const ModelDescription& modelDescription();
/// The table for an arm of `joints` joints, built once per count (thread-safe; the reference
/// stays valid for the process). Throws Error naming the range for a count the model does not
/// take (any count but 0 for a model without a robot; 0 gives modelDescription()).
const ModelDescription& modelDescription(int joints);
JointCounts jointCounts();
std::unique_ptr<ModelBase> createModel();

namespace detail {
/// The tables of every joint count of a robot model, built together once (a function-local
/// static of FF_FMI_REGISTER_ROBOT_MODEL: thread-safe without a mutex, which the win64 build's
/// threads lack; a few milliseconds at the first instantiation). fmu/common/src/table.cpp.
class RobotTables {
 public:
  RobotTables(const JointCounts& range, ModelDescription (*describe)(int));
  /// Throws Error naming the range for a count outside it.
  const ModelDescription& at(int joints) const;

 private:
  JointCounts range_;
  std::vector<ModelDescription> tables_;
};
}  // namespace detail

}  // namespace ff::fmi

/// In exactly one source file of an FMU:
///   FF_FMI_REGISTER_MODEL(SensorModel, describeSensor)
/// where `ff::fmi::ModelDescription describeSensor()` builds the table and SensorModel derives
/// from ModelT<SensorState> and is default-constructible. A model of the robot arm whose table
/// depends on its joint count instead registers
///   FF_FMI_REGISTER_ROBOT_MODEL(PlantModel, describePlant, 6, 12, 7)
/// with `ModelDescription describePlant(int joints)` and the range and build count; its State
/// keeps storage for the largest count, and the instance's joint count comes from its table.
/// (Trailing return types: `std::unique_ptr<...> ::ff::fmi::createModel()` would parse as a
/// member of unique_ptr.)
///
/// A program that links the models of several FMUs into one process without the FMI layer
/// (bench/monolithic.cpp) compiles each FMU's sources with FF_FMI_REGISTER_AS=<name>: the
/// functions are then ff::fmi::registry::<name>::description() (the build's table) and create().
#ifdef FF_FMI_REGISTER_AS
#define FF_FMI_REGISTER_MODEL(ModelClass, describeFunction)           \
  namespace ff::fmi::registry::FF_FMI_REGISTER_AS {                   \
  auto description() -> const ::ff::fmi::ModelDescription& {          \
    static const ::ff::fmi::ModelDescription md = describeFunction(); \
    return md;                                                        \
  }                                                                   \
  auto create() -> std::unique_ptr<::ff::fmi::ModelBase> {            \
    return std::make_unique<ModelClass>();                            \
  }                                                                   \
  }
#define FF_FMI_REGISTER_ROBOT_MODEL(ModelClass, describeFunction, minJ, maxJ, buildJ) \
  namespace ff::fmi::registry::FF_FMI_REGISTER_AS {                                   \
  auto description() -> const ::ff::fmi::ModelDescription& {                          \
    static const ::ff::fmi::ModelDescription md = describeFunction(buildJ);           \
    return md;                                                                        \
  }                                                                                   \
  auto create() -> std::unique_ptr<::ff::fmi::ModelBase> {                            \
    return std::make_unique<ModelClass>();                                            \
  }                                                                                   \
  }
#else
#define FF_FMI_REGISTER_MODEL(ModelClass, describeFunction)                          \
  auto ::ff::fmi::modelDescription()->const ::ff::fmi::ModelDescription& {           \
    static const ::ff::fmi::ModelDescription md = describeFunction();                \
    return md;                                                                       \
  }                                                                                  \
  auto ::ff::fmi::modelDescription(int joints)->const ::ff::fmi::ModelDescription& { \
    if (joints != 0)                                                                 \
      throw ::ff::fmi::Error("model '" + modelDescription().modelName +              \
                             "' has no robot: it takes no joint count (given " +     \
                             std::to_string(joints) + ")");                          \
    return modelDescription();                                                       \
  }                                                                                  \
  auto ::ff::fmi::jointCounts()->::ff::fmi::JointCounts { return {}; }               \
  auto ::ff::fmi::createModel()->std::unique_ptr<::ff::fmi::ModelBase> {             \
    return std::make_unique<ModelClass>();                                           \
  }
#define FF_FMI_REGISTER_ROBOT_MODEL(ModelClass, describeFunction, minJ, maxJ, buildJ)     \
  auto ::ff::fmi::jointCounts()->::ff::fmi::JointCounts { return {minJ, maxJ, buildJ}; }  \
  auto ::ff::fmi::modelDescription(int joints)->const ::ff::fmi::ModelDescription& {      \
    static const ::ff::fmi::detail::RobotTables tables(jointCounts(), &describeFunction); \
    return tables.at(joints == 0 ? (buildJ) : joints);                                    \
  }                                                                                       \
  auto ::ff::fmi::modelDescription()->const ::ff::fmi::ModelDescription& {                \
    return modelDescription(buildJ);                                                      \
  }                                                                                       \
  auto ::ff::fmi::createModel()->std::unique_ptr<::ff::fmi::ModelBase> {                  \
    return std::make_unique<ModelClass>();                                                \
  }
#endif
