// controller.fmu: the chapter's passivity-based operational-space law, eq. (14), in
// end-effector body coordinates (DESIGN §6):
//   u       = (H_e,robot + M_t(ahat)) deta + (c_e,robot + C_t(nu, ahat)) eta + c_em qd + Lambda s
//   qdd_cmd = -H_em^+ u + (1 - H_em^+ H_em)(-k_null qd)
#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/registration.hpp>

#include "controller_base.hpp"

namespace ff::ctrl {
namespace {

namespace dyn = ff::dyn;

class PassivityController : public ControllerBase {
 protected:
  void compute(ff::fmi::Context& ctx) override;
};

void PassivityController::compute(ff::fmi::Context& ctx) {
  const dyn::Model& m = *model_;
  dyn::Data& d = *data_;
  const Task task = readTask(ctx);
  const Eigen::Map<const Vec6> Lambda(s.Lambda);

  // Inverted-chain model at the input q (H' and C' depend on q and v only).
  robotAtInputs(task.in.nu);
  dyn::coriolisMatrixTopRows(m, d, v_);        // the task rows read the base rows of C only
  dyn::updateJacobianTimeVariation(m, d, v_);  // J and the body velocities of v_ are there
  dyn::invertedChainTaskRows(m, d);  // eq. (14) needs only the rows of H_e, H_em, c_e, c_em

  // The target is fixed to the root of the inverted chain: it adds to H_e and c_e only
  // (DESIGN §3).
  const dyn::Vec10 ahat = Eigen::Map<const dyn::Vec10>(s.ahat);
  const dyn::Mat6 He = d.Hp.topLeftCorner<6, 6>() + dyn::spatialInertia(ahat);
  const dyn::Mat6 ce = d.Cp.topLeftCorner<6, 6>() + dyn::inertiaCoriolis(task.in.nu, ahat);
  // Blocks of the model's size: their products go to temporaries of fixed capacity (no heap).
  const int nj = m.nj;
  const Vec6 u = He * task.ref.deta + ce * task.ref.eta + d.Cp.topRightCorner(6, nj) * qd_ +
                 Lambda.cwiseProduct(task.ref.s);  // eq. (14)
  commandThrough(ctx, d.Hp.topRightCorner(6, nj), -u, "H_em");
}

}  // namespace
}  // namespace ff::ctrl

// Robots of 6 (a 6 x n task matrix of full rank needs n >= 6) to 24 joints; the build: 7.
FF_FMI_REGISTER_ROBOT_MODEL(ff::ctrl::PassivityController, ff::ctrl::describePassivityController, 6,
                            ff::ctrl::kMaxJoints, ff::dyn::RobotParams::kChapterJoints)
