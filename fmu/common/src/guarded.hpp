// What fmi2Functions.cpp and fmi3Functions.cpp share over the one Instance: the single place
// where a call's allowed states are checked and every exception becomes a status (guarded()),
// and the argument checks. Status is fmi2Status or fmi3Status, whose OK, Warning, Discard,
// Error and Fatal have the same values (fmi3Functions.cpp asserts it).
#pragma once

#include <cstddef>
#include <cstring>
#include <string>

#include "instance.hpp"

namespace ff::fmi {

/// Logs message as the call's error and moves the instance to Error: after an Error the
/// simulation cannot go on as it was (FMI 2.0 4.2.4, FMI 3.0 4.3).
template <class Status>
Status fail(Instance& inst, const std::string& message) {
  inst.log(fmi2Error, Category::Error, inst.where() + ": " + message);
  inst.bk.fmiState = kError;
  return static_cast<Status>(fmi2Error);
}

/// Runs body() as the call function of inst if the instance's state is in allowed:
///   ff::fmi::Discard in stepFunction (the version's doStep) -> Discard;
///   ff::fmi::Error, std::exception -> message logged, Error, state Error;
///   anything else                  -> Fatal, state Fatal (every later call: Fatal).
/// Otherwise the worse of body's status and the status the call logged.
template <class Status, class Body>
Status guarded(Instance& inst, const char* function, const char* stepFunction, unsigned allowed,
               Body&& body) {
  if (inst.bk.fmiState == kFatal) return static_cast<Status>(fmi2Fatal);
  inst.beginCall(function);
  if (!(inst.bk.fmiState & allowed))
    return fail<Status>(inst, std::string("illegal call sequence: not allowed in state ") +
                                  stateName(inst.bk.fmiState));
  try {
    const Status s = body();
    const auto call = static_cast<Status>(inst.callStatus());
    return s > call ? s : call;
  } catch (const Discard& e) {
    if (std::strcmp(function, stepFunction) != 0) return fail<Status>(inst, e.what());
    inst.log(fmi2Discard, Category::Discard,
             inst.where() + ": " + e.what() + " (last successful time " +
                 std::to_string(e.lastSuccessfulTime) + ")");
    return static_cast<Status>(fmi2Discard);
  } catch (const std::exception& e) {
    return fail<Status>(inst, e.what());
  } catch (...) {
    inst.log(fmi2Fatal, Category::Fatal, inst.where() + ": unknown exception");
    inst.bk.fmiState = kFatal;
    return static_cast<Status>(fmi2Fatal);
  }
}

inline void requireArgument(const void* p, const char* name) {
  if (!p) throw Error(std::string(name) + " is NULL");
}

inline void requireArray(const void* p, std::size_t n, const char* name) {
  if (n > 0 && !p)
    throw Error(std::string(name) + " is NULL but its length is " + std::to_string(n));
}

}  // namespace ff::fmi
