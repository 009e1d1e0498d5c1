#include <gtest/gtest.h>

#include <cmath>
#include <freefloat/fmi/model.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <string>

#include "plant_checks.hpp"

using namespace ff::plant;

namespace {

// The chapter's arm (the build's table; other counts: tests/py/test_robot_any_joints.py).
constexpr int kJoints = ff::dyn::RobotParams::kChapterJoints;

PlantState validState() {
  PlantState s{};
  s.baseQuat0[0] = 1.0;
  s.actuation = kAcceleration;
  s.servoGain = 1000.0;
  s.rtol = 1e-10;
  s.atol = 1e-12;
  for (int i = 0; i < kJoints; ++i) {
    s.effort[i] = 200.0;
    s.lower[i] = -6.0;
    s.upper[i] = 6.0;
  }
  return s;
}

/// The message of the ff::fmi::Error that validateParameters throws ("" if none).
std::string errorOf(const PlantState& s) {
  try {
    validateParameters(s);
  } catch (const ff::fmi::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PlantChecks, DefaultsAreValid) { EXPECT_EQ(errorOf(validState()), ""); }

TEST(PlantChecks, ErrorsNameTheFmiParameter) {
  struct Case {
    void (*spoil)(PlantState&);
    const char* name;
  };
  const Case cases[] = {
      {[](PlantState& s) { s.robot.baseMass = 0.0; }, "parameter robot.base.mass:"},
      {[](PlantState& s) { s.robot.linkMass[2] = -1.0; }, "parameter robot.link[3].mass:"},
      {[](PlantState& s) { s.robot.linkInertia[6] = {1, 1, -1, 0, 0, 0}; },
       "parameter robot.link[7].inertia:"},
      // Positive definite but l1 + l2 < l3: no rigid body has these principal moments.
      {[](PlantState& s) { s.robot.baseInertia = {1, 1, 3, 0, 0, 0}; },
       "parameter robot.base.inertia:"},
      {[](PlantState& s) { s.target.mass = -87.5; }, "parameter target.mass:"},
      {[](PlantState& s) { s.target.inertia = {1, 1, 5, 0, 0, 0}; }, "parameter target.inertia:"},
      {[](PlantState& s) {
         s.target.mass = 0.0;
         s.target.inertia = {1, 1, 1, 0, 0, 0};
       },
       "parameter target.inertia:"},
      {[](PlantState& s) { s.baseQuat0[0] = 0.0; }, "parameter base.quat0:"},
      {[](PlantState& s) { s.actuation = 4; }, "parameter actuation:"},
      {[](PlantState& s) {
         s.actuation = kServo;
         s.servoGain = 0.0;
       },
       "parameter servo.gain:"},
      {[](PlantState& s) { s.rtol = 0.0; }, "parameter rtol:"},
      {[](PlantState& s) { s.atol = -1e-9; }, "parameter atol:"},
      {[](PlantState& s) { s.limitsMode = 0; }, "parameter limits.mode:"},
      {[](PlantState& s) { s.effort[3] = 0.0; }, "parameter limits.effort[4]:"},
      {[](PlantState& s) { s.lower[6] = 7.0; }, "parameter limits.lower[7]:"},
      {[](PlantState& s) { s.upper[0] = NAN; }, "parameter limits.upper[1]:"},
  };
  for (const Case& c : cases) {
    PlantState s = validState();
    c.spoil(s);
    const std::string what = errorOf(s);
    EXPECT_EQ(what.rfind(c.name, 0), 0u) << "expected '" << c.name << "...', got '" << what << "'";
  }
}

TEST(PlantChecks, MessagesQuoteSmallValuesAsTheyAre) {
  // A tolerance is ~1e-10: fixed-point formatting ("-0.000000") would hide the bad value.
  PlantState s = validState();
  s.atol = -1e-9;
  const std::string what = errorOf(s);
  EXPECT_NE(what.find("got -1e-09"), std::string::npos) << what;
}

TEST(PlantChecks, NoTargetIsAllowed) {
  PlantState s = validState();
  s.target.mass = 0.0;
  s.target.inertia = {0, 0, 0, 0, 0, 0};
  EXPECT_EQ(errorOf(s), "");
}

TEST(PlantChecks, UnknownMessagesPassThrough) {
  EXPECT_EQ(toParameterName("something else: x"), "something else: x");
  EXPECT_EQ(toParameterName("RobotParams.jointRpy[0] (link 1): component 2 is not finite"),
            "robot.joint[1].rpy: component 2 is not finite");
}

// The tree (DESIGN §18): the core's messages name the joint; the FMU names the variable, and
// checks the tree alone at instantiation (ff::fmi::validateTree).
TEST(PlantChecks, TreeMessagesNameTheVariable) {
  EXPECT_EQ(toParameterName("joint 8: parent 9 does not exist (0 = the base, 1..7 = the joints "
                            "before it)"),
            "robot.joint[8].parent: parent 9 does not exist (0 = the base, 1..7 = the joints "
            "before it)");
  EXPECT_EQ(toParameterName("ee joint 10 does not exist (1..9 = the joints)"),
            "robot.ee.joint: ee joint 10 does not exist (1..9 = the joints)");
  EXPECT_EQ(ff::fmi::treeParameterName("joint x: parent 1"), "");
  PlantState s = validState();
  s.robot.parent[3] = 5;  // joint 4 on joint 5: not before it (a loop)
  std::string message;
  try {
    ff::fmi::validateTree(s.robot);
  } catch (const ff::fmi::Error& e) {
    message = e.what();
  }
  EXPECT_EQ(message.rfind("parameter robot.joint[4].parent: parent 5 does not exist", 0), 0u)
      << message;
  s.robot.parent[3] = 3;
  s.robot.linkMass[0] = -1.0;  // not the tree: left to the checks at initialization
  EXPECT_NO_THROW(ff::fmi::validateTree(s.robot));
  EXPECT_NE(errorOf(s), "");
}
