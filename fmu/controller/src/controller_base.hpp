// Life cycle shared by both controller FMUs: no continuous state, every output a function of the
// current inputs and parameters, recomputed in updateOutputs (direct feedthrough).
#pragma once

#include <algorithm>
#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/model.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "controller_state.hpp"
#include "pseudo_inverse.hpp"
#include "task_error.hpp"

namespace ff::ctrl {

class ControllerBase : public ff::fmi::ModelT<ControllerState> {
 public:
  void onReset(ff::fmi::Context&) override {
    ready_ = false;
    ff::fmi::validateTree(s.robot);  // a parameters file's tree: refused at instantiation
  }
  void enterInitialization(ff::fmi::Context&, double) override { initializing_ = true; }
  void exitInitialization(ff::fmi::Context&) override {
    prepare();
    initializing_ = false;
  }
  /// Nothing to integrate: the step only checks that the outputs held over it are finite.
  /// The outputs were computed from the inputs at t (the start of the step), so t is the time
  /// an error names.
  void doStep(ff::fmi::Context&, double t, double) override { checkOutputsFinite(s, t); }
  void updateOutputs(ff::fmi::Context& ctx) override {
    // Parameters may still change during initialization mode: rebuild on every evaluation there.
    if (initializing_ || !ready_) prepare();
    validateGains(s);  // tunable: set between steps, checked before they are used
    compute(ctx);
  }
  void onStateRestored(ff::fmi::Context&) override { prepare(); }

 protected:
  /// Any width 6 <= n <= kMaxJoints in fixed storage: one law for every arm, no heap per step.
  using TaskInverse = PseudoInverse<Eigen::Dynamic, ff::dyn::kMaxJoints>;

  /// The control law: reads the inputs of s, writes every output of s.
  virtual void compute(ff::fmi::Context& ctx) = 0;

  /// The task inputs of s and the reference they give (e_p, e_o, eta, deta, s: DESIGN §6),
  /// written to the outputs of s.
  struct Task {
    TaskInputs in;
    TaskReference ref;
  };
  Task readTask(ff::fmi::Context& ctx) {
    Task task{readTaskInputs(s, ctx), {}};
    const Eigen::Map<const Vec6> Kv(s.Kv);
    task.ref = taskReference(task.in, Kv);
    writeTaskOutputs(s, task.ref);
    return task;
  }

  /// Kinematics, Jacobian and the first six rows of the mass matrix of *model_ at the input q, with
  /// q_, qd_ and v_ = (v_b, qd) where v_b = J_b^-1 (nu - J_m qd). What the laws use depends on q
  /// and v only, not on the base pose, so the base sits at the origin.
  void robotAtInputs(const Vec6& nu) {
    const ff::dyn::Model& m = *model_;
    ff::dyn::Data& d = *data_;
    const int n = m.nj;
    q_ = Eigen::Map<const Eigen::VectorXd>(s.q, n);
    qd_ = Eigen::Map<const Eigen::VectorXd>(s.qd, n);
    ff::dyn::forwardKinematics(m, d, ff::dyn::Vec3::Zero(), ff::dyn::Quat::Identity(), q_);
    ff::dyn::computeJacobian(m, d);
    v_.resize(6 + n);  // fixed capacity: no allocation
    v_.head<6>() = ff::dyn::baseTwistFromEe(m, d, nu, qd_);
    v_.tail(n) = qd_;
    ff::dyn::crbaTopRows(m, d);  // both laws read the base rows of M only
  }

  /// qdd_cmd = A^+ rhs + (1 - A^+ A) qdd_0: the task command plus, in its null space,
  /// qdd_0 = -k_null qd on the ee's chain (damping of the joint rates) and the joint-space task
  /// -Kq (q - q0) - Dq qd off it (DESIGN §18); logs the conditioning of A (named matrixName) and
  /// stores cond.
  void commandThrough(ff::fmi::Context& ctx, const TaskInverse::WideRef& A, const Vec6& rhs,
                      const char* matrixName) {
    pinv_.compute(A, s.condMax, s.pinvDamping);
    qdd_.noalias() = pinv_.pinv() * rhs;
    if (serial_ && !ee2Model_) {
      // Every joint on the ee's chain: the serial arm's command as it always was (bit for bit).
      qdd_.noalias() -= s.kNull * pinv_.nullProjector() * qd_;  // no temporary
    } else {
      const ff::dyn::Model& m = *model_;
      qdd0_.resize(m.nj);  // fixed capacity: no allocation
      for (int i = 0; i < m.nj; ++i)
        qdd0_[i] = m.eeChain[i] ? -s.kNull * qd_[i] : -s.Kq * (q_[i] - s.q0[i]) - s.Dq * qd_[i];
      if (ee2Model_)
        stackSecondTask(ctx);
      else
        qdd_.noalias() += pinv_.nullProjector() * qdd0_;
    }
    Eigen::Map<Eigen::VectorXd>(s.qddCmd, qdd_.size()) = qdd_;
    reportConditioning(s, ctx, matrixName, pinv_.cond(), pinv_.damped(), pinv_.lambda());
  }

  /// The second end-effector's pose task (robot.ee2.joint != 0), stacked below the first:
  /// with N1 = 1 - A^+ A and B = J2* N1 (J2* its generalized Jacobian of the model with the
  /// estimated target ahat, a_2 = J2* qdd + b_2),
  ///   qdd += B^+ (a_2,des - b_2 - J2* qdd) + (N1 - B^+ B) qdd_0,
  /// both terms in the range of N1: the first task's rows do not see it.
  void stackSecondTask(ff::fmi::Context& ctx) {
    namespace dyn = ff::dyn;
    const int n = model_->nj;
    loaded_->payloadPi = Eigen::Map<const dyn::Vec10>(s.ahat);
    dyn::Data& L = *loadedData_;
    dyn::forwardKinematics(*loaded_, L, dyn::Vec3::Zero(), dyn::Quat::Identity(), q_);
    dyn::crbaTopRows(*loaded_, L);
    dyn::nonLinearEffects(*loaded_, L, v_);
    const Eigen::LLT<dyn::Mat6> Hbb(L.M.topLeftCorner<6, 6>());
    if (Hbb.info() != Eigen::Success)
      throw ff::fmi::Error(
          "input ahat: the estimated target makes the base inertia H_bb of the model not "
          "positive definite, so the second end-effector's generalized Jacobian does not exist");
    dyn::Data& E = *ee2Data_;
    dyn::forwardKinematics(*ee2Model_, E, dyn::Vec3::Zero(), dyn::Quat::Identity(), q_);
    dyn::computeJacobianTimeVariation(*ee2Model_, E, v_);
    const auto J2b = E.J.leftCols<6>();
    const dyn::Mat6X Hbm = L.M.topRightCorner(6, n);
    J2star_ = E.J.rightCols(n);
    J2star_.noalias() -= J2b * Hbb.solve(Hbm);
    const Vec6 b2 = E.dJ * v_ - J2b * Hbb.solve(L.nle.head<6>());
    const TaskReference r2 = taskReference(readTask2Inputs(s, ctx), Eigen::Map<const Vec6>(s.Kp2));
    const Vec6 a2 = r2.deta + Eigen::Map<const Vec6>(s.Kv2).cwiseProduct(r2.s);
    B_.noalias() = J2star_ * pinv_.nullProjector();
    pinv2_.compute(B_, s.condMax, s.pinvDamping);
    const Vec6 rhs2 = a2 - b2 - J2star_ * qdd_;
    qdd_.noalias() += pinv2_.pinv() * rhs2;
    N12_ = pinv_.nullProjector();
    N12_.noalias() -= pinv2_.pinv() * B_;
    qdd_.noalias() += N12_ * qdd0_;
  }

  std::optional<ff::dyn::Model> model_;  ///< robot only; derived from s.robot
  std::optional<ff::dyn::Data> data_;
  // Sized to the model's joint count by robotAtInputs (storage of fixed capacity: no allocation).
  ff::dyn::VecX q_, qd_, qdd_, qdd0_;
  ff::dyn::VecX v_;  ///< (base twist, qd)
  TaskInverse pinv_;
  // The second end-effector (robot.ee2.joint != 0): its model, the robot with ahat, the task.
  std::optional<ff::dyn::Model> ee2Model_, loaded_;
  std::optional<ff::dyn::Data> ee2Data_, loadedData_;
  ff::dyn::Mat6X J2star_, B_;
  ff::dyn::MatX N12_;
  TaskInverse pinv2_;

 private:
  void prepare() {
    validateParameters(s);
    try {
      model_ = ff::dyn::buildModel(s.robot);
    } catch (const std::invalid_argument& e) {
      const std::string tree = ff::fmi::treeParameterName(e.what());
      throw ff::fmi::Error(tree.empty() ? std::string("robot parameters: ") + e.what()
                                        : "parameter " + tree);
    }
    data_.emplace(*model_);
    ee2Data_.reset();
    loadedData_.reset();
    ee2Model_.reset();
    loaded_.reset();
    if (s.ee2.joint != 0) {
      ee2Model_ = ff::fmi::ee2Model(s.robot, s.ee2);
      ee2Data_.emplace(*ee2Model_);
      loaded_ = *model_;
      loadedData_.emplace(*loaded_);
    }
    serial_ = std::all_of(model_->eeChain.begin(), model_->eeChain.end(),
                          [](char onChain) { return onChain != 0; });
    ready_ = true;
  }

  bool ready_ = false;
  bool serial_ = true;  ///< every joint on the ee's chain (no joint-space task)
  bool initializing_ = false;
};

}  // namespace ff::ctrl
