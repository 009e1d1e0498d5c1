// One FMI 3.0 instance (DESIGN §19): the layer's Instance (state machine data, values by the
// table's scalar value references, stepping, FMU state) behind the FMI 3.0 view of the table,
// which turns an FMI 3.0 value reference into the table's elements and checks the fmi3 type
// it is accessed with. fmi3Functions.cpp checks the allowed states and translates exceptions.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fmi3Functions.h"
#include "fmi3_view.hpp"
#include "instance.hpp"

namespace ff::fmi {

/// The importer's fmi3LogMessageCallback (may be NULL: then nothing is logged).
class Fmi3Log final : public LogSink {
 public:
  Fmi3Log(fmi3InstanceEnvironment env, fmi3LogMessageCallback log) : env_(env), log_(log) {}
  void write(const std::string&, fmi2Status status, const char* category,
             const std::string& message) const override {
    if (log_) log_(env_, static_cast<fmi3Status>(status), category, message.c_str());
  }

 private:
  fmi3InstanceEnvironment env_;
  fmi3LogMessageCallback log_;
};

class Instance3 {
 public:
  static constexpr std::uint64_t kMagic = 0x46465f494e535433ULL;  // "FF_INST3"

  Instance3(std::string name, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
            bool loggingOn, ModelDescription md, std::string guid);

  void getFloat64(const fmi3ValueReference vr[], std::size_t nvr, fmi3Float64 v[], std::size_t n);
  void setFloat64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Float64 v[],
                  std::size_t n);
  void getInt32(const fmi3ValueReference vr[], std::size_t nvr, fmi3Int32 v[], std::size_t n);
  void setInt32(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Int32 v[], std::size_t n);
  /// Enumerations (FMI 3.0 reads and writes them as Int64).
  void getInt64(const fmi3ValueReference vr[], std::size_t nvr, fmi3Int64 v[], std::size_t n);
  void setInt64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Int64 v[], std::size_t n);
  /// The joint count (a constant: it can be read, not set).
  void getUInt64(const fmi3ValueReference vr[], std::size_t nvr, fmi3UInt64 v[], std::size_t n);
  void setUInt64(const fmi3ValueReference vr[], std::size_t nvr, const fmi3UInt64 v[],
                 std::size_t n);
  void getBoolean(const fmi3ValueReference vr[], std::size_t nvr, fmi3Boolean v[], std::size_t n);
  void setBoolean(const fmi3ValueReference vr[], std::size_t nvr, const fmi3Boolean v[],
                  std::size_t n);
  /// For the types the FMU has no variable of (Float32, Int8, String, Binary, Clock, ...).
  void noVariables(const fmi3ValueReference vr[], std::size_t nvr, const char* type) const;

  std::uint64_t magic = kMagic;
  Instance core;
  bool modelExchange = false;  ///< made by fmi3InstantiateModelExchange

 private:
  /// What one list of FMI 3.0 value references stands for: the table's value references of
  /// their elements (time left out) and, per reference, its element count (-1: time).
  struct Plan {
    std::vector<fmi3ValueReference> vrs;
    Type3 type = Type3::Float64;
    std::size_t values = 0;
    std::vector<fmi2ValueReference> scalars;
    std::vector<int> counts;
    bool hasTime = false;
  };
  /// The plan of vr[0..nvr) accessed as `type` with n values, checked (each reference exists,
  /// is of `type`, and they hold n values). A master passes the same list at every step: the
  /// last plan of a direction (get or set) is kept and reused when the list is the same.
  const Plan& plan(bool get, const fmi3ValueReference vr[], std::size_t nvr, Type3 type,
                   std::size_t n);

  View3 view_;
  Plan getPlan_, setPlan_;  ///< reused: no allocation once grown
  std::vector<double> reals_;
  std::vector<int> ints_;
};

}  // namespace ff::fmi
