#pragma once
// Fixed-size Eigen vectors and poses from configuration files (shared by the arm model, the
// controllers and the simulations).
//   poses: `{xyz: [x, y, z], rpy_deg: [roll, pitch, yaw]}` with R = Rz(yaw) Ry(pitch) Rx(roll),
//   metres and degrees.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/config/config.hpp"

namespace tp {

// A list of exactly N numbers at `key`, each within `range`; `fallback` when absent.
template <int N>
Eigen::Matrix<double, N, 1> GetVector(const ConfigNode& node, const std::string& key,
                                      const Eigen::Matrix<double, N, 1>& fallback, Range range = {}) {
  const std::vector<double> v =
      node.GetList(key, std::vector<double>(fallback.data(), fallback.data() + N), N, range);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data());
}

// Reads the pose section `key` of `node`; absent keys keep the values of `fallback`.
// Throws ConfigError for lists of the wrong size or non-finite values.
Eigen::Isometry3d ReadPose(const ConfigNode& node, const std::string& key,
                           const Eigen::Isometry3d& fallback = Eigen::Isometry3d::Identity());

// R = Rz(yaw) Ry(pitch) Rx(roll) from degrees.
Eigen::Matrix3d RotationFromRpyDeg(double roll_deg, double pitch_deg, double yaw_deg);

}  // namespace tp
