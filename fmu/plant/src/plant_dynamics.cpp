#include "plant_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ff::plant {

using namespace ff::dyn;

PlantInputs inputsOf(const PlantState& s) {
  PlantInputs in;
  in.actuation = s.actuation;
  in.servoGain = s.servoGain;
  in.qddCmd = s.qddCmd;
  in.tau = s.tau;
  in.baseWrench = s.baseWrench;
  in.effort = s.effort;
  in.saturate = s.limitsMode == kSaturate;
  return in;
}

PlantDynamics::PlantDynamics(const Model& model)
    : model_(model),
      nj_(model.nj),
      data_(model_),
      q_(VecX::Zero(model.nj)),
      v_(VecX::Zero(model.nv)),
      vdot_(VecX::Zero(model.nv)),
      tauFull_(VecX::Zero(model.nv)),
      qdd_(VecX::Zero(model.nj)),
      ldltM_(model.nv),
      minv_(MatX::Zero(model.nv, model.nv)),
      eye_(MatX::Identity(model.nv, model.nv)) {
  if (model.nj < 1 || model.nj > kMaxJoints)
    throw std::invalid_argument("plant: the robot model has " + std::to_string(model.nj) +
                                " joints, expected 1 to " + std::to_string(kMaxJoints));
}

int PlantDynamics::stateSize(int actuation) const {
  return actuation == kServo ? ix::sizeServo(nj_) : ix::sizeNoServo(nj_);
}

void PlantDynamics::initialState(const PlantState& s, double* x) {
  configured_ = evaluated_ = false;  // the kinematics below overwrite data_
  const Quat Qb = Quat(s.baseQuat0[0], s.baseQuat0[1], s.baseQuat0[2], s.baseQuat0[3]).normalized();
  for (int i = 0; i < 3; ++i) x[ix::kBasePos + i] = s.baseR0[i];
  x[ix::kBaseQuat + 0] = Qb.w();
  x[ix::kBaseQuat + 1] = Qb.x();
  x[ix::kBaseQuat + 2] = Qb.y();
  x[ix::kBaseQuat + 3] = Qb.z();
  for (int i = 0; i < nj_; ++i) {
    x[ix::kJointPos + i] = s.q0[i];
    x[ix::jointVel(nj_) + i] = s.qd0[i];
    q_[i] = s.q0[i];
    v_[6 + i] = s.qd0[i];
  }
  for (int i = 0; i < 6; ++i) v_[i] = s.baseTwist0[i];
  forwardKinematics(model_, data_, Vec3(s.baseR0[0], s.baseR0[1], s.baseR0[2]), Qb, q_);
  // The conserved quantity of the free-floating system: h = total spatial momentum (world).
  const Vec6 h = ff::dyn::momentum(model_, data_, v_);
  for (int i = 0; i < 6; ++i) x[ix::momentum(nj_) + i] = h[i];
  if (s.actuation == kServo)
    for (int i = 0; i < nj_; ++i) x[ix::servoRef(nj_) + i] = s.qd0[i];
}

void PlantDynamics::configure(const double* x) {
  // Every component the kinematics read: base pose, joints, momentum (not qd_ref).
  const int n = ix::sizeNoServo(nj_);
  if (configured_ && std::equal(x, x + n, configuredX_)) return;
  configured_ = evaluated_ = false;  // data_ is about to change (a throw leaves it unknown)
  const Vec3 pb(x[ix::kBasePos], x[ix::kBasePos + 1], x[ix::kBasePos + 2]);
  // The integrated quaternion drifts off the unit sphere by O(rtol); kinematics use its
  // direction only (it is renormalized in the state at every communication point).
  const Quat Qb =
      Quat(x[ix::kBaseQuat], x[ix::kBaseQuat + 1], x[ix::kBaseQuat + 2], x[ix::kBaseQuat + 3])
          .normalized();
  for (int i = 0; i < nj_; ++i) {
    q_[i] = x[ix::kJointPos + i];
    v_[6 + i] = x[ix::jointVel(nj_) + i];
  }
  forwardKinematics(model_, data_, pb, Qb, q_);
  crba(model_, data_);
  // Momentum in base coordinates about the base origin equals the first six rows of M v
  // (the base is the root of the tree): M_bb v_b + M_bm qd = X*(bMo) h.
  const Vec6 h(x + ix::momentum(nj_));
  const Vec6 hBase = actionForce(data_.oMi[0].inverse()) * h;
  llt_.compute(data_.M.topLeftCorner<6, 6>());
  v_.head<6>() = llt_.solve(hBase - data_.M.topRightCorner(6, nj_) * v_.tail(nj_));
  std::copy(x, x + n, configuredX_);
  configured_ = true;
}

void PlantDynamics::assembleTorques(const double* x, const PlantInputs& in) {
  for (int i = 0; i < 6; ++i) tauFull_[i] = in.baseWrench[i];
  for (int i = 0; i < nj_; ++i) {
    double tau = in.tau[i];
    // DESIGN §4 mode 3: the joint velocity servo tau = K (qd_ref - qd); the tau input adds
    // a feed-forward torque on top.
    if (in.actuation == kServo)
      tau += in.servoGain * (x[ix::servoRef(nj_) + i] - x[ix::jointVel(nj_) + i]);
    // The joint delivers at most its effort limit (URDF <limit effort>), in saturate mode.
    if (in.effort && std::fabs(tau) > in.effort[i]) {
      exceeded_ = true;
      if (in.saturate) tau = std::copysign(in.effort[i], tau);
    }
    tauFull_[6 + i] = tau;
  }
}

void PlantDynamics::accelerations(const double* x, const PlantInputs& in) {
  if (in.actuation == kAcceleration) {
    // Chapter Remark 1: qdd imposed; the base follows from the momentum equations,
    // vdot_b = M_bb^-1 (w_b - M_bm qdd - c_b) (DESIGN §4, with the optional base wrench);
    // c_b = (C v)_b of evaluateState().
    for (int i = 0; i < nj_; ++i) qdd_[i] = in.qddCmd[i];
    const Vec6 wb(in.baseWrench);
    vdot_.head<6>() = llt_.solve(wb - data_.M.topRightCorner(6, nj_) * qdd_ - data_.nle.head<6>());
    vdot_.tail(nj_) = qdd_;
    return;
  }
  // Torque and servo modes: M vdot + C v = (w_b, tau) (DESIGN §4 mode 2).
  assembleTorques(x, in);
  forwardDynamics(model_, data_, v_, tauFull_);
  vdot_ = data_.ddq;
}

void PlantDynamics::rhs(const double* x, const PlantInputs& in, double* xdot) {
  configure(x);
  const SE3& oMb = data_.oMi[0];
  // Base pose kinematics: p_b' = R_b v_lin, Q_b' = 1/2 Q_b (x) (0, w) with w in base axes.
  const Vec3 pdot = oMb.R * v_.head<3>();
  const Vec3 w = v_.segment<3>(3);
  const double qw = x[ix::kBaseQuat];
  const Vec3 qv(x[ix::kBaseQuat + 1], x[ix::kBaseQuat + 2], x[ix::kBaseQuat + 3]);
  const Vec3 qvdot = 0.5 * (qw * w + qv.cross(w));
  for (int i = 0; i < 3; ++i) {
    xdot[ix::kBasePos + i] = pdot[i];
    xdot[ix::kBaseQuat + 1 + i] = qvdot[i];
  }
  xdot[ix::kBaseQuat] = -0.5 * qv.dot(w);
  if (in.actuation == kAcceleration) {
    for (int i = 0; i < nj_; ++i) qdd_[i] = in.qddCmd[i];
  } else {
    assembleTorques(x, in);
    forwardDynamics(model_, data_, v_, tauFull_);
    qdd_ = data_.ddq.tail(nj_);
  }
  for (int i = 0; i < nj_; ++i) {
    xdot[ix::kJointPos + i] = v_[6 + i];
    xdot[ix::jointVel(nj_) + i] = qdd_[i];
  }
  // Only an external (base) wrench changes the total momentum: h' = X*(oMb) w_b.
  const Vec6 hdot = actionForce(oMb) * Vec6(in.baseWrench);
  for (int i = 0; i < 6; ++i) xdot[ix::momentum(nj_) + i] = hdot[i];
  const int n = stateSize(in.actuation);
  if (in.actuation == kServo)
    for (int i = 0; i < nj_; ++i) xdot[ix::servoRef(nj_) + i] = in.qddCmd[i];
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(xdot[i]))
      throw std::domain_error("plant: the derivative of state component " + std::to_string(i) +
                              " is not finite");
}

void PlantDynamics::servoJacobian(const double* x, double servoGain, double* dfdx) {
  configure(x);
  ldltM_.compute(data_.M);
  minv_ = ldltM_.solve(eye_);
  const int n = ix::sizeServo(nj_);
  const auto at = [&](int row, int col) -> double& { return dfdx[col * n + row]; };
  for (int i = 0; i < nj_; ++i) {
    at(ix::kJointPos + i, ix::jointVel(nj_) + i) = 1.0;
    for (int j = 0; j < nj_; ++j) {
      const double k = servoGain * minv_(6 + i, 6 + j);
      at(ix::jointVel(nj_) + i, ix::jointVel(nj_) + j) = -k;
      at(ix::jointVel(nj_) + i, ix::servoRef(nj_) + j) = k;
    }
  }
}

void PlantDynamics::evaluateState(const double* x, int actuation) {
  configure(x);
  if (evaluated_) return;
  if (actuation == kAcceleration) nonLinearEffects(model_, data_, v_);
  computeVelocities(model_, data_, v_);
  computeJacobianTimeVariation(model_, data_, v_);
  momentum_ = ff::dyn::momentum(model_, data_, v_);
  kineticEnergy_ = ff::dyn::kineticEnergy(model_, data_, v_);
  evaluated_ = true;
}

void PlantDynamics::evaluate(const double* x, const PlantInputs& in) {
  evaluateState(x, in.actuation);
  // Torque and servo modes: forwardDynamics recomputes M and C v of the same x (same values).
  accelerations(x, in);
  eeAcceleration(model_, data_, vdot_);
}

}  // namespace ff::plant
