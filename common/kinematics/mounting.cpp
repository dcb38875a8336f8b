#include "common/kinematics/mounting.hpp"

#include "common/geometry/geometry.hpp"

namespace tp {

Eigen::Isometry3d Vishard7Mounting::X_PN() const {
  Eigen::Isometry3d X = PlanarPose(p_PN_P.x(), p_PN_P.y(), yaw_PN_rad);
  X.translation().z() = p_PN_P.z();
  return X;
}

Vishard7Mounting DefaultVishard7Mounting(const std::string& side) {
  constexpr double kDp = 0.5, kNp = 0.15, kBaseHeight = 0.95;
  Vishard7Mounting m;
  m.p_PN_P = Eigen::Vector3d(kNp, side == "left" ? -kDp / 2 : kDp / 2, kBaseHeight);
  return m;
}

}  // namespace tp
