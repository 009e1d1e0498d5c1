// The shared robot/target parameter block: names, order, units, defaults and that each
// variable's offset addresses the RobotParams/TargetParams field it names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "freefloat/robot_fmi/robot_parameters.hpp"
#include "table.hpp"

namespace {

using namespace ff::fmi;

struct RobotState {
  double before = 0;
  ff::dyn::RobotParams robot;
  int flag = 0;
  ff::dyn::TargetParams target;
};

ModelDescription describe(int joints = 7) {
  ModelDescription md;
  md.modelName = "robot_probe";
  Declarer<RobotState> d(md);
  d.real("before", &RobotState::before).parameter().unit("m").start(0.0);
  declareRobotParameters(d, &RobotState::robot, joints);
  declareTargetParameters(d, &RobotState::target);
  return md;
}

double readAt(const RobotState& s, const Variable& v) {
  double x;
  std::memcpy(&x, reinterpret_cast<const char*>(&s) + v.offset, sizeof x);
  return x;
}

TEST(RobotParameters, NamesCountsAndValidity) {
  const ModelDescription md = describe();
  // robot.joints, base 1+3+6, links 7*(1+3+6), joints 7*(3+3), ee 3+3, the tree 7+1 (parents,
  // ee joint), target 1+3+6, "before"
  EXPECT_EQ(md.variables.size(), 1u + 1 + 10 + 70 + 42 + 6 + 8 + 10);
  EXPECT_NO_THROW(validateDescription(md));
  EXPECT_EQ(md.joints, 7);
  const Variable& joints = md.find("robot.joints");
  EXPECT_EQ(joints.valueReference, 1u);
  EXPECT_EQ(joints.type, Type::Integer);
  EXPECT_EQ(joints.causality, Causality::Local);
  EXPECT_EQ(joints.variability, Variability::Constant);
  EXPECT_EQ(joints.start, 7.0);
  EXPECT_EQ(md.variables[2].name, "robot.base.mass");
  EXPECT_EQ(md.find("robot.link[7].inertia[6]").unit, "kg.m2");
  EXPECT_EQ(md.find("robot.joint[3].rpy[1]").displayUnit, "deg");
  EXPECT_EQ(md.find("robot.joint[3].xyz[1]").displayUnit, "");
  EXPECT_EQ(md.find("robot.ee.rpy[3]").displayUnit, "deg");
  EXPECT_EQ(md.find("target.com[3]").unit, "m");
  // The tree (DESIGN §18): Integer parameters, the serial chain by default.
  for (int i = 1; i <= 7; ++i) {
    const Variable& parent = md.find("robot.joint[" + std::to_string(i) + "].parent");
    EXPECT_EQ(parent.type, Type::Integer);
    EXPECT_EQ(parent.start, i - 1.0);
    EXPECT_EQ(parent.description, "Parent of joint " + std::to_string(i) + " (0 = the base)");
    EXPECT_NE(md.find("robot.joint[" + std::to_string(i) + "].xyz[1]")
                  .description.find("in its parent's frame"),
              std::string::npos);
  }
  EXPECT_EQ(md.find("robot.ee.joint").type, Type::Integer);
  EXPECT_EQ(md.find("robot.ee.joint").start, 7.0);
  for (const auto& v : md.variables) {
    if (v.name == "robot.joints") continue;
    EXPECT_EQ(v.causality, Causality::Parameter) << v.name;
    EXPECT_EQ(v.variability, Variability::Fixed) << v.name;
  }
}

TEST(RobotParameters, StartsAreTheDefaultsAndOffsetsAddressTheFields) {
  const ModelDescription md = describe();
  RobotState s;
  // Distinct values in every field the table covers, then read them back through the table.
  s.robot.baseMass = 1;
  s.robot.linkCom[4][1] = 2;
  s.robot.jointRpy[6][2] = 3;
  s.robot.eeXyz[2] = 4;
  s.robot.linkInertia[0][5] = 5;
  s.target.inertia[3] = 6;
  s.target.mass = 7;
  s.robot.parent[5] = 2;
  s.robot.eeJoint = 6;
  const auto readInt = [&s](const Variable& v) {
    int k;
    std::memcpy(&k, reinterpret_cast<const char*>(&s) + v.offset, sizeof k);
    return k;
  };
  EXPECT_EQ(readInt(md.find("robot.joint[6].parent")), 2);
  EXPECT_EQ(readInt(md.find("robot.ee.joint")), 6);
  EXPECT_EQ(readAt(s, md.find("robot.base.mass")), 1);
  EXPECT_EQ(readAt(s, md.find("robot.link[5].com[2]")), 2);
  EXPECT_EQ(readAt(s, md.find("robot.joint[7].rpy[3]")), 3);
  EXPECT_EQ(readAt(s, md.find("robot.ee.xyz[3]")), 4);
  EXPECT_EQ(readAt(s, md.find("robot.link[1].inertia[6]")), 5);
  EXPECT_EQ(readAt(s, md.find("target.inertia[4]")), 6);
  EXPECT_EQ(readAt(s, md.find("target.mass")), 7);
  // Start values are the RobotParams/TargetParams defaults (DESIGN §2).
  const ff::dyn::RobotParams def;
  EXPECT_EQ(md.find("robot.base.inertia[2]").start, 20.0);
  EXPECT_EQ(md.find("robot.link[3].mass").start, def.linkMass[2]);
  EXPECT_EQ(md.find("robot.joint[2].rpy[1]").start, def.jointRpy[1][0]);
  EXPECT_EQ(md.find("robot.joint[1].xyz[1]").start, 0.3);
  EXPECT_EQ(md.find("robot.ee.xyz[3]").start, 0.15);
  EXPECT_EQ(md.find("target.com[3]").start, 0.5);
  EXPECT_EQ(md.find("target.mass").start, 87.5);
}

// A robot of n joints: n links and joints, robot.joints = n (its offset addresses nj), the
// ee joint's start n; a count outside 1..kMaxJoints is refused.
TEST(RobotParameters, AnyJointCount) {
  for (int n : {1, 6, 7, 12, ff::dyn::kMaxJoints}) {
    const ModelDescription md = describe(n);
    SCOPED_TRACE(n);
    EXPECT_EQ(md.variables.size(), 1u + 1 + 10 + 10u * n + 6u * n + 6 + (n + 1u) + 10);
    EXPECT_NO_THROW(validateDescription(md));
    EXPECT_EQ(md.joints, n);
    EXPECT_EQ(md.find("robot.joints").start, n);
    const std::string last = std::to_string(n);
    EXPECT_NO_THROW(md.find("robot.link[" + last + "].inertia[6]"));
    EXPECT_THROW(md.find("robot.link[" + std::to_string(n + 1) + "].mass"), std::out_of_range);
    EXPECT_EQ(md.find("robot.ee.joint").start, n);
    EXPECT_NE(md.find("robot.ee.joint").description.find("1.." + last), std::string::npos);
    EXPECT_EQ(md.find("robot.joint[" + last + "].parent").start, n - 1.0);
    RobotState s;
    s.robot.nj = -5;
    int read = 0;
    std::memcpy(&read, reinterpret_cast<const char*>(&s) + md.find("robot.joints").offset,
                sizeof read);
    EXPECT_EQ(read, -5);
    s.robot.jointXyz[n - 1][0] = 9;
    EXPECT_EQ(readAt(s, md.find("robot.joint[" + last + "].xyz[1]")), 9);
  }
  EXPECT_THROW(describe(0), std::logic_error);
  EXPECT_THROW(describe(ff::dyn::kMaxJoints + 1), std::logic_error);
}

}  // namespace
