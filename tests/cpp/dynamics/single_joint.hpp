// A hand-computable chain: a base (mass mb, inertia diag(ib) about its CoM at the origin) and
// one link turning about the base z axis through the origin, CoM at (l, 0, 0) in the joint frame,
// mass m, inertia diag(a, b, c) about its CoM.
#pragma once

#include "helpers.hpp"

namespace ff::dyn::test {

struct SingleJoint {
  double mb = 10.0, m = 2.0, l = 0.5, a = 0.1, b = 0.2, c = 0.3;
  Vec3 ib = Vec3(1.0, 2.0, 3.0);
  Model model() const {
    return buildChainModel(inertiaParameters(mb, Vec3::Zero(), ib.asDiagonal()), {SE3()},
                           {inertiaParameters(m, Vec3(l, 0, 0), Vec3(a, b, c).asDiagonal())},
                           SE3());
  }
};

}  // namespace ff::dyn::test
