#include "common/platform/odometry.hpp"

#include <cmath>
#include <Eigen/Geometry>

#include "common/geometry/geometry.hpp"

namespace tp {

PoseEstimator::PoseEstimator(const WheelGeometry& geometry, const FusionConfig& config)
    : g_(geometry), c_(config) {}

void PoseEstimator::Reset(double x, double y, double psi) {
  x_ = x;
  y_ = y;
  psi_ = WrapAngle(psi);
}

bool PoseEstimator::Predict(const WheelArray& angle, const WheelArray& speed,
                            const WheelArray& weight, double dt) {
  const bool ok = PlatformVelocityFromWheels(g_, angle, speed, weight, &v_P_, &residual_);
  const double psi_mid = psi_ + 0.5 * v_P_.z() * dt;
  const Eigen::Vector2d v_W = Eigen::Rotation2Dd(psi_mid) * v_P_.head<2>();
  x_ += v_W.x() * dt;
  y_ += v_W.y() * dt;
  psi_ = WrapAngle(psi_ + v_P_.z() * dt);
  return ok;
}

Eigen::Vector3d PoseEstimator::v_W() const {
  Eigen::Vector3d v;
  v << Eigen::Rotation2Dd(psi_) * v_P_.head<2>(), v_P_.z();
  return v;
}

void PoseEstimator::FuseTracking(double x, double y, double psi, double age_s, double dt) {
  const Eigen::Vector3d v = v_W();
  const double xp = x + v.x() * age_s;
  const double yp = y + v.y() * age_s;
  const double psip = psi + v.z() * age_s;
  const double ex = xp - x_, ey = yp - y_, epsi = WrapAngle(psip - psi_);
  if (!initialised_ || std::hypot(ex, ey) > c_.reset_distance ||
      std::abs(epsi) > c_.reset_angle) {
    Reset(xp, yp, psip);
    initialised_ = true;
    return;
  }
  const double k = 1.0 - std::exp(-dt / c_.time_constant_s);
  x_ += k * ex;
  y_ += k * ey;
  psi_ = WrapAngle(psi_ + k * epsi);
}

}  // namespace tp
