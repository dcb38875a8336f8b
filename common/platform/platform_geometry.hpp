#pragma once
// Geometry and limits of the four steer-and-drive wheel modules of the operator platform
// (section 3.2). Read from the `wheels` section of config/platform.yaml (LoadWheelGeometry in
// common/config/model_config.hpp) by tp-platform and by the wheel-module simulator, so both use
// one description of the hardware.
#include <array>
#include <string>

#include <Eigen/Core>

namespace tp {

inline constexpr int kPlatformWheels = 4;  // order FL, FR, RL, RR (front = +x_P, left = +y_P)
inline constexpr double kPlatformTopSpeed = 1.5;  // [m/s] maximum speed of the platform (Sec. 3.2)

struct WheelGeometry {
  // Wheel contact points (steering axes) in P [m].
  std::array<Eigen::Vector2d, kPlatformWheels> p_PW = {
      Eigen::Vector2d(0.35, 0.30), Eigen::Vector2d(0.35, -0.30), Eigen::Vector2d(-0.35, 0.30),
      Eigen::Vector2d(-0.35, -0.30)};
  double steer_angle_max = 2.9;   // |phi_i| mechanical range [rad] (> pi/2 so a flip always fits)
  double steer_rate_max = 3.0;    // [rad/s]
  double steer_accel_max = 30.0;  // [rad/s^2]
  double speed_max = 1.8;         // wheel ground speed [m/s]
  double accel_max = 3.0;         // wheel ground acceleration [m/s^2]
  double encoder_counts_per_m = 20000;  // drive encoder counts per metre of ground travel
};

}  // namespace tp
