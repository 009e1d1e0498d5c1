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
    if (serial_) {
      // Every joint on the ee's chain: the serial arm's command as it always was (bit for bit).
      qdd_.noalias() -= s.kNull * pinv_.nullProjector() * qd_;  // no temporary
    } else {
      const ff::dyn::Model& m = *model_;
      qdd0_.resize(m.nj);  // fixed capacity: no allocation
      for (int i = 0; i < m.nj; ++i)
        qdd0_[i] = m.eeChain[i] ? -s.kNull * qd_[i] : -s.Kq * (q_[i] - s.q0[i]) - s.Dq * qd_[i];
      qdd_.noalias() += pinv_.nullProjector() * qdd0_;
    }
    Eigen::Map<Eigen::VectorXd>(s.qddCmd, qdd_.size()) = qdd_;
    reportConditioning(s, ctx, matrixName, pinv_.cond(), pinv_.damped(), pinv_.lambda());
  }

  std::optional<ff::dyn::Model> model_;  ///< robot only; derived from s.robot
  std::optional<ff::dyn::Data> data_;
  // Sized to the model's joint count by robotAtInputs (storage of fixed capacity: no allocation).
  ff::dyn::VecX q_, qd_, qdd_, qdd0_;
  ff::dyn::VecX v_;  ///< (base twist, qd)
  TaskInverse pinv_;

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
    serial_ = std::all_of(model_->eeChain.begin(), model_->eeChain.end(),
                          [](char onChain) { return onChain != 0; });
    ready_ = true;
  }

  bool ready_ = false;
  bool serial_ = true;  ///< every joint on the ee's chain (no joint-space task)
  bool initializing_ = false;
};

}  // namespace ff::ctrl
