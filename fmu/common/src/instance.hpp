// One FMU instance: the co-simulation state machine's data, logging, value access by (scalar)
// value reference, stepping and FMU-state snapshots, for both FMI versions. fmi2Functions.cpp
// and fmi3Functions.cpp check the allowed states and translate exceptions; everything here
// throws ff::fmi::Error on bad input. Types are those of FMI 2.0 (fmi3Functions.cpp converts).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "fmi2Functions.h"
#include "freefloat/fmi/model.hpp"
#include "table.hpp"

namespace ff::fmi {

/// FMI 2.0 co-simulation states (section 4.2.4), as bits so that a function's allowed states
/// are one mask. StartAndEnd has no instance; Fatal is sticky.
enum FmiState : unsigned {
  kInstantiated = 1u << 0,
  kInitializationMode = 1u << 1,
  kStepComplete = 1u << 2,
  kStepInProgress = 1u << 3,  ///< never entered: fmi2DoStep is synchronous
  kStepFailed = 1u << 4,
  kStepCanceled = 1u << 5,
  kTerminated = 1u << 6,
  kError = 1u << 7,
  kFatal = 1u << 8,
  // Model Exchange (FMI 2.0 section 3.2.3; DESIGN §19); never entered by a co-simulation FMU.
  kEventMode = 1u << 9,
  kContinuousTimeMode = 1u << 10,
};
const char* stateName(unsigned s);

/// The logger treats its message as a printf format (FMI 2.0 section 2.1.5): doubles each '%'.
std::string escapeFormat(const std::string& message);

/// Where an instance's messages go: the importer's logger of the FMI version that made it
/// (fmi2CallbackLogger, which treats the message as a printf format; fmi3LogMessageCallback,
/// which does not). `status` is an fmi2Status; fmi3Status has the same values.
class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void write(const std::string& instance, fmi2Status status, const char* category,
                     const std::string& message) const = 0;
};

/// The layer's own plain bookkeeping; it is part of every FMU state snapshot.
struct Bookkeeping {
  unsigned fmiState = kInstantiated;
  int dirty = 1;  ///< outputs must be recomputed before the next get
  int stopTimeDefined = 0;
  int toleranceDefined = 0;
  double startTime = 0.0;
  double stopTime = 0.0;
  double tolerance = 0.0;
  double time = 0.0;  ///< the instance time: startTime, then each step's end
  double lastSuccessfulTime = 0.0;
};
static_assert(std::is_trivially_copyable_v<Bookkeeping>);

/// What an fmi2FMUstate points to. The tag (model identifier and GUID, right after the magic so
/// that it is read at the same place whatever FMU made the snapshot) lets an instance refuse a
/// state made by another FMU, even one of the same state size.
struct Snapshot {
  static constexpr std::uint64_t kMagic = 0x46465f534e415053ULL;  // "FF_SNAPS"
  static constexpr std::size_t kTagField = 40;  ///< a GUID is 36 characters (8-4-4-4-12)
  std::uint64_t magic = kMagic;
  char model[kTagField] = {};  ///< modelIdentifier, NUL padded (truncated if longer)
  char guid[kTagField] = {};   ///< GUID of the FMU, NUL padded
  Bookkeeping bk;
  std::vector<unsigned char> state;  ///< ModelDescription::stateSize bytes
};

class Instance final : public Context {
 public:
  static constexpr std::uint64_t kMagic = 0x46465f494e535431ULL;  // "FF_INST1"

  /// md: the binary's table with the start values of resources/parameters.txt, if any; guid:
  /// its GUID (computeGuid of the table, or effectiveGuid with the file).
  Instance(std::string name, std::unique_ptr<LogSink> sink, bool loggingOn, ModelDescription md,
           std::string guid);

  // Context (model callbacks)
  const std::string& instanceName() const override { return name_; }
  void warning(const std::string& message) override;
  void info(const std::string& message) override;

  /// Logs to the importer if the category is enabled.
  void log(fmi2Status status, Category category, const std::string& message) const;
  void setDebugLogging(bool on, std::size_t n, const fmi2String categories[]);

  /// Status a call ends with when it throws nothing: OK, or Warning if the model warned.
  fmi2Status beginCall(const char* function);
  fmi2Status callStatus() const { return callStatus_; }
  const char* function() const { return function_; }

  void reset();  ///< new model object, start values, onReset, state Instantiated
  void setupExperiment(bool toleranceDefined, double tolerance, double startTime,
                       bool stopTimeDefined, double stopTime);
  void enterInitialization();
  void exitInitialization();
  void doStep(double t, double h);

  // Model Exchange (a table made by withContinuousStates): the continuous states, their
  // derivatives and nominals (n must be their number), time, completed steps.
  std::size_t continuousStateCount() const { return md_.continuousStates.size(); }
  void getContinuousStates(fmi2Real x[], std::size_t n);
  void setContinuousStates(const fmi2Real x[], std::size_t n);
  void getDerivatives(fmi2Real dx[], std::size_t n);
  void getNominals(fmi2Real x[], std::size_t n) const;
  void setTime(double t);
  void completedIntegratorStep();

  void getReal(const fmi2ValueReference vr[], std::size_t n, fmi2Real value[]);
  void getInteger(const fmi2ValueReference vr[], std::size_t n, fmi2Integer value[]);
  void getBoolean(const fmi2ValueReference vr[], std::size_t n, fmi2Boolean value[]);
  void setReal(const fmi2ValueReference vr[], std::size_t n, const fmi2Real value[]);
  void setInteger(const fmi2ValueReference vr[], std::size_t n, const fmi2Integer value[]);
  void setBoolean(const fmi2ValueReference vr[], std::size_t n, const fmi2Boolean value[]);

  /// The snapshot behind an fmi2FMUstate, checked: made by this layer and by this FMU (model
  /// identifier and GUID), else Error naming what did not match.
  Snapshot& snapshot(void* fmuState) const;
  void saveState(Snapshot& out) const;
  void restoreState(const Snapshot& in);
  std::size_t serializedSize() const;
  void serialize(const Snapshot& in, fmi2Byte* out, std::size_t size) const;
  void deserialize(const fmi2Byte* in, std::size_t size, Snapshot& out) const;

  /// Text naming where we are, for messages: "fmi2DoStep (instance 'plant', t = 0.5)".
  std::string where() const;

  std::uint64_t magic = kMagic;
  Bookkeeping bk;
  const std::string& guid() const { return guid_; }
  const ModelDescription& description() const { return md_; }

 private:
  const Variable& variable(fmi2ValueReference vr, Type expected) const;
  void checkSettable(const Variable& v) const;
  void refreshOutputs();
  unsigned char* stateBytes() { return static_cast<unsigned char*>(model_->state()); }
  const unsigned char* stateBytes() const {
    return static_cast<const unsigned char*>(model_->state());
  }
  void writeInt(const Variable& v, int x);
  int readInt(const Variable& v) const;

  void checkStateCount(std::size_t n, const char* what) const;
  /// The value of a state or derivative variable of a Model Exchange table (vr >= firstState_).
  double continuousValue(fmi2ValueReference vr);

  const ModelDescription md_;
  std::size_t firstState_;          ///< value reference of the first state variable
  std::vector<double> meX_, meDx_;  ///< scratch of the Model Exchange calls
  std::string guid_;
  std::string name_;
  std::unique_ptr<LogSink> sink_;
  std::array<bool, static_cast<std::size_t>(Category::Count)> enabled_{};
  std::unique_ptr<ModelBase> model_;
  fmi2Status callStatus_ = fmi2OK;
  const char* function_;
};

}  // namespace ff::fmi
