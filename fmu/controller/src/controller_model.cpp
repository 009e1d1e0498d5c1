// controller.fmu: the chapter's passivity-based operational-space law, eq. (14), in
// end-effector body coordinates (DESIGN §6):
//   u       = (H_e,robot + M_t(ahat)) deta + (c_e,robot + C_t(nu, ahat)) eta + c_em qd + Lambda s
//   qdd_cmd = -H_em^+ u + (1 - H_em^+ H_em)(-k_null qd)
#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/model.hpp>

#include "controller_base.hpp"
#include "pseudo_inverse.hpp"
#include "task_error.hpp"

namespace ff::ctrl {
namespace {

namespace dyn = ff::dyn;

ff::fmi::ModelDescription describe() {
  return describeController(
      "controller",
      "FreeFloat operational-space controller of the chapter, eq. (14): inverted-chain model "
      "of the robot plus the estimated target ahat",
      "H_em, the coupling inertia (6 x 7) that is pseudo-inverted", {"q"});
}

class PassivityController : public ControllerBase {
 protected:
  void compute(ff::fmi::Context& ctx) override;

 private:
  dyn::VecX q_ = dyn::VecX(kJoints), qd_ = dyn::VecX(kJoints), qdd_ = dyn::VecX(kJoints);
  dyn::VecX v_ = dyn::VecX(6 + kJoints);
  PseudoInverse pinv_{6, kJoints};
};

void PassivityController::compute(ff::fmi::Context& ctx) {
  const dyn::Model& m = *model_;
  dyn::Data& d = *data_;
  const TaskInputs in = readTaskInputs(s, ctx);
  const Eigen::Map<const Vec6> Kv(s.Kv), Lambda(s.Lambda);
  const TaskReference ref = taskReference(in, Kv);
  writeTaskOutputs(s, ref);

  // Inverted-chain model at the input q. H' and C' depend on q and v only, not on the base
  // pose, so the base sits at the origin; its twist is v_b = J_b^-1 (nu - J_m qd).
  q_ = Eigen::Map<const dyn::VecX>(s.q, kJoints);
  qd_ = Eigen::Map<const dyn::VecX>(s.qd, kJoints);
  dyn::forwardKinematics(m, d, dyn::Vec3::Zero(), dyn::Quat::Identity(), q_);
  dyn::computeJacobian(m, d);
  v_.head<6>() = dyn::baseTwistFromEe(m, d, in.nu, qd_);
  v_.tail(kJoints) = qd_;
  dyn::crba(m, d);
  dyn::coriolisMatrix(m, d, v_);
  dyn::computeJacobianTimeVariation(m, d, v_);
  dyn::invertedChain(m, d);

  // The target is fixed to the root of the inverted chain: it adds to H_e and c_e only
  // (DESIGN §3).
  const dyn::Vec10 ahat = Eigen::Map<const dyn::Vec10>(s.ahat);
  const dyn::Mat6 He = d.Hp.topLeftCorner<6, 6>() + dyn::spatialInertia(ahat);
  const dyn::Mat6 ce = d.Cp.topLeftCorner<6, 6>() + dyn::inertiaCoriolis(in.nu, ahat);
  const Vec6 u = He * ref.deta + ce * ref.eta + d.Cp.topRightCorner(6, kJoints) * qd_ +
                 Lambda.cwiseProduct(ref.s);  // eq. (14)

  pinv_.compute(d.Hp.topRightCorner(6, kJoints), s.condMax, s.pinvDamping);
  qdd_.noalias() = -pinv_.pinv() * u;
  qdd_.noalias() -= s.kNull * (pinv_.nullProjector() * qd_);  // null-space damping
  Eigen::Map<dyn::VecX>(s.qddCmd, kJoints) = qdd_;
  reportConditioning(s, ctx, "H_em", pinv_.cond(), pinv_.damped(), pinv_.lambda());
}

}  // namespace
}  // namespace ff::ctrl

FF_FMI_REGISTER_MODEL(ff::ctrl::PassivityController, ff::ctrl::describe)
