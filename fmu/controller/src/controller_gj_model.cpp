// controller_gj.fmu: resolved acceleration through the generalized Jacobian (the classic
// baseline of DESIGN §6), of the current model: the robot with the estimated target ahat as a
// payload fixed to the end-effector.
//
// Free-floating, no base wrench: the base rows of M vdot + C v = 0 give
//   vdot_b = -H_bb^-1 (H_bm qdd + c_b),
// so the end-effector body acceleration a_e = J vdot + Jdot v is
//   a_e = J* qdd + b,   J* = J_m - J_b H_bb^-1 H_bm,   b = Jdot v - J_b H_bb^-1 c_b.
// (J* is the generalized Jacobian; b holds its drift term and stays exact when the momentum is
// not zero.) PD on the task error: a_des = deta + H_e^-1 Lambda s, i.e.
//   a_des = xddot_d + (Kv + K) x~dot + K Kv x~ in body axes, with K = H_e^-1 Lambda, so that
// Lambda keeps its unit and meaning (force per reference error) and H_e^-1 = J_b H_bb^-1 J_b^T.
//   qdd_cmd = J*^+ (a_des - b) + (1 - J*^+ J*)(-k_null qd)
#include <Eigen/Cholesky>
#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/registration.hpp>

#include "controller_base.hpp"

namespace ff::ctrl {
namespace {

namespace dyn = ff::dyn;

class GeneralizedJacobianController : public ControllerBase {
 protected:
  void compute(ff::fmi::Context& ctx) override;

 private:
  dyn::Mat6X Jstar_;  ///< 6 x nj, in storage of fixed capacity
};

void GeneralizedJacobianController::compute(ff::fmi::Context& ctx) {
  dyn::Model& m = *model_;
  dyn::Data& d = *data_;
  const Task task = readTask(ctx);
  const Eigen::Map<const Vec6> Lambda(s.Lambda);

  // The current model: robot + ahat as the payload of the end-effector. M and J depend on q
  // only (base twist in base axes), so the base sits at the origin.
  m.payloadPi = Eigen::Map<const dyn::Vec10>(s.ahat);
  robotAtInputs(task.in.nu);
  dyn::nonLinearEffects(m, d, v_);
  dyn::updateJacobianTimeVariation(m, d, v_);  // J and the body velocities of v_ are there

  const Eigen::LLT<dyn::Mat6> Hbb(d.M.topLeftCorner<6, 6>());
  if (Hbb.info() != Eigen::Success)
    throw ff::fmi::Error(
        "input ahat: the estimated target makes the base inertia H_bb of the model not "
        "positive definite, so the generalized Jacobian does not exist");
  const auto Jb = d.J.leftCols<6>();
  // Operands of fixed capacity: solve() of a heap-sized block would return a heap temporary.
  const dyn::Mat6X Hbm = d.M.topRightCorner(6, m.nj);
  Jstar_ = d.J.rightCols(m.nj);
  Jstar_.noalias() -= Jb * Hbb.solve(Hbm);
  const Vec6 b = d.dJ * v_ - Jb * Hbb.solve(d.nle.head<6>());
  const Vec6 aDes =
      task.ref.deta + Jb * Hbb.solve(Jb.transpose() * Lambda.cwiseProduct(task.ref.s));
  commandThrough(ctx, Jstar_, aDes - b, "J*");
}

}  // namespace
}  // namespace ff::ctrl

// Robots of 6 (a 6 x n task matrix of full rank needs n >= 6) to 24 joints; the build: 7.
FF_FMI_REGISTER_ROBOT_MODEL(ff::ctrl::GeneralizedJacobianController,
                            ff::ctrl::describeGeneralizedJacobianController, 6,
                            ff::ctrl::kMaxJoints, ff::dyn::RobotParams::kChapterJoints)
