// The one cache of a model's variable tables (freefloat/fmi/registration.hpp): every table the
// model takes, built, checked against the FMI 2.0 rules and hashed once.
#include "freefloat/fmi/registration.hpp"

#include <stdexcept>

#include "table.hpp"

namespace ff::fmi::detail {

Tables::Tables(const JointCounts& range, ModelDescription (*describe)(int)) : range_(range) {
  for (int n = range.min; n <= range.max; ++n) {
    CheckedTable t{describe(n), "", ""};
    if (t.md.joints != n)
      throw std::logic_error("model '" + t.md.modelName + "': the table built for " +
                             std::to_string(n) + " joints says " + std::to_string(t.md.joints));
    try {
      validateDescription(t.md);
      t.guid = computeGuid(t.md);
    } catch (const std::exception& e) {
      t.problem = e.what();
    }
    tables_.push_back(std::move(t));
  }
}

const CheckedTable* Tables::find(int joints) const {
  const int n = joints == 0 ? range_.build : joints;
  if (n < range_.min || n > range_.max) return nullptr;
  return &tables_[static_cast<std::size_t>(n - range_.min)];
}

const CheckedTable& Tables::at(int joints) const {
  if (const CheckedTable* t = find(joints)) return *t;
  throw Error("joints " + std::to_string(joints) + ": " + rangeText());
}

std::string Tables::rangeText() const {
  const std::string model = "model '" + tables_.front().md.modelName + "'";
  if (range_.max == 0) return model + " has no robot";
  return model + " takes " + std::to_string(range_.min) + " to " + std::to_string(range_.max) +
         " joints";
}

}  // namespace ff::fmi::detail
