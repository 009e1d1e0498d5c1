// The extern "C" code of the FMI 3.0 co-simulation FMUs (DESIGN §19), beside fmi2Functions.cpp
// over the same Instance, in its style: each function runs its body through guarded(), which
// checks the instance, the states the function is allowed in (masks as in the FMI 3.0 state
// machine of co-simulation without event mode: Instantiated, InitializationMode, StepMode,
// Terminated; StepMode after a discarded step is kStepFailed) and translates exceptions to a
// status in one place:
//   ff::fmi::Discard in fmi3DoStep -> fmi3Discard (lastSuccessfulTime set);
//   ff::fmi::Error, std::exception -> message logged, fmi3Error, state Error;
//   anything else                  -> fmi3Fatal, state Fatal (every later call: fmi3Fatal).
// What the FMUs do not have (event mode in co-simulation, clocks, configuration mode,
// derivatives; Model Exchange but for the plant) returns fmi3Error with "not supported: ..."
// logged. The plant's FMU has both interfaces (its Model Exchange table: fmi3_view.hpp).
#include "fmi3Functions.h"

#include <memory>
#include <string>

#include "fmi3_instance.hpp"
#include "freefloat/fmi/registration.hpp"
#include "guarded.hpp"
#include "instantiation.hpp"
#include "me_table.hpp"
#include "parameter_file.hpp"
#include "table.hpp"

using namespace ff::fmi;

namespace {

// Model Exchange (the plant): Event Mode between initialization and continuous time only.
constexpr unsigned kMe = kEventMode | kContinuousTimeMode;
constexpr unsigned kAll =
    kInstantiated | kInitializationMode | kStepComplete | kStepFailed | kTerminated | kError | kMe;
constexpr unsigned kGet =
    kInitializationMode | kStepComplete | kStepFailed | kTerminated | kError | kMe;
constexpr unsigned kSet = kInstantiated | kInitializationMode | kStepComplete | kMe;
constexpr unsigned kMeGet = kInitializationMode | kMe | kTerminated | kError;
constexpr unsigned kStep = kStepComplete | kStepFailed;

Instance3* toInstance(fmi3Instance c) {
  auto* inst = static_cast<Instance3*>(c);
  return inst && inst->magic == Instance3::kMagic ? inst : nullptr;
}

// ff::fmi::guarded returns the fmi2Status values as Status.
static_assert(int(fmi3OK) == int(fmi2OK) && int(fmi3Warning) == int(fmi2Warning) &&
              int(fmi3Discard) == int(fmi2Discard) && int(fmi3Error) == int(fmi2Error) &&
              int(fmi3Fatal) == int(fmi2Fatal));

template <class Body>
fmi3Status guarded(fmi3Instance c, const char* function, unsigned allowed, Body&& body) {
  Instance3* inst3 = toInstance(c);
  if (!inst3) return fmi3Error;  // no instance, so no logger to tell
  return ff::fmi::guarded<fmi3Status>(inst3->core, function, "fmi3DoStep", allowed,
                                      [&] { return body(*inst3); });
}

fmi3Status notSupported(const std::string& what) { throw Error("not supported: " + what); }

fmi3Instance instantiate(bool modelExchange, fmi3String instanceName, fmi3String token,
                         fmi3String resourcePath, fmi3Boolean loggingOn,
                         fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage) {
  const char* function =
      modelExchange ? "fmi3InstantiateModelExchange" : "fmi3InstantiateCoSimulation";
  auto reject = [&](const std::string& message) -> fmi3Instance {
    if (logMessage)
      logMessage(env, fmi3Error, "logStatusError", (function + (": " + message)).c_str());
    return nullptr;
  };
  try {
    if (!instanceName || !*instanceName) return reject("instanceName must be a non-empty string");
    // As fmi2Instantiate: the start values of resources/parameters.txt (a robot of `freefloat
    // fmus`) pick the table and enter the instantiation token.
    const TableChoice choice = chooseTable(parameterFilePathInFolder(resourcePath));
    const ModelDescription& md = choice.table->md;
    if (modelExchange && md.continuousStates.empty())
      return reject("model '" + md.modelName + "' is co-simulation only");
    // The table of the modelDescription.xml (with the states of a Model Exchange model).
    ModelDescription effective = table3(md);
    const std::string guid = applyParameterFile(
        choice, effective,
        md.continuousStates.empty() ? choice.table->guid : computeGuid(effective));
    checkGuid(choice, "instantiationToken", token, guid);
    auto inst = std::make_unique<Instance3>(instanceName, env, logMessage, loggingOn,
                                            std::move(effective), guid);
    inst->modelExchange = modelExchange;
    return inst.release();
  } catch (const std::exception& e) {
    return reject(e.what());
  } catch (...) {
    return reject("unknown exception");
  }
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
  return guarded(c, "fmi3SetDebugLogging", kAll, [&](Instance3& i) {
    i.core.setDebugLogging(loggingOn, nCategories, categories);
    return fmi3OK;
  });
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean /*visible*/,
                                          fmi3Boolean loggingOn, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logMessage) {
  return instantiate(true, instanceName, instantiationToken, resourcePath, loggingOn, env,
                     logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean /*visible*/,
                                         fmi3Boolean loggingOn, fmi3Boolean /*eventModeUsed*/,
                                         fmi3Boolean /*earlyReturnAllowed*/,
                                         const fmi3ValueReference[], size_t,
                                         fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback) {
  // eventModeUsed, early return and intermediate variables: hasEventMode, mightReturnEarly and
  // providesIntermediateUpdate are false, so the FMU never uses them.
  return instantiate(false, instanceName, instantiationToken, resourcePath, loggingOn, env,
                     logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean,
                                               fmi3Boolean, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
  if (logMessage)
    logMessage(env, fmi3Error, "logStatusError",
               "fmi3InstantiateScheduledExecution: this FMU is co-simulation only");
  return nullptr;
}

void fmi3FreeInstance(fmi3Instance c) {
  Instance3* inst = toInstance(c);
  if (!inst) return;
  inst->magic = 0;
  delete inst;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
  return guarded(c, "fmi3EnterInitializationMode", kInstantiated, [&](Instance3& i) {
    i.core.setupExperiment(toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
    i.core.enterInitialization();
    return fmi3OK;
  });
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
  return guarded(c, "fmi3ExitInitializationMode", kInitializationMode, [](Instance3& i) {
    i.core.exitInitialization();
    if (i.modelExchange) i.core.bk.fmiState = kEventMode;  // no event: leave it at once
    return fmi3OK;
  });
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
  return guarded(c, "fmi3EnterEventMode", kAll, [](Instance3& i) {
    if (!i.modelExchange || i.core.bk.fmiState != kContinuousTimeMode)
      return notSupported(
          "event mode (hasEventMode = false; Model Exchange: from continuous "
          "time mode)");
    i.core.bk.fmiState = kEventMode;
    return fmi3OK;
  });
}

fmi3Status fmi3Terminate(fmi3Instance c) {
  return guarded(c, "fmi3Terminate", kStep | kMe, [](Instance3& i) {
    i.core.bk.fmiState = kTerminated;
    return fmi3OK;
  });
}

fmi3Status fmi3Reset(fmi3Instance c) {
  return guarded(c, "fmi3Reset", kAll, [](Instance3& i) {
    i.core.reset();
    return fmi3OK;
  });
}

// ------------------------------------------------------------------------- getters and setters
#define FF_GET3(Fn, Type, Method)                                                         \
  fmi3Status Fn(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, Type values[], \
                size_t nValues) {                                                         \
    return guarded(c, #Fn, kGet, [&](Instance3& i) {                                      \
      requireArray(vr, nvr, "valueReferences[]");                                         \
      requireArray(values, nValues, "values[]");                                          \
      i.Method(vr, nvr, values, nValues);                                                 \
      return fmi3OK;                                                                      \
    });                                                                                   \
  }
#define FF_SET3(Fn, Type, Method)                                                               \
  fmi3Status Fn(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const Type values[], \
                size_t nValues) {                                                               \
    return guarded(c, #Fn, kSet, [&](Instance3& i) {                                            \
      requireArray(vr, nvr, "valueReferences[]");                                               \
      requireArray(values, nValues, "values[]");                                                \
      i.Method(vr, nvr, values, nValues);                                                       \
      return fmi3OK;                                                                            \
    });                                                                                         \
  }
FF_GET3(fmi3GetFloat64, fmi3Float64, getFloat64)
FF_GET3(fmi3GetInt32, fmi3Int32, getInt32)
FF_GET3(fmi3GetInt64, fmi3Int64, getInt64)
FF_GET3(fmi3GetUInt64, fmi3UInt64, getUInt64)
FF_GET3(fmi3GetBoolean, fmi3Boolean, getBoolean)
FF_SET3(fmi3SetFloat64, fmi3Float64, setFloat64)
FF_SET3(fmi3SetInt32, fmi3Int32, setInt32)
FF_SET3(fmi3SetInt64, fmi3Int64, setInt64)
FF_SET3(fmi3SetUInt64, fmi3UInt64, setUInt64)
FF_SET3(fmi3SetBoolean, fmi3Boolean, setBoolean)
#undef FF_GET3
#undef FF_SET3

// The types no FreeFloat FMU has a variable of.
#define FF_NONE3(Fn, Mask, Type, Name)                                                     \
  fmi3Status Fn(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, Type, size_t) { \
    return guarded(c, #Fn, Mask, [&](Instance3& i) {                                       \
      requireArray(vr, nvr, "valueReferences[]");                                          \
      i.noVariables(vr, nvr, Name);                                                        \
      return fmi3OK;                                                                       \
    });                                                                                    \
  }
FF_NONE3(fmi3GetFloat32, kGet, fmi3Float32*, "Float32")
FF_NONE3(fmi3GetInt8, kGet, fmi3Int8*, "Int8")
FF_NONE3(fmi3GetUInt8, kGet, fmi3UInt8*, "UInt8")
FF_NONE3(fmi3GetInt16, kGet, fmi3Int16*, "Int16")
FF_NONE3(fmi3GetUInt16, kGet, fmi3UInt16*, "UInt16")
FF_NONE3(fmi3GetUInt32, kGet, fmi3UInt32*, "UInt32")
FF_NONE3(fmi3GetString, kGet, fmi3String*, "String")
FF_NONE3(fmi3SetFloat32, kSet, const fmi3Float32*, "Float32")
FF_NONE3(fmi3SetInt8, kSet, const fmi3Int8*, "Int8")
FF_NONE3(fmi3SetUInt8, kSet, const fmi3UInt8*, "UInt8")
FF_NONE3(fmi3SetInt16, kSet, const fmi3Int16*, "Int16")
FF_NONE3(fmi3SetUInt16, kSet, const fmi3UInt16*, "UInt16")
FF_NONE3(fmi3SetUInt32, kSet, const fmi3UInt32*, "UInt32")
FF_NONE3(fmi3SetString, kSet, const fmi3String*, "String")
#undef FF_NONE3

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t[],
                         fmi3Binary[], size_t) {
  return guarded(c, "fmi3GetBinary", kGet, [&](Instance3& i) {
    requireArray(vr, nvr, "valueReferences[]");
    i.noVariables(vr, nvr, "Binary");
    return fmi3OK;
  });
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t[],
                         const fmi3Binary[], size_t) {
  return guarded(c, "fmi3SetBinary", kSet, [&](Instance3& i) {
    requireArray(vr, nvr, "valueReferences[]");
    i.noVariables(vr, nvr, "Binary");
    return fmi3OK;
  });
}

fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock[]) {
  return guarded(c, "fmi3GetClock", kGet, [&](Instance3& i) {
    requireArray(vr, nvr, "valueReferences[]");
    i.noVariables(vr, nvr, "Clock");
    return fmi3OK;
  });
}

fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock[]) {
  return guarded(c, "fmi3SetClock", kSet, [&](Instance3& i) {
    requireArray(vr, nvr, "valueReferences[]");
    i.noVariables(vr, nvr, "Clock");
    return fmi3OK;
  });
}

// ------------------------------------------------------------------------- FMU state
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState* FMUState) {
  return guarded(c, "fmi3GetFMUState", kAll, [&](Instance3& i) {
    requireArgument(FMUState, "FMUState");
    if (*FMUState) {  // a non-NULL *FMUState is overwritten
      i.core.saveState(i.core.snapshot(*FMUState));
    } else {
      auto snap = std::make_unique<Snapshot>();
      i.core.saveState(*snap);
      *FMUState = snap.release();
    }
    return fmi3OK;
  });
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState FMUState) {
  return guarded(c, "fmi3SetFMUState", kAll, [&](Instance3& i) {
    // The plant's two interfaces share a GUID: a state of one kind of instance is refused by
    // the other (Step Mode is co-simulation's, Event and Continuous Time Mode Model Exchange's).
    const Snapshot& snap = i.core.snapshot(FMUState);
    const bool cs = snap.bk.fmiState & (kStepComplete | kStepFailed), me = snap.bk.fmiState & kMe;
    if ((i.modelExchange && cs) || (!i.modelExchange && me))
      throw Error(std::string("FMUState was made by a ") +
                  (cs ? "co-simulation" : "Model Exchange") + " instance, this one is " +
                  (i.modelExchange ? "Model Exchange" : "co-simulation"));
    i.core.restoreState(snap);
    return fmi3OK;
  });
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState* FMUState) {
  return guarded(c, "fmi3FreeFMUState", kAll, [&](Instance3& i) {
    if (!FMUState || !*FMUState) return fmi3OK;
    Snapshot* snap = &i.core.snapshot(*FMUState);
    snap->magic = 0;
    delete snap;
    *FMUState = nullptr;
    return fmi3OK;
  });
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState FMUState, size_t* size) {
  return guarded(c, "fmi3SerializedFMUStateSize", kAll, [&](Instance3& i) {
    i.core.snapshot(FMUState);
    requireArgument(size, "size");
    *size = i.core.serializedSize();
    return fmi3OK;
  });
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState FMUState, fmi3Byte serialized[],
                                 size_t size) {
  return guarded(c, "fmi3SerializeFMUState", kAll, [&](Instance3& i) {
    requireArgument(serialized, "serializedState");
    i.core.serialize(i.core.snapshot(FMUState), reinterpret_cast<char*>(serialized), size);
    return fmi3OK;
  });
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte serialized[], size_t size,
                                   fmi3FMUState* FMUState) {
  return guarded(c, "fmi3DeserializeFMUState", kAll, [&](Instance3& i) {
    requireArgument(serialized, "serializedState");
    requireArgument(FMUState, "FMUState");
    const auto* bytes = reinterpret_cast<const char*>(serialized);
    if (*FMUState) {
      i.core.deserialize(bytes, size, i.core.snapshot(*FMUState));
    } else {
      auto snap = std::make_unique<Snapshot>();
      i.core.deserialize(bytes, size, *snap);
      *FMUState = snap.release();
    }
    return fmi3OK;
  });
}

// ------------------------------------------------------------------------- stepping
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean /*noSetFMUStatePriorToCurrentPoint*/,
                      fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation,
                      fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
  return guarded(c, "fmi3DoStep", kStepComplete, [&](Instance3& i) {
    requireArgument(eventHandlingNeeded, "eventHandlingNeeded");
    requireArgument(terminateSimulation, "terminateSimulation");
    requireArgument(earlyReturn, "earlyReturn");
    requireArgument(lastSuccessfulTime, "lastSuccessfulTime");
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;  // the model never asks to end the simulation
    *earlyReturn = fmi3False;
    try {
      i.core.doStep(currentCommunicationPoint, communicationStepSize);
    } catch (const Discard&) {
      *lastSuccessfulTime = i.core.bk.lastSuccessfulTime;
      throw;
    }
    *lastSuccessfulTime = i.core.bk.lastSuccessfulTime;
    return fmi3OK;
  });
}

// ------------------------------------------------------------------------- not supported
#define FF_UNSUPPORTED3(Fn, Params, What)                                        \
  fmi3Status Fn Params {                                                         \
    return guarded(c, #Fn, kAll, [](Instance3&) { return notSupported(What); }); \
  }
FF_UNSUPPORTED3(fmi3GetNumberOfVariableDependencies, (fmi3Instance c, fmi3ValueReference, size_t*),
                "variable dependencies (providesPerElementDependencies = false)")
FF_UNSUPPORTED3(fmi3GetVariableDependencies,
                (fmi3Instance c, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[],
                 fmi3DependencyKind[], size_t),
                "variable dependencies (providesPerElementDependencies = false)")
FF_UNSUPPORTED3(fmi3GetDirectionalDerivative,
                (fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[],
                 size_t, const fmi3Float64[], size_t, fmi3Float64[], size_t),
                "directional derivatives (providesDirectionalDerivatives = false)")
FF_UNSUPPORTED3(fmi3GetAdjointDerivative,
                (fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[],
                 size_t, const fmi3Float64[], size_t, fmi3Float64[], size_t),
                "adjoint derivatives (providesAdjointDerivatives = false)")
FF_UNSUPPORTED3(fmi3EnterConfigurationMode, (fmi3Instance c),
                "configuration mode (no structural parameter: the joint count is a constant)")
FF_UNSUPPORTED3(fmi3ExitConfigurationMode, (fmi3Instance c),
                "configuration mode (no structural parameter: the joint count is a constant)")
FF_UNSUPPORTED3(fmi3GetIntervalDecimal,
                (fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[],
                 fmi3IntervalQualifier[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3GetIntervalFraction,
                (fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[],
                 fmi3IntervalQualifier[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3GetShiftDecimal,
                (fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3GetShiftFraction,
                (fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3SetIntervalDecimal,
                (fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3SetIntervalFraction,
                (fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[],
                 const fmi3UInt64[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3SetShiftDecimal,
                (fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3SetShiftFraction,
                (fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[],
                 const fmi3UInt64[]),
                "clocks (the FMU has none)")
FF_UNSUPPORTED3(fmi3EvaluateDiscreteStates, (fmi3Instance c),
                "discrete states (providesEvaluateDiscreteStates = false)")
FF_UNSUPPORTED3(fmi3EnterStepMode, (fmi3Instance c),
                "event mode (hasEventMode = false): the instance is in step mode after "
                "fmi3ExitInitializationMode")
FF_UNSUPPORTED3(fmi3GetOutputDerivatives,
                (fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Int32[],
                 fmi3Float64[], size_t),
                "output derivatives (maxOutputDerivativeOrder = 0)")
FF_UNSUPPORTED3(fmi3ActivateModelPartition, (fmi3Instance c, fmi3ValueReference, fmi3Float64),
                "scheduled execution (co-simulation only)")
#undef FF_UNSUPPORTED3

// ------------------------------------------------------------------------- Model Exchange
// The plant (DESIGN §19), as fmi2's: no events, the states projected at completed steps.
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean* discreteStatesNeedUpdate,
                                    fmi3Boolean* terminateSimulation,
                                    fmi3Boolean* nominalsOfContinuousStatesChanged,
                                    fmi3Boolean* valuesOfContinuousStatesChanged,
                                    fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime) {
  return guarded(c, "fmi3UpdateDiscreteStates", kEventMode, [&](Instance3&) {
    for (fmi3Boolean* flag :
         {discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged,
          valuesOfContinuousStatesChanged, nextEventTimeDefined}) {
      requireArgument(flag, "a flag of fmi3UpdateDiscreteStates");
      *flag = fmi3False;
    }
    requireArgument(nextEventTime, "nextEventTime");
    *nextEventTime = 0.0;
    return fmi3OK;
  });
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
  return guarded(c, "fmi3EnterContinuousTimeMode", kEventMode, [](Instance3& i) {
    i.core.bk.fmiState = kContinuousTimeMode;
    return fmi3OK;
  });
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean /*noSetFMUStatePrior*/,
                                       fmi3Boolean* enterEventMode,
                                       fmi3Boolean* terminateSimulation) {
  return guarded(c, "fmi3CompletedIntegratorStep", kContinuousTimeMode, [&](Instance3& i) {
    requireArgument(enterEventMode, "enterEventMode");
    requireArgument(terminateSimulation, "terminateSimulation");
    i.core.completedIntegratorStep();
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
  });
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
  return guarded(c, "fmi3SetTime", kMe, [&](Instance3& i) {
    i.core.setTime(time);
    return fmi3OK;
  });
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t nx) {
  return guarded(c, "fmi3SetContinuousStates", kContinuousTimeMode, [&](Instance3& i) {
    requireArray(x, nx, "continuousStates[]");
    i.core.setContinuousStates(x, nx);
    return fmi3OK;
  });
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t nx) {
  return guarded(c, "fmi3GetContinuousStateDerivatives", kMeGet, [&](Instance3& i) {
    requireArray(dx, nx, "derivatives[]");
    i.core.getDerivatives(dx, nx);
    return fmi3OK;
  });
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64[], size_t n) {
  return guarded(c, "fmi3GetEventIndicators", kMeGet, [&](Instance3&) {
    if (n != 0) throw Error("nEventIndicators is " + std::to_string(n) + ", the model has none");
    return fmi3OK;
  });
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
  return guarded(c, "fmi3GetContinuousStates", kMeGet, [&](Instance3& i) {
    requireArray(x, nx, "continuousStates[]");
    i.core.getContinuousStates(x, nx);
    return fmi3OK;
  });
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
  return guarded(c, "fmi3GetNominalsOfContinuousStates", kAll, [&](Instance3& i) {
    requireArray(x, nx, "nominals[]");
    i.core.getNominals(x, nx);
    return fmi3OK;
  });
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t* n) {
  return guarded(c, "fmi3GetNumberOfEventIndicators", kAll, [&](Instance3&) {
    requireArgument(n, "nEventIndicators");
    *n = 0;
    return fmi3OK;
  });
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t* n) {
  return guarded(c, "fmi3GetNumberOfContinuousStates", kAll, [&](Instance3& i) {
    requireArgument(n, "nContinuousStates");
    *n = i.core.description().modelExchange ? i.core.continuousStateCount() : 0;
    return fmi3OK;
  });
}

}  // extern "C"
