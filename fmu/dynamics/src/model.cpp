// The robot model of DESIGN §2: defaults, validation (errors name the field) and the build of
// the constant Model from the parameters.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "freefloat/dynamics/api.hpp"

namespace ff::dyn {
namespace {

constexpr double kDeg = M_PI / 180.0;

[[noreturn]] void bad(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

std::string indexed(const char* name, int i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

template <std::size_t N>
void checkFinite(const std::string& field, const std::array<double, N>& x) {
  for (std::size_t i = 0; i < N; ++i)
    if (!std::isfinite(x[i])) bad(field, "component " + std::to_string(i) + " is not finite");
}

/// (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) -> symmetric tensor.
Mat3 tensor(const std::array<double, 6>& I) {
  Mat3 T;
  T << I[0], I[3], I[5], I[3], I[1], I[4], I[5], I[4], I[2];
  return T;
}

/// Names of the three fields of one body, as they appear in the error messages.
struct BodyFields {
  std::string mass, com, inertia;
};
/// A value in a message: 12 significant digits (std::to_string prints 1e308 with 309 digits
/// and -1e-9 as -0.000000).
std::string num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", x);
  return text;
}

/// Mass and inertia about the CoM of one body. A rigid body has principal moments that are
/// positive (zero allowed only where allowZero, for a payload that may be absent) and satisfy
/// the triangle inequality; the tolerance admits rounding of parameters given to ~1e-12.
void checkBody(const BodyFields& f, double mass, const std::array<double, 3>& com,
               const std::array<double, 6>& inertia, bool allowZero) {
  if (!std::isfinite(mass) || mass < 0.0 || (!allowZero && mass == 0.0))
    bad(f.mass,
        std::string("must be ") + (allowZero ? ">= 0" : "> 0") + " and finite, got " + num(mass));
  checkFinite(f.com, com);
  checkFinite(f.inertia, inertia);
  const Vec3 l = Eigen::SelfAdjointEigenSolver<Mat3>(tensor(inertia)).eigenvalues();  // ascending
  const double tol = 1e-12 * std::max(1.0, l.cwiseAbs().maxCoeff());
  if (l[0] < -tol || (!allowZero && l[0] <= 0.0))
    bad(f.inertia, std::string("must be positive ") + (allowZero ? "semi-" : "") +
                       "definite, smallest principal moment " + num(l[0]));
  if (l[0] + l[1] < l[2] - tol)
    bad(f.inertia, "violates the triangle inequality (principal moments " + num(l[0]) + ", " +
                       num(l[1]) + ", " + num(l[2]) + ")");
}

Vec10 bodyPi(double mass, const std::array<double, 3>& com, const std::array<double, 6>& I) {
  return inertiaParameters(mass, Vec3(com[0], com[1], com[2]), tensor(I));
}

SE3 placement(const std::array<double, 3>& xyz, const std::array<double, 3>& rpy) {
  SE3 M;
  M.R = rpyToRotation(Vec3(rpy[0], rpy[1], rpy[2]));
  M.p = Vec3(xyz[0], xyz[1], xyz[2]);
  return M;
}

/// The tree checks of buildTreeModel and validate(RobotParams), one line each naming the joint.
/// Joints are numbered parents first (depth first, as Pinocchio's buildModelFromUrdf numbers
/// them), so a loop always shows as a parent that is not before its child.
void checkTree(int nj, const int* parent, int eeJoint) {
  if (nj > kMaxJoints)
    throw std::invalid_argument(std::to_string(kMaxJoints) + " joints at most, got " +
                                std::to_string(nj));
  for (int i = 1; i <= nj; ++i) {
    const int p = parent[i - 1];
    if (p >= 0 && p < i) continue;
    const std::string before = i == 1   ? "joint 1 is the first"
                               : i == 2 ? "1 = the joint before it"
                                        : "1.." + std::to_string(i - 1) + " = the joints before it";
    throw std::invalid_argument("joint " + std::to_string(i) + ": parent " + std::to_string(p) +
                                " does not exist (0 = the base, " + before + ")");
  }
  if (eeJoint < 1 || eeJoint > nj)
    throw std::invalid_argument("ee joint " + std::to_string(eeJoint) + " does not exist (1.." +
                                std::to_string(nj) + " = the joints)");
}

}  // namespace

RobotParams::RobotParams() {
  // DESIGN §2 table (rpy in degrees there).
  constexpr int kJoints = kChapterJoints;
  const double rollDeg[kJoints] = {0, -90, 90, -90, 90, -90, 90};
  const std::array<std::array<double, 3>, kJoints> xyz{{{0.3, 0, 0.5},
                                                        {0, 0, 0.3},
                                                        {0, -0.4, 0},
                                                        {0, 0, 0.4},
                                                        {0, -0.2, 0},
                                                        {0, 0, 0.2},
                                                        {0, 0, 0}}};
  const std::array<std::array<double, 3>, kJoints> com{{{0, 0, 0.15},
                                                        {0, -0.2, 0},
                                                        {0, 0, 0.2},
                                                        {0, -0.1, 0},
                                                        {0, 0, 0.1},
                                                        {0, 0, 0},
                                                        {0, 0, 0.075}}};
  for (int i = 0; i < kJoints; ++i) {
    linkMass[i] = 3.3;
    linkCom[i] = com[i];
    linkInertia[i] = {0.0056, 0.0056, 0.0056, 0, 0, 0};
    jointXyz[i] = xyz[i];
    jointRpy[i] = {rollDeg[i] * kDeg, 0, 0};
  }
  for (int i = 0; i < kMaxJoints; ++i) parent[i] = i;
  for (int i = kJoints; i < kMaxJoints; ++i) {
    linkMass[i] = linkMass[kJoints - 1];
    linkCom[i] = linkCom[kJoints - 1];
    linkInertia[i] = linkInertia[kJoints - 1];
    jointXyz[i] = {0, 0, 0};
    jointRpy[i] = {0, 0, 0};
  }
}

Vec10 TargetParams::pi() const { return bodyPi(mass, com, inertia); }

std::array<double, kMaxJoints> defaultQ0() {
  const double deg[7] = {9, -122, -63, 81, 69, 46, 72};
  std::array<double, kMaxJoints> q{};
  for (int i = 0; i < 7; ++i) q[i] = deg[i] * kDeg;
  return q;
}

void validate(const RobotParams& r) {
  if (r.nj > kMaxJoints) checkTree(r.nj, r.parent.data(), r.nj);  // "24 joints at most, got n"
  if (r.nj < 1)
    bad("RobotParams.nj",
        std::to_string(r.nj) + " joints, expected 1 to " + std::to_string(kMaxJoints));
  // eeJoint 0 means the last joint; anything else out of 1..nj is named as it was given
  if (r.eeJoint < 0 || r.eeJoint > r.nj)
    throw std::invalid_argument("ee joint " + std::to_string(r.eeJoint) + " does not exist (1.." +
                                std::to_string(r.nj) + " = the joints, 0 = the last)");
  checkTree(r.nj, r.parent.data(), r.eeJoint == 0 ? r.nj : r.eeJoint);
  checkBody({"RobotParams.baseMass", "RobotParams.baseCom", "RobotParams.baseInertia"}, r.baseMass,
            r.baseCom, r.baseInertia, false);
  for (int i = 0; i < r.nj; ++i) {
    // e.g. "RobotParams.linkMass[2] (link 3): must be > 0 and finite, got -1"
    const std::string link = " (link " + std::to_string(i + 1) + ")";
    checkBody({indexed("RobotParams.linkMass", i) + link, indexed("RobotParams.linkCom", i) + link,
               indexed("RobotParams.linkInertia", i) + link},
              r.linkMass[i], r.linkCom[i], r.linkInertia[i], false);
    checkFinite(indexed("RobotParams.jointXyz", i) + link, r.jointXyz[i]);
    checkFinite(indexed("RobotParams.jointRpy", i) + link, r.jointRpy[i]);
  }
  checkFinite("RobotParams.eeXyz", r.eeXyz);
  checkFinite("RobotParams.eeRpy", r.eeRpy);
}

void validate(const TargetParams& t) {
  checkBody({"TargetParams.mass", "TargetParams.com", "TargetParams.inertia"}, t.mass, t.com,
            t.inertia, true);
}

Model buildTreeModel(const Vec10& basePi, const std::vector<int>& parent,
                     const std::vector<SE3>& jointPlacement, const std::vector<Vec10>& linkPi,
                     int eeJoint, const SE3& eePlacement, const Vec10& payloadPi) {
  if (jointPlacement.size() != linkPi.size() || parent.size() != linkPi.size())
    bad("buildTreeModel", "parent has " + std::to_string(parent.size()) +
                              " entries, jointPlacement has " +
                              std::to_string(jointPlacement.size()) + ", linkPi has " +
                              std::to_string(linkPi.size()));
  // the capacity of VecX and MatX, the parents, the ee joint
  checkTree(static_cast<int>(linkPi.size()), parent.data(), eeJoint);
  const auto finite = [](const auto& x) { return x.allFinite(); };
  if (!finite(basePi)) bad("buildTreeModel: basePi", "not finite");
  if (!finite(payloadPi)) bad("buildTreeModel: payloadPi", "not finite");
  if (!finite(eePlacement.R) || !finite(eePlacement.p))
    bad("buildTreeModel: eePlacement", "not finite");
  for (std::size_t i = 0; i < linkPi.size(); ++i) {
    if (!finite(linkPi[i])) bad(indexed("buildTreeModel: linkPi", int(i)), "not finite");
    if (!finite(jointPlacement[i].R) || !finite(jointPlacement[i].p))
      bad(indexed("buildTreeModel: jointPlacement", int(i)), "not finite");
  }
  Model m;
  m.nj = static_cast<int>(linkPi.size());
  m.nv = 6 + m.nj;
  m.basePi = basePi;
  m.parent = parent;
  m.jointPlacement = jointPlacement;
  m.linkPi = linkPi;
  m.eeJoint = eeJoint;
  m.eeChain.assign(m.nj, 0);
  for (int k = eeJoint; k > 0; k = parent[k - 1]) m.eeChain[k - 1] = 1;
  m.eePlacement = eePlacement;
  m.payloadPi = payloadPi;
  return m;
}

Model buildChainModel(const Vec10& basePi, const std::vector<SE3>& jointPlacement,
                      const std::vector<Vec10>& linkPi, const SE3& eePlacement,
                      const Vec10& payloadPi) {
  if (jointPlacement.size() != linkPi.size())
    bad("buildChainModel", "jointPlacement has " + std::to_string(jointPlacement.size()) +
                               " entries, linkPi has " + std::to_string(linkPi.size()));
  std::vector<int> parent(linkPi.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  return buildTreeModel(basePi, parent, jointPlacement, linkPi, static_cast<int>(linkPi.size()),
                        eePlacement, payloadPi);
}

Model buildModel(const RobotParams& r) {
  validate(r);
  std::vector<SE3> placements;
  std::vector<Vec10> links;
  for (int i = 0; i < r.nj; ++i) {
    placements.push_back(placement(r.jointXyz[i], r.jointRpy[i]));
    links.push_back(bodyPi(r.linkMass[i], r.linkCom[i], r.linkInertia[i]));
  }
  const std::vector<int> parent(r.parent.begin(), r.parent.begin() + r.nj);
  return buildTreeModel(bodyPi(r.baseMass, r.baseCom, r.baseInertia), parent, placements, links,
                        r.eeJoint == 0 ? r.nj : r.eeJoint, placement(r.eeXyz, r.eeRpy));
}

Model buildModel(const RobotParams& robot, const TargetParams& target) {
  validate(target);
  Model m = buildModel(robot);
  m.payloadPi = target.pi();
  return m;
}

}  // namespace ff::dyn
