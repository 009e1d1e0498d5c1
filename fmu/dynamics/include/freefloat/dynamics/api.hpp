// FreeFloat dynamics core: the API every FMU uses. Eigen only, no FMI.
//
// Conventions (those of Pinocchio, so that it serves as the oracle):
// - A placement aMb = (R, p) maps coordinates of frame b into frame a: x_a = R x_b + p.
// - Motion vectors (twists) are (linear, angular); force vectors (wrenches) are (force, torque).
// - Generalized velocity v = (v_b, qd): v_b the base twist in base coordinates (linear velocity
//   of the base-frame origin and angular velocity, both in base axes), qd the joint rates.
//   Configuration: base position p_b (world), base attitude Q_b (unit quaternion w,x,y,z,
//   world <- base), joint angles q. Every revolute joint turns about its local z axis.
// - The end-effector (ee) body twist nu = (R_e^T pdot_e, R_e^T omega_e); its "acceleration"
//   a_e is the time derivative of those body components (Pinocchio's LOCAL frame acceleration).
// - Inertia parameters pi (10) in the order (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz)
//   about the body origin in body axes, h = m c, off-diagonals are tensor entries.
//   Note: Pinocchio's bodyRegressor/toDynamicParameters order is
//   (m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz).
//
// Sizes are checked on entry (std::invalid_argument with expected/got), and so is finiteness of
// the inputs. Algorithms taking Data do not allocate on the heap (except to build the message of
// an exception). The base quaternion is normalized on entry; one whose norm is not within 10% of
// 1 (or not finite) is rejected.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

namespace ff::dyn {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec10 = Eigen::Matrix<double, 10, 1>;
using Mat6x10 = Eigen::Matrix<double, 6, 10>;
/// The most joints a robot (a kinematic tree) has, and its generalized-velocity size (base
/// twist + joints). The
/// n-sized vectors and matrices below have this fixed capacity and a size set at run time: they
/// live inside their owner (no heap), so sizing a Data for any n up to kMaxJoints allocates
/// nothing per step, and copying one is a plain copy.
constexpr int kMaxJoints = 24;
constexpr int kMaxDofs = 6 + kMaxJoints;
using VecX = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDofs, 1>;
using MatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDofs, kMaxDofs>;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDofs>;
using Quat = Eigen::Quaterniond;

// ---------------------------------------------------------------- spatial algebra (spatial.cpp)
// The small operators are defined here, inline: the algorithms call them a few dozen times per
// evaluation, and a call that returns a 6 x 6 matrix by value costs as much as its arithmetic.
struct SE3 {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  SE3 operator*(const SE3& bMc) const;  ///< aMb * bMc = aMc
  SE3 inverse() const;
};
Mat3 skew(const Vec3& v);             ///< [v]x
Mat3 rpyToRotation(const Vec3& rpy);  ///< Rx(roll) Ry(pitch) Rz(yaw), radians
Mat6 actionMotion(const SE3& aMb);    ///< twist in b -> twist in a
Mat6 actionForce(const SE3& aMb);     ///< wrench in b -> wrench in a
Mat6 crossMotion(const Vec6& v);      ///< v x  (motion cross product matrix)
Mat6 crossForce(const Vec6& v);       ///< v x* = -(v x)^T

inline SE3 SE3::operator*(const SE3& bMc) const {
  SE3 aMc;
  aMc.R.noalias() = R * bMc.R;
  aMc.p.noalias() = R * bMc.p;
  aMc.p += p;
  return aMc;
}

inline SE3 SE3::inverse() const {
  SE3 bMa;
  bMa.R = R.transpose();
  bMa.p.noalias() = -(bMa.R * p);
  return bMa;
}

inline Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

inline Mat6 actionMotion(const SE3& aMb) {
  // (v, w)_a = (R v + p x R w, R w)
  Mat6 X;
  X.topLeftCorner<3, 3>() = aMb.R;
  X.topRightCorner<3, 3>().noalias() = skew(aMb.p) * aMb.R;
  X.bottomLeftCorner<3, 3>().setZero();
  X.bottomRightCorner<3, 3>() = aMb.R;
  return X;
}

inline Mat6 actionForce(const SE3& aMb) {
  // (f, n)_a = (R f, p x R f + R n) = actionMotion(aMb)^-T
  Mat6 X;
  X.topLeftCorner<3, 3>() = aMb.R;
  X.topRightCorner<3, 3>().setZero();
  X.bottomLeftCorner<3, 3>().noalias() = skew(aMb.p) * aMb.R;
  X.bottomRightCorner<3, 3>() = aMb.R;
  return X;
}

inline Mat6 crossMotion(const Vec6& v) {
  // v x m = (w x m_v + v x m_w, w x m_w)
  Mat6 X;
  const Mat3 W = skew(v.tail<3>());
  X.topLeftCorner<3, 3>() = W;
  X.topRightCorner<3, 3>() = skew(v.head<3>());
  X.bottomLeftCorner<3, 3>().setZero();
  X.bottomRightCorner<3, 3>() = W;
  return X;
}

inline Mat6 crossForce(const Vec6& v) {
  // v x* f = (w x f, w x n + v x f) = -(v x)^T
  Mat6 X;
  const Mat3 W = skew(v.tail<3>());
  X.topLeftCorner<3, 3>() = W;
  X.topRightCorner<3, 3>().setZero();
  X.bottomLeftCorner<3, 3>() = skew(v.head<3>());
  X.bottomRightCorner<3, 3>() = W;
  return X;
}

// ---------------------------------------------------------------- single rigid body (inertia.hpp)
/// pi from mass, CoM c and inertia about the CoM (body axes). No division by m anywhere.
Vec10 inertiaParameters(double mass, const Vec3& com, const Mat3& inertiaAboutCom);
/// M_t(pi) = [[m 1, -[h]x], [[h]x, I_O]] (6x6, body origin, body axes). Linear in pi.
Mat6 spatialInertia(const Vec10& pi);
/// C_t(v, pi) = (v x*) M_t + M_t (v x): skew-symmetric, C_t(v) v = v x* M_t v.
/// Not the target's block of the core's (Pinocchio's) C': that one is 1/2 C_t + 1/2 [M_t v]x̄
/// ([f]x̄ m = m x* f); both are skew and agree on v (see fmu/dynamics/README.md).
Mat6 inertiaCoriolis(const Vec6& v, const Vec10& pi);
/// Y(nu, eta, deta) pi = M_t(pi) deta + C_t(nu, pi) eta   (adaptation regressor, 6x10).
Mat6x10 regressorY(const Vec6& nu, const Vec6& eta, const Vec6& deta);
/// W(nu, a) pi = M_t(pi) a + nu x* M_t(pi) nu   (F/T regressor, 6x10).
Mat6x10 regressorW(const Vec6& nu, const Vec6& a);

// ---------------------------------------------------------------- model (model.hpp)
/// Every number of DESIGN §2 as plain data; defaults are the DESIGN §2 values (angles in rad).
/// Inertia arrays are (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the body's CoM, body axes.
struct RobotParams {
  static constexpr int kChapterJoints = 7;  ///< the chapter's arm
  /// Joints in use (1 .. kMaxJoints); the arrays below hold kMaxJoints, entries from nj on
  /// are not used. A robot FMU sets it from its table (the constant `robot.joints`).
  int nj = kChapterJoints;
  double baseMass = 140.0;
  std::array<double, 3> baseCom{0, 0, 0};
  std::array<double, 6> baseInertia{18, 20, 22, 0, 0, 0};
  std::array<double, kMaxJoints> linkMass;                    ///< 3.3 each
  std::array<std::array<double, 3>, kMaxJoints> linkCom;      ///< in joint i's frame
  std::array<std::array<double, 6>, kMaxJoints> linkInertia;  ///< 0.0056 diagonal
  std::array<std::array<double, 3>, kMaxJoints> jointXyz;     ///< in the parent joint's frame
  std::array<std::array<double, 3>, kMaxJoints> jointRpy;     ///< rad
  /// parent[i]: the number (1-based) of joint i+1's parent joint, 0 = the base; parents come
  /// before their children (depth first, as Pinocchio's buildModelFromUrdf numbers them).
  /// Default parent[i] = i: the serial chain.
  std::array<int, kMaxJoints> parent;
  /// The joint (1..nj) whose frame holds the end-effector frame (eeXyz, eeRpy); 0 = nj.
  int eeJoint = 0;
  std::array<double, 3> eeXyz{0, 0, 0.15};  ///< in joint eeJoint's frame
  std::array<double, 3> eeRpy{0, 0, 0};
  /// The DESIGN §2 defaults for joints 1..7; joints 8..kMaxJoints (used by an arm of more
  /// joints) default to link 7's body and an identity placement, so every entry is physical.
  RobotParams();
};
/// True target of DESIGN §2 (plant default): mass 87.5, CoM (0,0,0.5) in ee frame, inertia
/// about its CoM diag(11.25, 12.5, 12.5).
struct TargetParams {
  double mass = 87.5;
  std::array<double, 3> com{0, 0, 0.5};
  std::array<double, 6> inertia{11.25, 12.5, 12.5, 0, 0, 0};
  Vec10 pi() const;  ///< (87.5, 0, 0, 43.75, 33.125, 34.375, 12.5, 0, 0, 0) for the default
};
/// Default initial joint angles q0 (rad) of DESIGN §2 (joints 8..kMaxJoints: 0).
std::array<double, kMaxJoints> defaultQ0();

/// Constant model of a kinematic tree of n revolute (z) joints on a free-floating base (a serial
/// chain is the tree with parent[i-1] = i-1), with an optional payload rigidly fixed to the
/// end-effector (the grasped target), i.e. to the body of joint eeJoint.
struct Model {
  int nj = 0;                       ///< number of joints
  int nv = 0;                       ///< 6 + nj
  Vec10 basePi;                     ///< base inertia parameters about the base origin
  std::vector<int> parent;          ///< parent[i-1] of joint i: 0 = the base, else 1..i-1
  std::vector<SE3> jointPlacement;  ///< parent-joint frame (base frame for parent 0) M joint i
  std::vector<Vec10> linkPi;        ///< link i about joint i's origin, joint-i axes
  int eeJoint = 0;                  ///< the joint (1..nj) whose body holds the ee
  std::vector<char> eeChain;        ///< eeChain[i-1] = 1 if joint i is on the path base -> ee
  SE3 eePlacement;                  ///< joint eeJoint's frame M end-effector frame
  Vec10 payloadPi = Vec10::Zero();  ///< payload about the ee origin, ee axes (0 = none)
};
/// A model of any tree (nj = linkPi.size() joints, parent[i-1] the parent of joint i, 0 = the
/// base). Checks that the sizes agree, that every number is finite (std::invalid_argument naming
/// the argument and the index) and the tree, one line each: "joint 5: parent 9 does not exist
/// (0 = the base, 1..4 = the joints before it)", "24 joints at most, got 30", "ee joint 0 does
/// not exist (1..7 = the joints)".
Model buildTreeModel(const Vec10& basePi, const std::vector<int>& parent,
                     const std::vector<SE3>& jointPlacement, const std::vector<Vec10>& linkPi,
                     int eeJoint, const SE3& eePlacement, const Vec10& payloadPi = Vec10::Zero());
/// A model of any serial chain (nj = linkPi.size() joints): buildTreeModel with parent[i-1] =
/// i-1 and eeJoint = nj.
Model buildChainModel(const Vec10& basePi, const std::vector<SE3>& jointPlacement,
                      const std::vector<Vec10>& linkPi, const SE3& eePlacement,
                      const Vec10& payloadPi = Vec10::Zero());
/// Throws std::invalid_argument naming the field for a non-physical value (mass <= 0, inertia
/// not positive definite or violating the triangle inequality, non-finite numbers) and for a bad
/// tree (the messages of buildTreeModel; eeJoint 0 means nj there).
Model buildModel(const RobotParams& robot);
Model buildModel(const RobotParams& robot, const TargetParams& target);
void validate(const RobotParams& robot);  ///< the checks of buildModel, without building
void validate(const TargetParams& target);

/// Workspace and results; sized once from a Model.
struct Data {
  explicit Data(const Model& model);
  // kinematics (forwardKinematics)
  std::vector<SE3> oMi;  ///< world M joint i (index 0 = base, 1..nj = joints)
  SE3 oMee;              ///< world M end-effector
  SE3 eeMb;              ///< end-effector M base
  // velocities (computeVelocities)
  Vec6 nu;  ///< ee body twist
  // matrices (crba, coriolis, jacobians, invertedChain); all nv x nv or 6 x nv
  MatX M;       ///< mass matrix, full symmetric
  MatX C;       ///< Christoffel-consistent Coriolis matrix (equal to Pinocchio's)
  VecX nle;     ///< C v (no gravity)
  Mat6X J;      ///< ee body Jacobian [J_b J_m] (6 x nv); nu = J v
  Mat6X dJ;     ///< its time derivative
  MatX T, dT;   ///< inverted-chain transform and its time derivative
  MatX Hp, Cp;  ///< H' = T^T M T, C' = T^T M dT + T^T C T
  VecX ddq;     ///< forwardDynamics result (base accel local, joint accel)
  Vec6 aee;     ///< ee body acceleration of the last eeAcceleration call
  VecX tau;     ///< rnea result: M a + C v
  /// Private workspace, sized once by the constructor (so that no algorithm allocates).
  struct Workspace {
    std::vector<Mat6> oY;     ///< body inertia (payload included in the last), world frame
    std::vector<Mat6> oYcrb;  ///< composite inertia of the subtree, world frame
    std::vector<Mat6> B;      ///< Coriolis factor of the subtree (Pinocchio's data.B), world
    std::vector<Vec6> ov;     ///< body spatial velocity, world frame
    std::vector<Vec6> oa;     ///< body spatial acceleration, world frame
    std::vector<Vec6> of;     ///< body wrench, world frame
    Mat6X Jw, dJw, dFdv;      ///< world-frame joint columns, their time derivative, dF/dv
    SE3 eeMo;                 ///< end-effector M world
    Vec6 dJv;                 ///< dJ v of the last computeJacobianTimeVariation
    Eigen::LDLT<MatX> ldlt;   ///< factorization of M (preallocated)
    Eigen::LDLT<Mat6> ldlt6;  ///< factorization of H_bb
    VecX rhs;                 ///< nv
    MatX nn1;                 ///< nv x nv scratch for the inverted-chain products
    Mat6X topRows;            ///< 6 x nv scratch of invertedChainTaskRows
  };
  Workspace ws;
};

// ---------------------------------------------------------------- algorithms (one file each)
/// Placements of all joints and the ee for base pose (pb, Qb) and joint angles q.
void forwardKinematics(const Model&, Data&, const Vec3& pb, const Quat& Qb, const VecX& q);
/// Everything below needs forwardKinematics with the same q first.
/// nu from v = (v_b, qd).
void computeVelocities(const Model&, Data&, const VecX& v);
void computeJacobian(const Model&, Data&);  ///< data.J
/// data.J, data.dJ (= d/dt J, Pinocchio's LOCAL time variation) and data.nu.
void computeJacobianTimeVariation(const Model&, Data&, const VecX& v);
/// What computeJacobianTimeVariation computes, the same numbers, without recomputing what is
/// already there: needs data.J (computeJacobian) and the body velocities of the same v, which
/// coriolisMatrix, coriolisMatrixTopRows, computeVelocities, rnea and nonLinearEffects leave.
void updateJacobianTimeVariation(const Model&, Data&, const VecX& v);
void crba(const Model&, Data&);                           ///< data.M (with payload)
void coriolisMatrix(const Model&, Data&, const VecX& v);  ///< data.C (with payload)
/// Only the first six rows of data.M (M_bb, M_bm) and, by symmetry, its first six columns; the
/// other entries are left as they were. The same arithmetic as crba: the same numbers.
void crbaTopRows(const Model&, Data&);
/// Only the first six rows of data.C (C_bb, C_bm); the other rows are left as they were. The
/// same arithmetic as coriolisMatrix: the same numbers.
void coriolisMatrixTopRows(const Model&, Data&, const VecX& v);
void nonLinearEffects(const Model&, Data&, const VecX& v);  ///< data.nle = C v
/// Inverse dynamics by RNEA: data.tau = M a + C v (a = (base accel local, joint accel)).
const VecX& rnea(const Model&, Data&, const VecX& v, const VecX& a);
/// M ddq + C v = tau (tau: nv = base wrench in base coordinates, then joint torques).
/// Self-contained after forwardKinematics: recomputes data.M (crba) and data.nle.
void forwardDynamics(const Model&, Data&, const VecX& v, const VecX& tau);  ///< data.ddq
/// Acceleration actuation (chapter's Remark 1): base accel from the momentum equations,
/// vdot_b = -H_bb^-1 (H_bm qdd + c_b); data.ddq = (vdot_b, qdd).
/// Self-contained after forwardKinematics: recomputes data.M (crba) and data.nle.
void baseAccelerationFromJoints(const Model&, Data&, const VecX& v, const VecX& qdd);
/// a_e = J vdot + dJ v (needs computeJacobianTimeVariation). Returns data.aee.
const Vec6& eeAcceleration(const Model&, Data&, const VecX& vdot);
/// Total spatial momentum: (linear, angular about the world origin), world axes.
Vec6 momentum(const Model&, Data&, const VecX& v);
double kineticEnergy(const Model&, Data&, const VecX& v);
/// Inverted-chain H' and C' (needs crba, coriolisMatrix, computeJacobianTimeVariation).
/// Blocks: H_e = Hp.topLeftCorner(6,6), H_em = Hp.topRightCorner(6,nj), c_e, c_em likewise.
void invertedChain(const Model&, Data&);
/// Only the first six rows of H' and C' (H_e, H_em, c_e, c_em: what the operational-space laws
/// use), from the top rows of M and C alone; the other rows of Hp and Cp are left as they were.
/// Same needs as invertedChain.
void invertedChainTaskRows(const Model&, Data&);
/// Base twist from the ee twist and joint rates: v_b = J_b^-1 (nu - J_m qd) (needs J).
Vec6 baseTwistFromEe(const Model&, Data&, const Vec6& nu, const VecX& qd);

}  // namespace ff::dyn
