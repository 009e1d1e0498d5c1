// The model of DESIGN §2: its reference values at q0, parameter validation (the error names the
// field), and size checks on every entry point.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <functional>
#include <string>

#include "helpers.hpp"

using namespace ff::dyn;
using ff::dyn::test::defaultModel;
using ff::dyn::test::q0;

namespace {

/// The call throws std::invalid_argument whose message contains every fragment.
void expectInvalid(const std::function<void()>& f, std::initializer_list<const char*> parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    for (const char* p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "message '" << e.what() << "' lacks '" << p << "'";
  }
}

}  // namespace

// DESIGN §2 prints 6 decimals (5 for some H_e entries, 3 for the condition number): the
// tolerances are half a unit of the last printed digit.
TEST(Model, ReferenceValuesAtQ0) {
  const Model m = defaultModel(true);
  Data d(m);
  forwardKinematics(m, d, Vec3::Zero(), Quat::Identity(), q0());
  EXPECT_LT((d.oMee.p - Vec3(-0.507806, -0.536343, 0.624681)).cwiseAbs().maxCoeff(), 5e-7);
  Quat Q(d.oMee.R);
  if (Q.w() < 0) Q.coeffs() *= -1;  // q and -q are the same attitude
  EXPECT_LT((Q.coeffs() - Eigen::Vector4d(-0.116381, -0.232860, 0.946082, 0.192773))
                .cwiseAbs()
                .maxCoeff(),
            5e-7);  // Eigen stores (x, y, z, w)
  const Vec3 targetCom = d.oMee.R * Vec3(0, 0, 0.5) + d.oMee.p;
  EXPECT_LT((targetCom - Vec3(-0.662800, -0.734212, 1.056913)).cwiseAbs().maxCoeff(), 5e-7);
  crba(m, d);
  EXPECT_NEAR(d.M(0, 0), 250.6, 1e-12);  // total mass
}

TEST(Model, RobotOnlyInvertedChainReferenceValues) {
  const Model m = defaultModel(false);
  Data d(m);
  forwardKinematics(m, d, Vec3::Zero(), Quat::Identity(), q0());
  const VecX v = VecX::Zero(m.nv);
  crba(m, d);
  coriolisMatrix(m, d, v);
  computeJacobianTimeVariation(m, d, v);
  invertedChain(m, d);
  const auto He = d.Hp.topLeftCorner<6, 6>();
  const double diag[6] = {163.1, 163.1, 163.1, 152.22619, 142.872444, 41.51224};
  const double dtol[6] = {5e-12, 5e-12, 5e-12, 5e-6, 5e-7, 5e-6};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(He(i, i), diag[i], dtol[i]) << "H_e(" << i << ")";
  EXPECT_NEAR(He(0, 4), -133.897867, 5e-7);
  EXPECT_NEAR(He(0, 5), 47.660855, 5e-7);
  EXPECT_NEAR(He(3, 4), -8.580857, 5e-7);
  const double row[7] = {17.596266, -87.058522, 42.836267, -37.813876,
                         41.927925, 33.893097,  -47.660855};
  const MatX Hem = d.Hp.topRightCorner(6, 7);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(Hem(0, j), row[j], 5e-7) << "H_em(0," << j << ")";
  const Eigen::JacobiSVD<MatX> svd(Hem);
  EXPECT_NEAR(svd.singularValues()(0) / svd.singularValues()(5), 35.716, 5e-4);
}

TEST(Model, DefaultsOfDesign) {
  const RobotParams r;
  EXPECT_DOUBLE_EQ(r.baseMass, 140.0);
  EXPECT_DOUBLE_EQ(r.linkMass[6], 3.3);
  EXPECT_NEAR(r.jointRpy[1][0], -M_PI / 2, 1e-15);
  EXPECT_NEAR(defaultQ0()[1], -122.0 * M_PI / 180.0, 1e-15);
  const Model m = buildModel(r);
  EXPECT_EQ(m.nj, 7);
  EXPECT_EQ(m.nv, 13);
  EXPECT_TRUE(m.payloadPi.isZero(0));
  EXPECT_DOUBLE_EQ(buildModel(r, TargetParams()).payloadPi[0], 87.5);
}

TEST(Model, InvalidRobotParametersNameTheField) {
  RobotParams r;
  r.linkMass[2] = -1.0;
  expectInvalid([&] { buildModel(r); }, {"RobotParams.linkMass[2]", "link 3", "> 0"});
  r = RobotParams();
  r.baseMass = std::nan("");
  expectInvalid([&] { validate(r); }, {"RobotParams.baseMass"});
  r = RobotParams();
  r.linkInertia[4] = {1.0, 1.0, 3.0, 0, 0, 0};  // 1 + 1 < 3
  expectInvalid([&] { buildModel(r); }, {"RobotParams.linkInertia[4]", "triangle"});
  r = RobotParams();
  r.baseInertia = {1.0, 1.0, 1.0, 2.0, 0, 0};  // eigenvalue -1
  expectInvalid([&] { buildModel(r); }, {"RobotParams.baseInertia", "positive definite"});
  r = RobotParams();
  r.jointXyz[0][1] = INFINITY;
  expectInvalid([&] { buildModel(r); }, {"RobotParams.jointXyz[0]", "not finite"});
  r = RobotParams();
  r.eeRpy[2] = NAN;
  expectInvalid([&] { buildModel(r); }, {"RobotParams.eeRpy"});
}

TEST(Model, InvalidTargetParametersNameTheField) {
  TargetParams t;
  t.mass = -2.0;
  expectInvalid([&] { buildModel(RobotParams(), t); }, {"TargetParams.mass", ">= 0"});
  t = TargetParams();
  t.com[0] = NAN;
  expectInvalid([&] { validate(t); }, {"TargetParams.com"});
  t = TargetParams();
  t.inertia = {1.0, 1.0, -1.0, 0, 0, 0};
  expectInvalid([&] { validate(t); }, {"TargetParams.inertia"});
  // an absent target (all zero) is valid
  t.mass = 0, t.inertia = {0, 0, 0, 0, 0, 0};
  EXPECT_NO_THROW(validate(t));
}

TEST(Model, ChainOfAnyLengthAndItsChecks) {
  const Vec10 pi = inertiaParameters(1.0, Vec3(0.1, 0, 0), Mat3::Identity());
  const Model m = buildChainModel(pi, std::vector<SE3>(3), std::vector<Vec10>(3, pi), SE3());
  EXPECT_EQ(m.nj, 3);
  EXPECT_EQ(m.nv, 9);
  expectInvalid([&] { buildChainModel(pi, std::vector<SE3>(2), std::vector<Vec10>(3, pi), SE3()); },
                {"jointPlacement has 2", "linkPi has 3"});
  std::vector<Vec10> links(3, pi);
  links[1][0] = NAN;
  expectInvalid([&] { buildChainModel(pi, std::vector<SE3>(3), links, SE3()); }, {"linkPi[1]"});
  Model broken = m;
  broken.linkPi.pop_back();
  expectInvalid([&] { Data d(broken); }, {"inconsistent Model"});
  // the largest chain the fixed-capacity vectors hold, and one more joint refused
  const int most = ff::dyn::kMaxJoints;
  const Model longest =
      buildChainModel(pi, std::vector<SE3>(most), std::vector<Vec10>(most, pi), SE3());
  EXPECT_NO_THROW(Data d(longest));
  expectInvalid(
      [&] {
        buildChainModel(pi, std::vector<SE3>(most + 1), std::vector<Vec10>(most + 1, pi), SE3());
      },
      {"24 joints at most, got 25"});
}

// A tree: its parents, its ee chain, and the trees refused in one line naming the joint.
TEST(Model, TreeParentsEeChainAndChecks) {
  const Vec10 pi = inertiaParameters(1.0, Vec3(0.1, 0, 0), Mat3::Identity());
  const std::vector<int> parent{0, 1, 2, 1, 4, 0, 6};  // two branches off joint 1, an arm
  const auto tree = [&](const std::vector<int>& p, int ee) {
    return buildTreeModel(pi, p, std::vector<SE3>(p.size()), std::vector<Vec10>(p.size(), pi), ee,
                          SE3());
  };
  const Model m = tree(parent, 5);
  EXPECT_EQ(m.parent, parent);
  EXPECT_EQ(m.eeJoint, 5);
  EXPECT_EQ(m.eeChain, (std::vector<char>{1, 0, 0, 1, 1, 0, 0}));
  EXPECT_EQ(tree(parent, 7).eeChain, (std::vector<char>{0, 0, 0, 0, 0, 1, 1}));
  const Model chain = buildChainModel(pi, std::vector<SE3>(3), std::vector<Vec10>(3, pi), SE3());
  EXPECT_EQ(chain.parent, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(chain.eeJoint, 3);
  EXPECT_EQ(chain.eeChain, (std::vector<char>(3, 1)));
  const auto message = [&](const std::vector<int>& p, int ee) {
    try {
      tree(p, ee);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({0, 1, 2, 3, 9}, 5),
            "joint 5: parent 9 does not exist (0 = the base, 1..4 = the joints before it)");
  EXPECT_EQ(message({0, 3, 1}, 3),  // a loop 2 -> 3 -> 1: joint 2's parent is not before it
            "joint 2: parent 3 does not exist (0 = the base, 1 = the joint before it)");
  EXPECT_EQ(message(std::vector<int>(30, 0), 1), "24 joints at most, got 30");
  EXPECT_EQ(message(parent, 0), "ee joint 0 does not exist (1..7 = the joints)");
  EXPECT_EQ(message(parent, 8), "ee joint 8 does not exist (1..7 = the joints)");
  // RobotParams: the same checks in validate and buildModel, eeJoint 0 meaning the last joint
  RobotParams r;
  EXPECT_EQ(buildModel(r).eeJoint, 7);
  r.parent[4] = 5;
  expectInvalid([&] { validate(r); }, {"joint 5: parent 5 does not exist"});
  expectInvalid([&] { buildModel(r); }, {"joint 5: parent 5 does not exist"});
  r.parent[4] = 0;
  r.eeJoint = 3;
  const Model branched = buildModel(r);
  EXPECT_EQ(branched.eeChain, (std::vector<char>{1, 1, 1, 0, 0, 0, 0}));
  r.eeJoint = 8;
  expectInvalid([&] { validate(r); },
                {"ee joint 8 does not exist (1..7 = the joints, 0 = the last)"});
  r.eeJoint = 0;
  r.nj = 25;
  expectInvalid([&] { validate(r); }, {"24 joints at most, got 25"});
}

TEST(Model, SizesAndFinitenessCheckedOnEntry) {
  const Model m = defaultModel(true);
  Data d(m);
  const Vec3 p = Vec3::Zero();
  expectInvalid([&] { forwardKinematics(m, d, p, Quat::Identity(), VecX::Zero(6)); },
                {"forwardKinematics", "q has size 6, expected 7"});
  expectInvalid([&] { forwardKinematics(m, d, p, Quat(0, 0, 0, 0), q0()); },
                {"forwardKinematics", "quaternion"});
  forwardKinematics(m, d, p, Quat::Identity(), q0());
  expectInvalid([&] { coriolisMatrix(m, d, VecX::Zero(12)); }, {"coriolisMatrix", "v has size 12"});
  VecX v = VecX::Zero(13);
  v[4] = NAN;
  expectInvalid([&] { nonLinearEffects(m, d, v); }, {"nonLinearEffects", "v[4] is not finite"});
  expectInvalid([&] { forwardDynamics(m, d, VecX::Zero(13), VecX::Zero(7)); },
                {"forwardDynamics", "tau has size 7, expected 13"});
  expectInvalid([&] { baseAccelerationFromJoints(m, d, VecX::Zero(13), VecX::Zero(13)); },
                {"baseAccelerationFromJoints", "qdd has size 13, expected 7"});
  expectInvalid([&] { eeAcceleration(m, d, VecX::Zero(3)); }, {"eeAcceleration", "vdot"});
  expectInvalid([&] { baseTwistFromEe(m, d, Vec6::Zero(), VecX::Zero(2)); },
                {"baseTwistFromEe", "qd has size 2"});
  const Model small = buildChainModel(m.basePi, {SE3()}, {m.linkPi[0]}, SE3());
  expectInvalid([&] { crba(small, d); }, {"crba", "Data was built for a model with 7 joints"});
}

// Data is built once and then copied or moved with its owner (an FMU's model object). Its LDLT
// workspaces must be in a defined state from the start: Eigen's size constructor leaves the
// ComputationInfo uninitialized, so copying or moving a fresh Data read an indeterminate enum
// (UndefinedBehaviorSanitizer, in the sanitizer build, reported it on every plant and
// controller exitInitializationMode). Here, in any build, the fresh factorizations must be
// usable: both report Success and solve with the identity they were primed with.
TEST(Data, FreshWorkspacesAreDefinedAndCopyable) {
  const Model model = defaultModel(true);
  const Data data(model);
  EXPECT_EQ(data.ws.ldlt.info(), Eigen::Success);
  EXPECT_EQ(data.ws.ldlt6.info(), Eigen::Success);
  Data copy = data;  // copy-constructs both LDLTs: reads every member
  Data moved(model);
  moved = std::move(copy);
  const VecX b = VecX::LinSpaced(model.nv, 1.0, 2.0);
  EXPECT_EQ(moved.ws.ldlt.solve(b), b);
  EXPECT_EQ(moved.ws.ldlt6.solve(Vec6::Ones()), Vec6::Ones());
}
