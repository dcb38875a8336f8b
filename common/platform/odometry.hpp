#pragma once
// Pose estimate X_WP of the platform: wheel odometry (least squares from the four measured wheel
// velocity vectors, integrated with the midpoint heading) fused with the tracked pose by a
// complementary filter: while a tracked pose is fresh, the estimate is pulled towards it with
// time constant `time_constant_s` (the tracked pose first predicted over its age with the
// odometry velocity, so tracker latency does not drag the estimate back); the odometry supplies
// the short-term motion, the tracker removes the long-term drift. A tracked pose farther than
// reset_distance / reset_angle from the estimate (or the first one) resets the estimate to it.
#include <Eigen/Core>

#include "common/platform/wheel_kinematics.hpp"

namespace tp {

struct FusionConfig {
  double time_constant_s = 0.3;  // complementary filter time constant [s]
  double reset_distance = 0.5;   // [m]
  double reset_angle = 0.5;      // [rad]
};

class PoseEstimator {
 public:
  PoseEstimator(const WheelGeometry& geometry, const FusionConfig& config);
  void Reset(double x, double y, double psi);
  // Odometry step over dt [s] from measured wheel angles [rad] and speeds [m/s]; weight 0 drops
  // a wheel (stale module). Returns false when fewer than two wheels are usable (the estimate
  // then coasts with zero velocity).
  bool Predict(const WheelArray& angle, const WheelArray& speed, const WheelArray& weight,
               double dt);
  // Fuses a tracked pose X_WP measured age_s [s] ago over a cycle of dt [s].
  void FuseTracking(double x, double y, double psi, double age_s, double dt);

  double x() const { return x_; }
  double y() const { return y_; }
  double psi() const { return psi_; }
  const Eigen::Vector3d& v_P() const { return v_P_; }  // (xdot, ydot, psidot) in P
  Eigen::Vector3d v_W() const;                          // (vx, vy, psidot) in W
  double residual_rms() const { return residual_; }     // wheel misfit of the last step [m/s]
  bool initialised() const { return initialised_; }

 private:
  WheelGeometry g_;
  FusionConfig c_;
  double x_ = 0, y_ = 0, psi_ = 0;
  Eigen::Vector3d v_P_ = Eigen::Vector3d::Zero();
  double residual_ = 0;
  bool initialised_ = false;  // a tracked pose was fused at least once
};

}  // namespace tp
