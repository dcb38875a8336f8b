#include "common/config/eigen_config.hpp"

#include <cmath>

namespace tp {

Eigen::Matrix3d RotationFromRpyDeg(double roll_deg, double pitch_deg, double yaw_deg) {
  const double k = M_PI / 180.0;
  return (Eigen::AngleAxisd(yaw_deg * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d ReadPose(const ConfigNode& node, const std::string& key,
                           const Eigen::Isometry3d& fallback) {
  const ConfigNode section = node.Child(key);
  const Eigen::Vector3d t0 = fallback.translation();
  const Eigen::Vector3d ypr0 = fallback.linear().eulerAngles(2, 1, 0) * (180.0 / M_PI);
  const auto xyz = section.GetList("xyz", {t0.x(), t0.y(), t0.z()}, 3, Range{-1e4, 1e4});
  const auto rpy = section.GetList("rpy_deg", {ypr0[2], ypr0[1], ypr0[0]}, 3, Range{-360, 360});
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotationFromRpyDeg(rpy[0], rpy[1], rpy[2]);
  X.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return X;
}

}  // namespace tp
