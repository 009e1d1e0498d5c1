// The FMI 3.0 view of a variable table (DESIGN §19): the same variables, with each array
// name[1..N] whose elements share one unit given as one array variable of dimension N (the
// joint-sized ones with the dimension the joint count variable), the joint count an UInt64
// constant, and the independent variable `time` that FMI 3.0 requires. An array whose elements
// have different units (a twist: m/s and rad/s) stays N scalar variables named name[k], as in
// FMI 2.0, so that every element keeps its unit. Used by the FMI 3.0 generator and runtime,
// so that the two can never disagree.
#pragma once

#include <string>
#include <vector>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// The fmi3 type a variable is accessed with.
enum class Type3 { Float64, Int32, UInt64, Boolean, Enumeration };
const char* toString(Type3 t);

/// One FMI 3.0 variable: `count` consecutive scalars of the table from value reference `first`.
struct Variable3 {
  std::string name;
  unsigned valueReference = 0;  ///< FMI 3.0 value reference: the first scalar's (time: N)
  Type3 type = Type3::Float64;
  unsigned first = 0;        ///< the table's value reference of its first element
  unsigned count = 1;        ///< elements
  bool array = false;        ///< has a <Dimension>
  bool jointSized = false;   ///< <Dimension valueReference="joint count"/>
  bool independent = false;  ///< the variable `time`, not in the table
};

struct View3 {
  std::vector<Variable3> variables;
  /// Index into `variables` by FMI 3.0 value reference, -1 where there is none.
  std::vector<int> byReference;
  unsigned timeReference = 0;
  int jointsIndex = -1;  ///< index of the joint count variable, -1 for a model without a robot

  /// The variable of an FMI 3.0 value reference; throws Error naming it if there is none.
  const Variable3& at(unsigned vr, const ModelDescription& md) const {
    const int k = vr < byReference.size() ? byReference[vr] : -1;
    if (k < 0) unknown(vr, md);
    return variables[static_cast<std::size_t>(k)];
  }
  [[noreturn]] void unknown(unsigned vr, const ModelDescription& md) const;
};

/// The name of the joint count variable of a robot model (its Integer constant in the table).
inline constexpr const char* kJointsVariable = "robot.joints";

/// Builds the view; throws Error naming the variable if the table has no FMI 3.0 form.
View3 makeView3(const ModelDescription& md);

}  // namespace ff::fmi
