#pragma once
// Poses in configuration files: `{xyz: [x, y, z], rpy_deg: [roll, pitch, yaw]}` with
// R = Rz(yaw) Ry(pitch) Rx(roll), metres and degrees.
#include <string>

#include <Eigen/Geometry>

#include "common/runtime/config.hpp"

namespace tp {

// Reads the pose section `key` of `node`; absent keys keep the values of `fallback`.
// Throws ConfigError for lists of the wrong size or non-finite values.
Eigen::Isometry3d ReadPose(const ConfigNode& node, const std::string& key,
                           const Eigen::Isometry3d& fallback = Eigen::Isometry3d::Identity());

// R = Rz(yaw) Ry(pitch) Rx(roll) from degrees.
Eigen::Matrix3d RotationFromRpyDeg(double roll_deg, double pitch_deg, double yaw_deg);

}  // namespace tp
