// The model-facing side of the FreeFloat FMI 2.0 co-simulation layer.
//
// A model never sees an fmi2* type. It provides:
//   - a trivially copyable State struct holding *all* of its instance state (parameters, inputs,
//     outputs, continuous and discrete states, RNG state, ...) as plain doubles/ints/arrays, so
//     that FMU state get/set/serialize is a copy of that struct;
//   - a ModelDescription built with Declarer<State> (declarer.hpp): the one variable table from
//     which the build generates modelDescription.xml and documentation/index.html, and through
//     which the layer reads and writes values;
//   - a class derived from ModelT<State> with the callbacks below.
// Errors are exceptions: ff::fmi::Error -> fmi2Error (message logged with the instance name),
// ff::fmi::Discard -> fmi2Discard (doStep only), anything else -> fmi2Error as well.
//
// Each FMU's sources register the model and its table once, with FF_FMI_REGISTER_MODEL or
// FF_FMI_REGISTER_ROBOT_MODEL (registration.hpp).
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

/// One scalar variable. Arrays are declared as scalars named name[1] ... name[N] (FMI 2.0);
/// FMI 3.0 gives them as one array variable where their elements share one unit (fmi3_view.hpp).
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
  /// An element of an array as long as the robot's joint count (Declarer's real(name, member,
  /// n)): in FMI 3.0 its dimension is the joint count variable (DESIGN §19). Not in the GUID.
  bool jointSized = false;
  /// Model Exchange (me_table.cpp): the 1-based index of the state this variable is the
  /// derivative of (0: none), and whether it is a continuous state. Both false in a
  /// co-simulation table.
  unsigned derivativeOf = 0;
  bool continuousState = false;
};

/// One continuous state of a model that can be integrated by the importer (Model Exchange,
/// DESIGN §19): its variable name, unit, description and nominal (the scale of its error).
struct ContinuousState {
  std::string name;
  std::string unit;
  std::string description;
  double nominal = 1.0;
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

/// The experiment of the Table 4 scenario (DESIGN §7): 0 to 20 s, 1 ms communication step.
/// Every FMU of the closed loop carries it, so that each runs that scenario alone as it does
/// in the SSP.
inline constexpr DefaultExperiment kTable4Experiment{0.0, 20.0, 1e-3, 0.0};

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
  /// The continuous states of a model that also has a Model Exchange form (the plant); not
  /// part of the co-simulation table (nor of its GUID): withContinuousStates() (me_table.hpp)
  /// makes the Model Exchange table of them.
  std::vector<ContinuousState> continuousStates;
  /// True in the Model Exchange table: modelDescription.xml has <ModelExchange>.
  bool modelExchange = false;

  /// Index of a variable by exact scalar name; throws std::out_of_range naming it.
  const Variable& find(const std::string& name) const;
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

  // Model Exchange (DESIGN §19), for a model whose table has continuousStates (m of them):
  /// x <- the continuous states (m values, ModelDescription::continuousStates order).
  virtual void getContinuousStates(double* /*x*/) const {}
  /// The importer's integrator moved the states: State <- x (m values, all finite).
  virtual void setContinuousStates(Context&, const double* /*x*/) {}
  /// dx <- dx/dt at the State's states and inputs, time t (m values).
  virtual void derivatives(Context&, double /*t*/, double* /*dx*/) {}
  /// fmi2CompletedIntegratorStep: the importer accepted a step (projections, counters).
  virtual void completedIntegratorStep(Context&) {}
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

}  // namespace ff::fmi
