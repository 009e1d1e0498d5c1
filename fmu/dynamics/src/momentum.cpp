// Total spatial momentum and kinetic energy as sums over bodies of world-frame quantities:
// h = sum_k Y_k v_k (linear, angular about the world origin), E = 1/2 sum_k v_k^T Y_k v_k.
#include "checks.hpp"

namespace ff::dyn {

Vec6 momentum(const Model& model, Data& data, const VecX& v) {
  detail::checkData("momentum", model, data);
  detail::checkVector("momentum", "v", v, model.nv);
  detail::bodyVelocities(model, data, v);
  Vec6 h = Vec6::Zero();
  for (int k = 0; k <= model.nj; ++k) h.noalias() += data.ws.oY[k] * data.ws.ov[k];
  return h;
}

double kineticEnergy(const Model& model, Data& data, const VecX& v) {
  detail::checkData("kineticEnergy", model, data);
  detail::checkVector("kineticEnergy", "v", v, model.nv);
  detail::bodyVelocities(model, data, v);
  double e = 0.0;
  for (int k = 0; k <= model.nj; ++k) e += 0.5 * data.ws.ov[k].dot(data.ws.oY[k] * data.ws.ov[k]);
  return e;
}

}  // namespace ff::dyn
