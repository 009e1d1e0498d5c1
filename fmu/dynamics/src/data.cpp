// Data: every result and workspace sized once from the Model, so the algorithms never allocate.
#include <stdexcept>
#include <string>

#include "freefloat/dynamics/api.hpp"

namespace ff::dyn {

Data::Data(const Model& model) {
  if (model.nj < 0 || model.nj > kMaxJoints || model.nv != model.nj + 6 ||
      static_cast<int>(model.jointPlacement.size()) != model.nj ||
      static_cast<int>(model.linkPi.size()) != model.nj ||
      static_cast<int>(model.parent.size()) != model.nj ||
      static_cast<int>(model.eeChain.size()) != model.nj || model.eeJoint < 1 ||
      model.eeJoint > model.nj)
    throw std::invalid_argument(
        "ff::dyn::Data: inconsistent Model (nj = " + std::to_string(model.nj) +
        ", nv = " + std::to_string(model.nv) + ", " + std::to_string(model.jointPlacement.size()) +
        " placements, " + std::to_string(model.linkPi.size()) + " links, " +
        std::to_string(model.parent.size()) + " parents, ee joint " +
        std::to_string(model.eeJoint) + ")");
  const int nb = model.nj + 1, nv = model.nv;
  oMi.assign(nb, SE3());
  nu.setZero();
  M = MatX::Zero(nv, nv);
  C = MatX::Zero(nv, nv);
  nle = VecX::Zero(nv);
  J = Mat6X::Zero(6, nv);
  dJ = Mat6X::Zero(6, nv);
  // T = [[J_b^-1, -J_b^-1 J_m], [0, 1]]: only the top rows change with the configuration.
  T = MatX::Identity(nv, nv);
  dT = MatX::Zero(nv, nv);
  Hp = MatX::Zero(nv, nv);
  Cp = MatX::Zero(nv, nv);
  ddq = VecX::Zero(nv);
  aee.setZero();
  tau = VecX::Zero(nv);
  ws.oY.assign(nb, Mat6::Zero());
  ws.oYcrb.assign(nb, Mat6::Zero());
  ws.B.assign(nb, Mat6::Zero());
  ws.ov.assign(nb, Vec6::Zero());
  ws.oa.assign(nb, Vec6::Zero());
  ws.of.assign(nb, Vec6::Zero());
  ws.Jw = Mat6X::Zero(6, nv);
  ws.dJw = Mat6X::Zero(6, nv);
  ws.dFdv = Mat6X::Zero(6, nv);
  ws.dJv.setZero();
  // Factorize once here: that sizes the storage and sets the factorization's ComputationInfo,
  // which Eigen's size constructor leaves uninitialized (copying such an LDLT reads it).
  ws.ldlt.compute(MatX::Identity(nv, nv));
  ws.ldlt6.compute(Mat6::Identity());
  ws.rhs = VecX::Zero(nv);
  ws.nn1 = MatX::Zero(nv, nv);
  ws.topRows = Mat6X::Zero(6, nv);
}

}  // namespace ff::dyn
