// Spatial algebra (Featherstone's notation, Pinocchio's (linear, angular) ordering). The small
// operators are inline in api.hpp.
#include "freefloat/dynamics/api.hpp"

namespace ff::dyn {

Mat3 rpyToRotation(const Vec3& rpy) {
  // DESIGN §2: R = Rx(roll) Ry(pitch) Rz(yaw).
  return (Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()))
      .toRotationMatrix();
}

}  // namespace ff::dyn
