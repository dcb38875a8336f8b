#include "common/platform/controller.hpp"

#include <algorithm>
#include <cmath>

namespace tp {

Eigen::Vector3d PoseToVelocity(const Eigen::Vector3d& rel, const ControllerConfig& c,
                               bool* in_deadband) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  const Eigen::Vector2d e = rel.head<2>();
  const double dist = e.norm();
  const bool trans_in = dist <= c.deadband_translation;
  if (!trans_in) v.head<2>() = c.gain_translation * (dist - c.deadband_translation) / dist * e;
  const double ang = std::abs(rel.z());
  const bool rot_in = ang <= c.deadband_rotation;
  if (!rot_in) v.z() = c.gain_rotation * std::copysign(ang - c.deadband_rotation, rel.z());
  if (in_deadband) *in_deadband = trans_in && rot_in;
  return v;
}

Eigen::Vector3d LimitVelocity(const Eigen::Vector3d& v, double speed_max, double yaw_rate_max,
                              bool* limited) {
  Eigen::Vector3d out = v;
  bool cut = false;
  const double speed = v.head<2>().norm();
  if (speed > speed_max) {
    out.head<2>() *= speed_max / speed;
    cut = true;
  }
  if (std::abs(v.z()) > yaw_rate_max) {
    out.z() = std::copysign(yaw_rate_max, v.z());
    cut = true;
  }
  if (limited) *limited = cut;
  return out;
}

Eigen::Vector3d LimitAcceleration(const Eigen::Vector3d& v, const Eigen::Vector3d& v_prev,
                                  double dt, double accel, double yaw_accel, bool* limited) {
  Eigen::Vector3d out = v;
  bool cut = false;
  const Eigen::Vector2d dv = v.head<2>() - v_prev.head<2>();
  const double dv_max = accel * dt;
  if (dv.norm() > dv_max) {
    out.head<2>() = v_prev.head<2>() + dv * (dv_max / dv.norm());
    cut = true;
  }
  const double dw_max = yaw_accel * dt;
  const double dw = v.z() - v_prev.z();
  if (std::abs(dw) > dw_max) {
    out.z() = v_prev.z() + std::copysign(dw_max, dw);
    cut = true;
  }
  if (limited) *limited = cut;
  return out;
}

}  // namespace tp
