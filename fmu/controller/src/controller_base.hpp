// Life cycle shared by both controller FMUs: no continuous state, every output a function of the
// current inputs and parameters, recomputed in updateOutputs (direct feedthrough).
#pragma once

#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/model.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "controller_state.hpp"
#include "pseudo_inverse.hpp"
#include "task_error.hpp"

namespace ff::ctrl {

class ControllerBase : public ff::fmi::ModelT<ControllerState> {
 public:
  void onReset(ff::fmi::Context&) override { ready_ = false; }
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

  /// qdd_cmd = A^+ rhs + (1 - A^+ A)(-k_null qd): the task command plus null-space damping of
  /// the joint rates; logs the conditioning of A (named matrixName) and stores cond.
  void commandThrough(ff::fmi::Context& ctx, const TaskInverse::WideRef& A, const Vec6& rhs,
                      const char* matrixName) {
    pinv_.compute(A, s.condMax, s.pinvDamping);
    qdd_.noalias() = pinv_.pinv() * rhs;
    qdd_.noalias() -= s.kNull * pinv_.nullProjector() * qd_;  // null-space damping (no temporary)
    Eigen::Map<Eigen::VectorXd>(s.qddCmd, qdd_.size()) = qdd_;
    reportConditioning(s, ctx, matrixName, pinv_.cond(), pinv_.damped(), pinv_.lambda());
  }

  std::optional<ff::dyn::Model> model_;  ///< robot only; derived from s.robot
  std::optional<ff::dyn::Data> data_;
  // Sized to the model's joint count by robotAtInputs (storage of fixed capacity: no allocation).
  ff::dyn::VecX q_, qd_, qdd_;
  ff::dyn::VecX v_;  ///< (base twist, qd)
  TaskInverse pinv_;

 private:
  void prepare() {
    validateParameters(s);
    try {
      model_ = ff::dyn::buildModel(s.robot);
    } catch (const std::invalid_argument& e) {
      throw ff::fmi::Error(std::string("robot parameters: ") + e.what());
    }
    data_.emplace(*model_);
    ready_ = true;
  }

  bool ready_ = false;
  bool initializing_ = false;
};

}  // namespace ff::ctrl
