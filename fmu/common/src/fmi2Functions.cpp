// The only extern "C" code of FreeFloat: every FMI 2.0 co-simulation function.
//
// Each function runs its body through guarded(), which checks the instance, the states the
// function is allowed in (masks as in the FMI 2.0 state machine, section 4.2.4, and the
// Reference FMUs), and translates exceptions to a status in one place:
//   ff::fmi::Discard in fmi2DoStep -> fmi2Discard, state StepFailed;
//   ff::fmi::Error, std::exception -> message logged, fmi2Error, state Error;
//   anything else                  -> fmi2Fatal, state Fatal (every later call: fmi2Fatal).
// After fmi2Error only the calls the standard allows in the Error state pass: getters,
// FMU state get/set/free/serialize, fmi2Reset, fmi2FreeInstance, fmi2SetDebugLogging.
#include "fmi2Functions.h"

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "freefloat/fmi/registration.hpp"
#include "guarded.hpp"
#include "instance.hpp"
#include "instantiation.hpp"
#include "me_table.hpp"
#include "parameter_file.hpp"
#include "table.hpp"

using namespace ff::fmi;

namespace {

// The Model Exchange plant (DESIGN §19) is this file compiled with FF_FMI2_MODEL_EXCHANGE, plus
// fmi2ModelExchange.cpp: its instances are of the table withContinuousStates() makes and leave
// initialization for Event Mode. The states of either kind never occur in the other.
#ifdef FF_FMI2_MODEL_EXCHANGE
constexpr bool kModelExchange = true;
#else
constexpr bool kModelExchange = false;
#endif
constexpr unsigned kMe = kEventMode | kContinuousTimeMode;
constexpr unsigned kAll = kInstantiated | kInitializationMode | kStepComplete | kStepInProgress |
                          kStepFailed | kStepCanceled | kTerminated | kError | kMe;
constexpr unsigned kFree = kAll & ~kStepInProgress;
constexpr unsigned kGet =
    kInitializationMode | kStepComplete | kStepFailed | kStepCanceled | kTerminated | kError | kMe;
constexpr unsigned kSetReal = kInstantiated | kInitializationMode | kStepComplete | kMe;
constexpr unsigned kStatus = kStepComplete | kStepInProgress | kStepFailed | kTerminated;

Instance* toInstance(fmi2Component c) {
  auto* inst = static_cast<Instance*>(c);
  return inst && inst->magic == Instance::kMagic ? inst : nullptr;
}

template <class Body>
fmi2Status guarded(fmi2Component c, const char* function, unsigned allowed, Body&& body) {
  Instance* inst = toInstance(c);
  if (!inst) return fmi2Error;  // no instance, so no logger to tell
  return ff::fmi::guarded<fmi2Status>(*inst, function, "fmi2DoStep", allowed,
                                      [&] { return body(*inst); });
}

fmi2Status notSupported(Instance&, const char* what) {
  throw Error(std::string("not supported: ") + what);
}

// An importer may pass any integer as the status kind: read its bits as an int (loading an
// enum outside 0..3 is undefined behaviour) and refuse what is not a kind of FMI 2.0.
fmi2StatusKind statusKind(const fmi2StatusKind& kind) {
  int k = 0;
  static_assert(sizeof(kind) == sizeof(k));
  std::memcpy(&k, &kind, sizeof k);
  if (k < fmi2DoStepStatus || k > fmi2Terminated)
    throw Error("status kind " + std::to_string(k) +
                " is not an fmi2StatusKind (0 fmi2DoStepStatus .. 3 fmi2Terminated)");
  return static_cast<fmi2StatusKind>(k);
}

// The importer's fmi2CallbackLogger, which reads the message as a printf format.
class Fmi2Log final : public LogSink {
 public:
  explicit Fmi2Log(const fmi2CallbackFunctions& callbacks) : callbacks_(callbacks) {}
  void write(const std::string& instance, fmi2Status status, const char* category,
             const std::string& message) const override {
    if (!callbacks_.logger) return;
    callbacks_.logger(callbacks_.componentEnvironment, instance.c_str(), status, category,
                      escapeFormat(message).c_str());
  }

 private:
  fmi2CallbackFunctions callbacks_;
};

fmi2Component instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                          fmi2String resourceLocation, const fmi2CallbackFunctions* functions,
                          fmi2Boolean loggingOn) {
  const char* name = instanceName ? instanceName : "";
  auto reject = [&](const std::string& message) -> fmi2Component {
    functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                      escapeFormat("fmi2Instantiate: " + message).c_str());
    return nullptr;
  };
  try {
    if (!instanceName || !*instanceName) return reject("instanceName must be a non-empty string");
    // Start values written for this FMU (a robot of `freefloat fmus`) replace the table's and
    // enter the GUID: the modelDescription.xml beside them is the only one accepted.
    const TableChoice choice = chooseTable(parameterFilePath(resourceLocation));
    const detail::CheckedTable& table = *choice.table;
    const ModelDescription& md = table.md;
    if (!kModelExchange && fmuType != fmi2CoSimulation)
      return reject("model '" + md.modelName + "' supports co-simulation only (fmi2CoSimulation)");
    if (kModelExchange && fmuType != fmi2ModelExchange)
      return reject("this FMU of model '" + md.modelName +
                    "' is its Model Exchange form (fmi2ModelExchange)");
    ModelDescription effective = kModelExchange ? withContinuousStates(md) : md;
    const std::string guid =
        applyParameterFile(choice, effective, kModelExchange ? computeGuid(effective) : table.guid);
    checkGuid(choice, "GUID", fmuGUID, guid);
    return new Instance(name, std::make_unique<Fmi2Log>(*functions), loggingOn != fmi2False,
                        std::move(effective), guid);
  } catch (const std::exception& e) {
    return reject(e.what());
  } catch (...) {
    return reject("unknown exception");
  }
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
  return guarded(c, "fmi2SetDebugLogging", kAll, [&](Instance& i) {
    i.setDebugLogging(loggingOn != fmi2False, nCategories, categories);
    return fmi2OK;
  });
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions* functions, fmi2Boolean /*visible*/,
                              fmi2Boolean loggingOn) {
  if (!functions || !functions->logger) return nullptr;  // nobody to tell why
  return instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, loggingOn);
}

void fmi2FreeInstance(fmi2Component c) {
  Instance* inst = toInstance(c);
  if (!inst) return;
  inst->magic = 0;
  delete inst;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  return guarded(c, "fmi2SetupExperiment", kInstantiated, [&](Instance& i) {
    i.setupExperiment(toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
    return fmi2OK;
  });
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", kInstantiated, [](Instance& i) {
    i.enterInitialization();
    return fmi2OK;
  });
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", kInitializationMode, [](Instance& i) {
    i.exitInitialization();
    if (kModelExchange) i.bk.fmiState = kEventMode;
    return fmi2OK;
  });
}

fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", kStepComplete | kStepFailed | kMe, [](Instance& i) {
    i.bk.fmiState = kTerminated;
    return fmi2OK;
  });
}

fmi2Status fmi2Reset(fmi2Component c) {
  return guarded(c, "fmi2Reset", kFree, [](Instance& i) {
    i.reset();
    return fmi2OK;
  });
}

// ------------------------------------------------------------------------- getters and setters
#define FF_GETSET(Fn, Mask, Method, ValueType)                                                   \
  fmi2Status Fn(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, ValueType value[]) { \
    return guarded(c, #Fn, Mask, [&](Instance& i) {                                              \
      requireArray(vr, nvr, "vr[]");                                                             \
      requireArray(value, nvr, "value[]");                                                       \
      i.Method(vr, nvr, value);                                                                  \
      return fmi2OK;                                                                             \
    });                                                                                          \
  }
FF_GETSET(fmi2GetReal, kGet, getReal, fmi2Real)
FF_GETSET(fmi2GetInteger, kGet, getInteger, fmi2Integer)
FF_GETSET(fmi2GetBoolean, kGet, getBoolean, fmi2Boolean)
FF_GETSET(fmi2SetReal, kSetReal, setReal, const fmi2Real)
FF_GETSET(fmi2SetInteger, kSetReal, setInteger, const fmi2Integer)
FF_GETSET(fmi2SetBoolean, kSetReal, setBoolean, const fmi2Boolean)
#undef FF_GETSET

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
  return guarded(c, "fmi2GetString", kGet, [&](Instance&) {
    requireArray(vr, nvr, "vr[]");
    requireArray(value, nvr, "value[]");
    if (nvr > 0)
      throw Error("value reference " + std::to_string(vr[0]) +
                  " is not a String variable "
                  "(this FMU has none)");
    return fmi2OK;
  });
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
  return guarded(c, "fmi2SetString", kSetReal, [&](Instance&) {
    requireArray(vr, nvr, "vr[]");
    requireArray(value, nvr, "value[]");
    if (nvr > 0)
      throw Error("value reference " + std::to_string(vr[0]) +
                  " is not a String variable "
                  "(this FMU has none)");
    return fmi2OK;
  });
}

// ------------------------------------------------------------------------- FMU state
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2GetFMUstate", kFree, [&](Instance& i) {
    requireArgument(FMUstate, "FMUstate");
    if (*FMUstate) {  // FMI 2.0: a non-NULL *FMUstate is overwritten
      i.saveState(i.snapshot(*FMUstate));
    } else {
      auto snap = std::make_unique<Snapshot>();
      i.saveState(*snap);
      *FMUstate = snap.release();
    }
    return fmi2OK;
  });
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
  return guarded(c, "fmi2SetFMUstate", kFree, [&](Instance& i) {
    i.restoreState(i.snapshot(FMUstate));
    return fmi2OK;
  });
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2FreeFMUstate", kFree, [&](Instance& i) {
    if (!FMUstate || !*FMUstate) return fmi2OK;
    Snapshot* snap = &i.snapshot(*FMUstate);
    snap->magic = 0;
    delete snap;
    *FMUstate = nullptr;
    return fmi2OK;
  });
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t* size) {
  return guarded(c, "fmi2SerializedFMUstateSize", kFree, [&](Instance& i) {
    i.snapshot(FMUstate);
    requireArgument(size, "size");
    *size = i.serializedSize();
    return fmi2OK;
  });
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serialized[],
                                 size_t size) {
  return guarded(c, "fmi2SerializeFMUstate", kFree, [&](Instance& i) {
    requireArgument(serialized, "serializedState");
    i.serialize(i.snapshot(FMUstate), serialized, size);
    return fmi2OK;
  });
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serialized[], size_t size,
                                   fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2DeSerializeFMUstate", kFree, [&](Instance& i) {
    requireArgument(serialized, "serializedState");
    requireArgument(FMUstate, "FMUstate");
    if (*FMUstate) {
      i.deserialize(serialized, size, i.snapshot(*FMUstate));
    } else {
      auto snap = std::make_unique<Snapshot>();
      i.deserialize(serialized, size, *snap);
      *FMUstate = snap.release();
    }
    return fmi2OK;
  });
}

// ------------------------------------------------------------------------- not supported
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t,
                                        const fmi2ValueReference[], size_t, const fmi2Real[],
                                        fmi2Real[]) {
  return guarded(c, "fmi2GetDirectionalDerivative", kGet, [](Instance& i) {
    return notSupported(i, "directional derivatives (providesDirectionalDerivative = false)");
  });
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                       const fmi2Integer[], const fmi2Real[]) {
  return guarded(c, "fmi2SetRealInputDerivatives", kSetReal, [](Instance& i) {
    return notSupported(i, "input derivatives (canInterpolateInputs = false)");
  });
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                        const fmi2Integer[], fmi2Real[]) {
  return guarded(c, "fmi2GetRealOutputDerivatives",
                 kStepComplete | kStepFailed | kStepCanceled | kTerminated | kError,
                 [](Instance& i) {
                   return notSupported(i, "output derivatives (maxOutputDerivativeOrder = 0)");
                 });
}

// ------------------------------------------------------------------------- stepping
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean /*noSetFMUStatePriorToCurrentPoint*/) {
  return guarded(c, "fmi2DoStep", kStepComplete, [&](Instance& i) {
    i.doStep(currentCommunicationPoint, communicationStepSize);
    return fmi2OK;
  });
}

fmi2Status fmi2CancelStep(fmi2Component c) {
  // fmi2DoStep never returns fmi2Pending, so StepInProgress is never reached.
  return guarded(c, "fmi2CancelStep", kStepInProgress,
                 [](Instance& i) { return notSupported(i, "asynchronous steps"); });
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value) {
  return guarded(c, "fmi2GetStatus", kStatus, [&](Instance& i) {
    requireArgument(value, "value");
    statusKind(s);
    i.log(fmi2Discard, Category::Discard, i.where() + ": no asynchronous step, no status");
    return fmi2Discard;  // FMI 2.0: a status the slave cannot give -> fmi2Discard
  });
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
  return guarded(c, "fmi2GetRealStatus", kStatus, [&](Instance& i) {
    requireArgument(value, "value");
    if (statusKind(s) != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = i.bk.lastSuccessfulTime;
    return fmi2OK;
  });
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer* value) {
  return guarded(c, "fmi2GetIntegerStatus", kStatus, [&](Instance&) {
    requireArgument(value, "value");
    statusKind(s);
    return fmi2Discard;
  });
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value) {
  return guarded(c, "fmi2GetBooleanStatus", kStatus, [&](Instance&) {
    requireArgument(value, "value");
    if (statusKind(s) != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;  // the model never asks to end the simulation
    return fmi2OK;
  });
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String* value) {
  return guarded(c, "fmi2GetStringStatus", kStatus, [&](Instance&) {
    requireArgument(value, "value");
    statusKind(s);
    return fmi2Discard;
  });
}

#ifdef FF_FMI2_MODEL_EXCHANGE
// ------------------------------------------------------------------------- Model Exchange
// FMI 2.0 section 3.2: no events (numberOfEventIndicators = 0, no time events), so Event Mode
// only passes between initialization and continuous time; fmi2CompletedIntegratorStep lets
// the model project its states (the plant: the base quaternion to unit norm).
fmi2Status fmi2EnterEventMode(fmi2Component c) {
  return guarded(c, "fmi2EnterEventMode", kEventMode | kContinuousTimeMode, [](Instance& i) {
    i.bk.fmiState = kEventMode;
    return fmi2OK;
  });
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
  return guarded(c, "fmi2NewDiscreteStates", kEventMode, [&](Instance&) {
    requireArgument(info, "fmi2eventInfo");
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
  });
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
  return guarded(c, "fmi2EnterContinuousTimeMode", kEventMode, [](Instance& i) {
    i.bk.fmiState = kContinuousTimeMode;
    return fmi2OK;
  });
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean /*noSetFMUStatePrior*/,
                                       fmi2Boolean* enterEventMode,
                                       fmi2Boolean* terminateSimulation) {
  return guarded(c, "fmi2CompletedIntegratorStep", kContinuousTimeMode, [&](Instance& i) {
    requireArgument(enterEventMode, "enterEventMode");
    requireArgument(terminateSimulation, "terminateSimulation");
    i.completedIntegratorStep();
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
  });
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
  return guarded(c, "fmi2SetTime", kEventMode | kContinuousTimeMode, [&](Instance& i) {
    i.setTime(time);
    return fmi2OK;
  });
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  return guarded(c, "fmi2SetContinuousStates", kContinuousTimeMode, [&](Instance& i) {
    requireArray(x, nx, "x[]");
    i.setContinuousStates(x, nx);
    return fmi2OK;
  });
}

constexpr unsigned kMeGet = kInitializationMode | kMe | kTerminated | kError;

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
  return guarded(c, "fmi2GetDerivatives", kMeGet, [&](Instance& i) {
    requireArray(derivatives, nx, "derivatives[]");
    i.getDerivatives(derivatives, nx);
    return fmi2OK;
  });
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real[], size_t ni) {
  return guarded(c, "fmi2GetEventIndicators", kMeGet, [&](Instance&) {
    if (ni != 0) throw Error("ni is " + std::to_string(ni) + ", the model has no event indicators");
    return fmi2OK;
  });
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  return guarded(c, "fmi2GetContinuousStates", kMeGet, [&](Instance& i) {
    requireArray(x, nx, "x[]");
    i.getContinuousStates(x, nx);
    return fmi2OK;
  });
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
  return guarded(c, "fmi2GetNominalsOfContinuousStates", kFree, [&](Instance& i) {
    requireArray(x_nominal, nx, "x_nominal[]");
    i.getNominals(x_nominal, nx);
    return fmi2OK;
  });
}
#endif  // FF_FMI2_MODEL_EXCHANGE

}  // extern "C"
