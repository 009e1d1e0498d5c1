// Argument checks shared by the algorithms: sizes (expected/got) and finiteness, with the
// function and the argument named in the message. Only the error path allocates (the message).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>

#include "freefloat/dynamics/api.hpp"

namespace ff::dyn::detail {

[[noreturn]] inline void fail(const char* func, const std::string& what) {
  throw std::invalid_argument(std::string("ff::dyn::") + func + ": " + what);
}

/// Size and finiteness of a vector argument.
template <typename Derived>
void checkVector(const char* func, const char* arg, const Eigen::MatrixBase<Derived>& x,
                 Eigen::Index expected) {
  if (x.size() != expected)
    fail(func, std::string(arg) + " has size " + std::to_string(x.size()) + ", expected " +
                   std::to_string(expected));
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      fail(func, std::string(arg) + "[" + std::to_string(i) + "] is not finite");
}

/// The Data must have been built for a model of the same size.
inline void checkData(const char* func, const Model& model, const Data& data) {
  if (model.nv != model.nj + 6 || data.M.rows() != model.nv ||
      static_cast<int>(data.oMi.size()) != model.nj + 1)
    fail(func, "Data was built for a model with " + std::to_string(data.M.rows() - 6) +
                   " joints, the model has " + std::to_string(model.nj));
}

/// Column offset of body k's joint in v (base: 0..5, joint i: 5 + i).
inline int colOf(int k) { return k == 0 ? 0 : 5 + k; }

/// The parent body of joint k (1..nj): 0 = the base.
inline int parentOf(const Model& model, int k) { return model.parent[k - 1]; }

// Internal passes shared by several algorithms (defined in kinematics.cpp / rnea.cpp).
void bodyVelocities(const Model& model, Data& data, const VecX& v);  ///< ws.ov, ws.dJw
void compositeInertias(const Model& model, Data& data);              ///< ws.oYcrb
void rneaInto(const Model& model, Data& data, const VecX& v, const VecX* a, VecX& out);
/// Spatial inertia of the body with parameters pi (frame b) in frame a: X* Y_b X^-1.
Mat6 transformInertia(const SE3& aMb, const Vec10& pi);

}  // namespace ff::dyn::detail
