// The plant's equations of motion on the state vector of plant_state.hpp (no FMI, no CVODE):
//   p_b' = R_b v_lin,  Q_b' = 1/2 Q_b (0, w_b),  q' = qd,  qd' = qdd,
//   h' = X*(oMb) w_ext,  qd_ref' = qdd_cmd (servo only),
// with the base twist algebraic from the momentum: v_b = M_bb^-1 (X*(bMo) h - M_bm qd).
#pragma once

#include <Eigen/Cholesky>
#include <freefloat/dynamics/api.hpp>

#include "plant_state.hpp"

namespace ff::plant {

/// Inputs and input-like parameters the right-hand side needs, held constant over a step.
struct PlantInputs {
  int actuation = kAcceleration;
  double servoGain = 0.0;
  const double* qddCmd = nullptr;      ///< nj
  const double* tau = nullptr;         ///< nj
  const double* baseWrench = nullptr;  ///< 6, base frame
  const double* effort = nullptr;      ///< 7, joint torque limits
  bool saturate = false;               ///< clip the joint torques at +-effort
};

PlantInputs inputsOf(const PlantState& s);

class PlantDynamics {
 public:
  explicit PlantDynamics(const ff::dyn::Model& model);
  PlantDynamics(const PlantDynamics&) = delete;  // Data holds a shared workspace
  PlantDynamics& operator=(const PlantDynamics&) = delete;

  /// Number of continuous states for an actuation mode.
  int stateSize(int actuation) const;

  /// The initial state vector from the parameters: base pose, joint angles, the momentum of the
  /// initial velocities (base.twist0, qd0) and, in servo mode, qd_ref = qd0. x has stateSize().
  void initialState(const PlantState& s, double* x);

  /// xdot = f(x, u). Throws std::domain_error if a derivative is not finite.
  void rhs(const double* x, const PlantInputs& in, double* xdot);

  /// The stiff part of df/dx in servo mode, for CVODE's Newton iteration (column-major n x n,
  /// zero on entry): dq/dt = qd (identity block) and, through the servo torque,
  /// d(qdd)/d(qd) = -K Minv_jj, d(qdd)/d(qd_ref) = K Minv_jj (Minv_jj: joint block of M^-1,
  /// whose largest eigenvalue times K is the fastest servo pole). The non-stiff rest, of the
  /// order of the velocities (<< 1/step), is left out.
  void servoJacobian(const double* x, double servoGain, double* dfdx);

  /// Everything the outputs need at x: kinematics, v = (v_b, qd), vdot, ee twist and
  /// acceleration (body), momentum and kinetic energy. Results in the accessors below.
  /// What depends on x alone is kept: a second call at the same x (a master's get after it set
  /// the input) recomputes only the accelerations, which depend on the input.
  void evaluate(const double* x, const PlantInputs& in);

  const ff::dyn::Model& model() const { return model_; }
  const ff::dyn::Data& data() const { return data_; }
  const ff::dyn::VecX& v() const { return v_; }        ///< (v_b, qd) of the last call
  const ff::dyn::VecX& vdot() const { return vdot_; }  ///< (vdot_b, qdd) of evaluate()
  const ff::dyn::Vec6& momentum() const { return momentum_; }
  double kineticEnergy() const { return kineticEnergy_; }
  /// Whether a joint torque exceeded its effort limit in a right-hand side since the last
  /// clearExceeded() (torque and servo modes; the count of limits.clipped_steps).
  bool exceeded() const { return exceeded_; }
  void clearExceeded() { exceeded_ = false; }

 private:
  /// Forward kinematics, mass matrix and v_b from the momentum (fills q_, v_); nothing when
  /// they are already those of x (the first stage of a step is at the last output point).
  void configure(const double* x);
  /// ee twist, Jacobian and its time variation, momentum, kinetic energy and (acceleration
  /// mode) C v at x: the outputs' part that does not depend on the input.
  void evaluateState(const double* x, int actuation);
  /// Joint torques of the torque/servo modes (input + servo term) into tauFull_.
  void assembleTorques(const double* x, const PlantInputs& in);
  /// vdot_ = (vdot_b, qdd) for the current mode (needs configure()).
  void accelerations(const double* x, const PlantInputs& in);

  ff::dyn::Model model_;
  int nj_;  ///< joints of the model
  ff::dyn::Data data_;
  ff::dyn::VecX q_, v_, vdot_, tauFull_, qdd_;
  Eigen::LLT<ff::dyn::Mat6> llt_;     ///< of M_bb at the last configure()
  Eigen::LDLT<ff::dyn::MatX> ldltM_;  ///< of M, for servoJacobian()
  ff::dyn::MatX minv_, eye_;
  ff::dyn::Vec6 momentum_ = ff::dyn::Vec6::Zero();
  double kineticEnergy_ = 0.0;
  // What data_ holds: configure() of configuredX_ and, if evaluated_, evaluateState() too.
  double configuredX_[ix::kMaxSize] = {};
  bool configured_ = false;
  bool evaluated_ = false;
  bool exceeded_ = false;
};

}  // namespace ff::plant
