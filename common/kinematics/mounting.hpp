#pragma once
// Where a ViSHaRD7 arm sits on the operator platform: the pose X_PN of its base frame N in the
// platform frame P (axes of N parallel to P up to a yaw). Shared by tp-haptic-arm (which renders
// in W through P) and the operator simulation (which places the simulated arms the same way).
#include <string>

#include <Eigen/Geometry>

namespace tp {

struct Vishard7Mounting {
  Eigen::Vector3d p_PN_P = Eigen::Vector3d::Zero();  // position of N in P [m]
  double yaw_PN_rad = 0.0;                           // yaw of N about z_P [rad]
  Eigen::Isometry3d X_PN() const;
};

// Default mounting (DEVELOPING.md): N_L at (n_P, -d_P/2), N_R at (n_P, +d_P/2) in P, with
// d_P = 0.5 m, n_P = 0.15 m, base height 0.95 m. `side` is "left" or "right".
Vishard7Mounting DefaultVishard7Mounting(const std::string& side);

}  // namespace tp
