// The robot and target parameter blocks shared by every FMU that models the robot (DESIGN §2).
//
// Plant and controllers declare the robot with the same names, units and defaults, so that one
// robot.ssv binds to all of them:
//
//   struct PlantState { ff::dyn::RobotParams robot; ff::dyn::TargetParams target; ... };
//   ff::fmi::Declarer<PlantState> d(md);
//   ff::fmi::declareRobotParameters(d, &PlantState::robot);
//   ff::fmi::declareTargetParameters(d, &PlantState::target);
//
// Every variable is causality parameter, variability fixed, SI units, start value = the
// default of RobotParams / TargetParams (angles in rad, shown in deg). Inertias are
// (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the body's CoM in body axes.
//
// Names (i = 1..n, n the table's joint count: 7 for the chapter's arm, 6 .. 24 for a URDF's):
//   robot.joints (constant local Integer n), robot.base.mass, robot.base.com[1..3],
//   robot.base.inertia[1..6], robot.link[i].mass, robot.link[i].com[1..3],
//   robot.link[i].inertia[1..6], robot.joint[i].xyz[1..3], robot.joint[i].rpy[1..3] (in the
//   parent joint's frame), robot.ee.xyz[1..3], robot.ee.rpy[1..3] (in joint robot.ee.joint's
//   frame), robot.joint[i].parent (Integer, 0 = the base; start i - 1: the serial chain),
//   robot.ee.joint (Integer, 1..n; start n); target.mass, target.com[1..3] (end-effector frame),
//   target.inertia[1..6]. The tree (DESIGN §18) is checked where the model is built
//   (ff::dyn::buildModel), not here: a bad one fails the instantiation naming the joint.
// Header-only; the FMU links the dynamics library for the RobotParams constructor.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "freefloat/dynamics/api.hpp"
#include "freefloat/fmi/declarer.hpp"

namespace ff::fmi {
namespace detail {

/// Byte distance of a field from the start of its enclosing struct (both from one object).
template <class Outer, class Field>
std::size_t fieldOffset(const Outer& outer, const Field& field) {
  return static_cast<std::size_t>(reinterpret_cast<const char*>(&field) -
                                  reinterpret_cast<const char*>(&outer));
}

/// Declares name[1..N] for the N doubles of `field`, a std::array inside `outer`, itself at byte
/// offset `base` inside State.
template <class State, class Outer, std::size_t N>
void declareFixedArray(Declarer<State>& d, std::size_t base, const Outer& outer,
                       const std::array<double, N>& field, const std::string& name,
                       const std::string& unit, const std::string& description) {
  for (std::size_t k = 0; k < N; ++k) {
    d.realAt(name + "[" + std::to_string(k + 1) + "]", base + fieldOffset(outer, field[k]))
        .parameter()
        .unit(unit)
        .description(description)
        .start(field[k]);
  }
}

template <class State, class Outer>
void declareFixedScalar(Declarer<State>& d, std::size_t base, const Outer& outer,
                        const double& field, const std::string& name, const std::string& unit,
                        const std::string& description) {
  d.realAt(name, base + fieldOffset(outer, field))
      .parameter()
      .unit(unit)
      .description(description)
      .start(field);
}

inline const char* inertiaDescription() {
  return "(I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the CoM, body axes";
}

}  // namespace detail

/// Declares the robot parameter block (names above) of an arm of `joints` joints for the
/// RobotParams member of State, and records the count in the table (ModelDescription::joints).
template <class State>
void declareRobotParameters(Declarer<State>& d, ff::dyn::RobotParams State::* member, int joints) {
  using detail::declareFixedArray;
  using detail::declareFixedScalar;
  if (joints < 1 || joints > ff::dyn::kMaxJoints)
    throw std::logic_error("declareRobotParameters: " + std::to_string(joints) +
                           " joints, expected 1 to " + std::to_string(ff::dyn::kMaxJoints));
  const ff::dyn::RobotParams def{};  // the defaults, and the object the offsets are taken in
  const std::size_t base = Declarer<State>::offsetOf(member);
  d.description().joints = joints;
  d.integerAt("robot.joints", base + detail::fieldOffset(def, def.nj))
      .causality(Causality::Local)
      .variability(Variability::Constant)
      .description("Number of joints of the arm (the length of q, qd, tau, ...)")
      .start(joints);
  declareFixedScalar(d, base, def, def.baseMass, "robot.base.mass", "kg", "Base mass");
  declareFixedArray(d, base, def, def.baseCom, "robot.base.com", "m", "Base CoM in the base frame");
  declareFixedArray(d, base, def, def.baseInertia, "robot.base.inertia", "kg.m2",
                    std::string("Base inertia ") + detail::inertiaDescription());
  for (int i = 0; i < joints; ++i) {
    const std::string link = "robot.link[" + std::to_string(i + 1) + "]";
    const std::string n = std::to_string(i + 1);
    declareFixedScalar(d, base, def, def.linkMass[i], link + ".mass", "kg", "Mass of link " + n);
    declareFixedArray(d, base, def, def.linkCom[i], link + ".com", "m",
                      "CoM of link " + n + " in joint " + n + "'s frame");
    declareFixedArray(d, base, def, def.linkInertia[i], link + ".inertia", "kg.m2",
                      "Inertia of link " + n + " " + detail::inertiaDescription());
  }
  for (int i = 0; i < joints; ++i) {
    const std::string joint = "robot.joint[" + std::to_string(i + 1) + "]";
    const std::string n = std::to_string(i + 1);
    declareFixedArray(d, base, def, def.jointXyz[i], joint + ".xyz", "m",
                      "Position of joint " + n + "'s frame in its parent's frame");
    declareFixedArray(
        d, base, def, def.jointRpy[i], joint + ".rpy", "rad",
        "Roll, pitch, yaw of joint " + n + "'s frame in its parent's frame (R = Rx Ry Rz)");
    d.displayUnit(joint + ".rpy", "deg");
  }
  const std::string holder = "the frame of joint robot.ee.joint";
  declareFixedArray(d, base, def, def.eeXyz, "robot.ee.xyz", "m",
                    "Position of the end-effector frame in " + holder);
  declareFixedArray(d, base, def, def.eeRpy, "robot.ee.rpy", "rad",
                    "Roll, pitch, yaw of the end-effector frame in " + holder + " (R = Rx Ry Rz)");
  d.displayUnit("robot.ee.rpy", "deg");
  // The tree (DESIGN §18): Integer fixed parameters, their starts the serial chain.
  for (int i = 0; i < joints; ++i)
    d.integerAt("robot.joint[" + std::to_string(i + 1) + "].parent",
                base + detail::fieldOffset(def, def.parent[i]))
        .parameter()
        .description("Parent of joint " + std::to_string(i + 1) + " (0 = the base)")
        .start(i);
  d.integerAt("robot.ee.joint", base + detail::fieldOffset(def, def.eeJoint))
      .parameter()
      .description("The joint whose frame holds the end-effector frame (1.." +
                   std::to_string(joints) + "; default the last)")
      .start(joints);
}

/// A second end-effector (DESIGN §18, `--ee2`): a frame fixed in joint `joint`'s frame at
/// (xyz, rpy); joint 0 = none. Plant and controllers declare it as robot.ee2.joint (Integer),
/// robot.ee2.xyz[1..3], robot.ee2.rpy[1..3] (declareEe2Parameters), so robot.ssv binds it too.
struct Ee2Params {
  int joint = 0;
  std::array<double, 3> xyz{0, 0, 0};
  std::array<double, 3> rpy{0, 0, 0};
};

/// Declares the Ee2Params member of State (names above), for a robot of `joints` joints.
template <class State>
void declareEe2Parameters(Declarer<State>& d, Ee2Params State::* member, int joints) {
  const Ee2Params def{};
  const std::size_t base = Declarer<State>::offsetOf(member);
  d.integerAt("robot.ee2.joint", base + detail::fieldOffset(def, def.joint))
      .parameter()
      .description("The joint whose frame holds a second end-effector frame (1.." +
                   std::to_string(joints) + "; 0 = none)")
      .start(0);
  detail::declareFixedArray(d, base, def, def.xyz, "robot.ee2.xyz", "m",
                            "Position of the second end-effector frame in joint robot.ee2.joint's");
  detail::declareFixedArray(d, base, def, def.rpy, "robot.ee2.rpy", "rad",
                            "Roll, pitch, yaw of the second end-effector frame in joint "
                            "robot.ee2.joint's (R = Rx Ry Rz)");
  d.displayUnit("robot.ee2.rpy", "deg");
}

/// The robot with ee2 as its end-effector and no payload: the dynamics core's model of the
/// second end-effector's kinematics (its oMee, nu, J, dJ). Throws Error naming robot.ee2.joint
/// if it is not a joint (1..nj); call it only for ee2.joint != 0.
inline ff::dyn::Model ee2Model(const ff::dyn::RobotParams& robot, const Ee2Params& ee2) {
  if (ee2.joint < 1 || ee2.joint > robot.nj)
    throw Error("parameter robot.ee2.joint: " + std::to_string(ee2.joint) +
                " is not a joint (0 = none, 1.." + std::to_string(robot.nj) + " = the joints)");
  ff::dyn::RobotParams r = robot;
  r.eeJoint = ee2.joint;
  r.eeXyz = ee2.xyz;
  r.eeRpy = ee2.rpy;
  try {
    return ff::dyn::buildModel(r);
  } catch (const std::invalid_argument& e) {
    throw Error(std::string("parameter robot.ee2: ") + e.what());
  }
}

/// The variable a tree message of the dynamics core names (ff::dyn::buildTreeModel: "joint 8:
/// parent 9 does not exist (...)", "ee joint 10 does not exist (...)"), with the message:
/// "robot.joint[8].parent: parent 9 does not exist (...)"; "" for any other message.
inline std::string treeParameterName(const std::string& message) {
  if (message.rfind("ee joint ", 0) == 0) return "robot.ee.joint: " + message;
  if (message.rfind("joint ", 0) != 0) return "";
  const std::size_t colon = message.find(": parent ");
  const std::string digits = message.substr(6, colon == std::string::npos ? 0 : colon - 6);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return "";
  return "robot.joint[" + digits + "].parent" + message.substr(colon);
}

/// Checks the tree of `robot` (its joint count, parents and ee joint) with the dynamics core's
/// own checks, and nothing else of it: at instantiation, where a parameters file's start values
/// arrive (the rest of the robot is checked with the model, at initialization). Throws
/// Error("parameter robot.joint[8].parent: parent 9 does not exist ...").
inline void validateTree(const ff::dyn::RobotParams& robot) {
  ff::dyn::RobotParams tree;  // the defaults: every other number physical
  tree.nj = robot.nj;
  tree.parent = robot.parent;
  tree.eeJoint = robot.eeJoint;
  try {
    ff::dyn::validate(tree);
  } catch (const std::invalid_argument& e) {
    const std::string named = treeParameterName(e.what());
    throw Error("parameter " + (named.empty() ? std::string(e.what()) : named));
  }
}

/// Declares target.mass, target.com[1..3], target.inertia[1..6] for the TargetParams member.
template <class State>
void declareTargetParameters(Declarer<State>& d, ff::dyn::TargetParams State::* member) {
  const ff::dyn::TargetParams def{};
  const std::size_t base = Declarer<State>::offsetOf(member);
  detail::declareFixedScalar(d, base, def, def.mass, "target.mass", "kg", "Target mass");
  detail::declareFixedArray(d, base, def, def.com, "target.com", "m",
                            "Target CoM in the end-effector frame");
  detail::declareFixedArray(
      d, base, def, def.inertia, "target.inertia", "kg.m2",
      std::string("Target inertia ") + detail::inertiaDescription() + " (end-effector axes)");
}

}  // namespace ff::fmi
