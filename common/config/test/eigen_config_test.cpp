#include "common/config/eigen_config.hpp"

#include <gtest/gtest.h>

namespace tp {
namespace {

TEST(PoseConfig, ReadsTranslationAndRollPitchYaw) {
  const ConfigNode root = ConfigNode::LoadString("X: {xyz: [1, 2, 3], rpy_deg: [0, 0, 90]}");
  const Eigen::Isometry3d X = ReadPose(root, "X");
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  // yaw 90 deg: x axis of the frame points along y of the parent.
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  root.CheckAllKeysUsed();
}

TEST(PoseConfig, ComposesRpyAsYawPitchRoll) {
  // Rz(yaw) Ry(pitch) Rx(roll): roll 90 then yaw 90 maps the frame's z axis onto the parent's x.
  const Eigen::Matrix3d R = RotationFromRpyDeg(90, 0, 90);
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
}

TEST(PoseConfig, AbsentKeysKeepTheFallback) {
  Eigen::Isometry3d fallback = Eigen::Isometry3d::Identity();
  fallback.translation() = Eigen::Vector3d(-2.5, -2.5, 0);
  fallback.linear() = RotationFromRpyDeg(10, -20, 30);
  const ConfigNode root = ConfigNode::LoadString("other: 1");
  const Eigen::Isometry3d X = ReadPose(root, "X", fallback);
  EXPECT_TRUE(X.isApprox(fallback, 1e-12));
}

TEST(PoseConfig, RejectsWrongSizes) {
  const ConfigNode root = ConfigNode::LoadString("X: {xyz: [1, 2]}");
  EXPECT_THROW(ReadPose(root, "X"), ConfigError);
}

}  // namespace
}  // namespace tp
