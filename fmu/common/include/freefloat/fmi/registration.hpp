// How an FMU's sources register their model with the FMI layer: FF_FMI_REGISTER_MODEL or
// FF_FMI_REGISTER_ROBOT_MODEL, once, define the four functions below, and with them the one
// cache of the model's variable tables (detail::Tables, one table per joint count it takes).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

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

/// A table with what instantiating it needs: whether it keeps the FMI 2.0 rules, and its GUID.
struct CheckedTable {
  ModelDescription md;
  std::string problem;  ///< why md breaks an FMI 2.0 rule, "" if it does not
  std::string guid;     ///< the GUID of md ("" with a problem)
};

/// The tables of every joint count a model takes (one for a model without a robot), each
/// built, checked and hashed once, together: a function-local static of the registration
/// macros, thread-safe without a mutex, which the win64 build's threads lack (a few
/// milliseconds at the first use). The one place the joint count's range is checked.
/// fmu/common/src/registration.cpp.
class Tables {
 public:
  Tables(const JointCounts& range, ModelDescription (*describe)(int));
  /// The table for `joints` (0: the build's count), nullptr for a count the model does not take.
  const CheckedTable* find(int joints) const;
  /// The table for `joints`; throws Error("joints <n>: " + range text) for a count outside it.
  const CheckedTable& at(int joints) const;
  /// What the model takes, for messages: "model 'plant' takes 6 to 24 joints" or
  /// "model 'sensor' has no robot".
  std::string rangeText() const;
  const JointCounts& range() const { return range_; }

 private:
  JointCounts range_;
  std::vector<CheckedTable> tables_;
};

/// The model's tables (defined by the registration macro, in the FMU build only).
const Tables& tables();

}  // namespace detail
}  // namespace ff::fmi

/// In exactly one source file of an FMU:
///   FF_FMI_REGISTER_MODEL(SensorModel, describeSensor)
/// where `ff::fmi::ModelDescription describeSensor()` builds the table and SensorModel derives
/// from ModelT<SensorState> and is default-constructible. A model of the robot arm whose table
/// depends on its joint count instead registers
///   FF_FMI_REGISTER_ROBOT_MODEL(PlantModel, describePlant, 6, 24, 7)
/// with `ModelDescription describePlant(int joints)` and the range and build count; its State
/// keeps storage for the largest count, and the instance's joint count comes from its table.
/// (Trailing return types: `std::unique_ptr<...> ::ff::fmi::createModel()` would parse as a
/// member of unique_ptr.)
///
/// A program that links the models of several FMUs into one process without the FMI layer
/// (bench/monolithic.cpp) compiles each FMU's sources with FF_FMI_REGISTER_AS=<name>: the
/// functions are then ff::fmi::registry::<name>::description() (the build's table) and create().
#define FF_FMI_REGISTER_MODEL(ModelClass, describeFunction) \
  FF_FMI_DETAIL_REGISTER(                                   \
      ModelClass, [](int) -> ::ff::fmi::ModelDescription { return describeFunction(); }, 0, 0, 0)
#define FF_FMI_REGISTER_ROBOT_MODEL(ModelClass, describeFunction, minJ, maxJ, buildJ) \
  FF_FMI_DETAIL_REGISTER(ModelClass, &describeFunction, minJ, maxJ, buildJ)

/// The one table cache of both macros, `describe` a ModelDescription (*)(int).
#define FF_FMI_DETAIL_TABLES(describe, minJ, maxJ, buildJ)                                  \
  static const ::ff::fmi::detail::Tables tables(::ff::fmi::JointCounts{minJ, maxJ, buildJ}, \
                                                describe);                                  \
  return tables

#ifdef FF_FMI_REGISTER_AS
#define FF_FMI_DETAIL_REGISTER(ModelClass, describe, minJ, maxJ, buildJ)                 \
  namespace ff::fmi::registry::FF_FMI_REGISTER_AS {                                      \
  auto tables() -> const ::ff::fmi::detail::Tables& {                                    \
    FF_FMI_DETAIL_TABLES(describe, minJ, maxJ, buildJ);                                  \
  }                                                                                      \
  auto description() -> const ::ff::fmi::ModelDescription& { return tables().at(0).md; } \
  auto create() -> std::unique_ptr<::ff::fmi::ModelBase> {                               \
    return std::make_unique<ModelClass>();                                               \
  }                                                                                      \
  }
#else
#define FF_FMI_DETAIL_REGISTER(ModelClass, describe, minJ, maxJ, buildJ)                     \
  auto ::ff::fmi::detail::tables()->const ::ff::fmi::detail::Tables& {                       \
    FF_FMI_DETAIL_TABLES(describe, minJ, maxJ, buildJ);                                      \
  }                                                                                          \
  auto ::ff::fmi::modelDescription(int joints)->const ::ff::fmi::ModelDescription& {         \
    return detail::tables().at(joints).md;                                                   \
  }                                                                                          \
  auto ::ff::fmi::modelDescription()->const ::ff::fmi::ModelDescription& {                   \
    return modelDescription(0);                                                              \
  }                                                                                          \
  auto ::ff::fmi::jointCounts()->::ff::fmi::JointCounts { return detail::tables().range(); } \
  auto ::ff::fmi::createModel()->std::unique_ptr<::ff::fmi::ModelBase> {                     \
    return std::make_unique<ModelClass>();                                                   \
  }
#endif
