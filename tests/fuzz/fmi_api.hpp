// The fmi2* functions of one FMU binary, loaded with dlopen. Statuses and enum arguments are
// plain ints here: the fuzzer passes status kinds outside the enumeration on purpose and must
// be able to see any status an FMU returns, which an enum type would make undefined to load.
#pragma once

#include <dlfcn.h>

#include <cstddef>
#include <stdexcept>
#include <string>

#include "fmi2TypesPlatform.h"

namespace ff::fuzz {

enum Status : int { kOK = 0, kWarning = 1, kDiscard = 2, kError = 3, kFatal = 4, kPending = 5 };

struct CallbackFunctions {  // layout of fmi2CallbackFunctions
  void (*logger)(void*, fmi2String, int, fmi2String, fmi2String, ...);
  void* (*allocateMemory)(std::size_t, std::size_t);
  void (*freeMemory)(void*);
  void (*stepFinished)(void*, int);
  void* componentEnvironment;
};

using VR = fmi2ValueReference;

struct FmiApi {
  void* handle = nullptr;
  fmi2Component (*instantiate)(fmi2String, int, fmi2String, fmi2String, const CallbackFunctions*,
                               fmi2Boolean, fmi2Boolean);
  void (*freeInstance)(fmi2Component);
  int (*setDebugLogging)(fmi2Component, fmi2Boolean, std::size_t, const fmi2String[]);
  int (*setupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
  int (*enterInitializationMode)(fmi2Component);
  int (*exitInitializationMode)(fmi2Component);
  int (*terminate)(fmi2Component);
  int (*reset)(fmi2Component);
  int (*getReal)(fmi2Component, const VR[], std::size_t, fmi2Real[]);
  int (*getInteger)(fmi2Component, const VR[], std::size_t, fmi2Integer[]);
  int (*getBoolean)(fmi2Component, const VR[], std::size_t, fmi2Boolean[]);
  int (*getString)(fmi2Component, const VR[], std::size_t, fmi2String[]);
  int (*setReal)(fmi2Component, const VR[], std::size_t, const fmi2Real[]);
  int (*setInteger)(fmi2Component, const VR[], std::size_t, const fmi2Integer[]);
  int (*setBoolean)(fmi2Component, const VR[], std::size_t, const fmi2Boolean[]);
  int (*getFMUstate)(fmi2Component, fmi2FMUstate*);
  int (*setFMUstate)(fmi2Component, fmi2FMUstate);
  int (*freeFMUstate)(fmi2Component, fmi2FMUstate*);
  int (*serializedFMUstateSize)(fmi2Component, fmi2FMUstate, std::size_t*);
  int (*serializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], std::size_t);
  int (*deSerializeFMUstate)(fmi2Component, const fmi2Byte[], std::size_t, fmi2FMUstate*);
  int (*getDirectionalDerivative)(fmi2Component, const VR[], std::size_t, const VR[], std::size_t,
                                  const fmi2Real[], fmi2Real[]);
  int (*doStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
  int (*cancelStep)(fmi2Component);
  int (*getStatus)(fmi2Component, int, int*);
  int (*getRealStatus)(fmi2Component, int, fmi2Real*);
  int (*getIntegerStatus)(fmi2Component, int, fmi2Integer*);
  int (*getBooleanStatus)(fmi2Component, int, fmi2Boolean*);
  int (*getStringStatus)(fmi2Component, int, fmi2String*);

  explicit FmiApi(const std::string& library) {
    handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw std::runtime_error("dlopen " + library + ": " + dlerror());
    bind(instantiate, "fmi2Instantiate");
    bind(freeInstance, "fmi2FreeInstance");
    bind(setDebugLogging, "fmi2SetDebugLogging");
    bind(setupExperiment, "fmi2SetupExperiment");
    bind(enterInitializationMode, "fmi2EnterInitializationMode");
    bind(exitInitializationMode, "fmi2ExitInitializationMode");
    bind(terminate, "fmi2Terminate");
    bind(reset, "fmi2Reset");
    bind(getReal, "fmi2GetReal");
    bind(getInteger, "fmi2GetInteger");
    bind(getBoolean, "fmi2GetBoolean");
    bind(getString, "fmi2GetString");
    bind(setReal, "fmi2SetReal");
    bind(setInteger, "fmi2SetInteger");
    bind(setBoolean, "fmi2SetBoolean");
    bind(getFMUstate, "fmi2GetFMUstate");
    bind(setFMUstate, "fmi2SetFMUstate");
    bind(freeFMUstate, "fmi2FreeFMUstate");
    bind(serializedFMUstateSize, "fmi2SerializedFMUstateSize");
    bind(serializeFMUstate, "fmi2SerializeFMUstate");
    bind(deSerializeFMUstate, "fmi2DeSerializeFMUstate");
    bind(getDirectionalDerivative, "fmi2GetDirectionalDerivative");
    bind(doStep, "fmi2DoStep");
    bind(cancelStep, "fmi2CancelStep");
    bind(getStatus, "fmi2GetStatus");
    bind(getRealStatus, "fmi2GetRealStatus");
    bind(getIntegerStatus, "fmi2GetIntegerStatus");
    bind(getBooleanStatus, "fmi2GetBooleanStatus");
    bind(getStringStatus, "fmi2GetStringStatus");
  }
  // Never dlclose: LeakSanitizer reports at exit, and needs the FMU's symbols to say where.
  ~FmiApi() = default;
  FmiApi(const FmiApi&) = delete;
  FmiApi& operator=(const FmiApi&) = delete;

 private:
  template <class F>
  void bind(F& f, const char* name) {
    void* p = dlsym(handle, name);
    if (!p) throw std::runtime_error(std::string("the FMU binary does not export ") + name);
    f = reinterpret_cast<F>(p);
  }
};

}  // namespace ff::fuzz
