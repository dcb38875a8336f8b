#include <gtest/gtest.h>

#include "teleoperator/remote_model/robot_model.hpp"

namespace tp::remote {
namespace {

TEST(RemoteRobotModel, MountsTheArmsLikeTheOperatorsHapticArms) {
  const RemoteRobotModel m;
  EXPECT_TRUE(m.X_BA(Side::kLeft).translation().isApprox(Eigen::Vector3d(0.15, -0.25, 0.9)));
  EXPECT_TRUE(m.X_BA(Side::kRight).translation().isApprox(Eigen::Vector3d(0.15, 0.25, 0.9)));
  EXPECT_TRUE(m.X_BA(Side::kLeft).linear().isIdentity());
}

TEST(RemoteRobotModel, HomeConfigurationPutsTheHandsAtTheirHomePositions) {
  const RemoteRobotModel m;
  for (Side s : kSides) {
    const Eigen::Isometry3d X = ArmForwardKinematics(m.kinematics(s), m.HomeConfiguration(s));
    Eigen::Vector3d p = m.home_p_AH_left;
    if (s == Side::kRight) p.y() = -p.y();
    EXPECT_LT((X.translation() - p).norm(), 1e-12);
    EXPECT_TRUE(X.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  }
  // Elbows point outward: the left elbow at y < 0, the right one at y > 0.
  const ArmVector ql = m.HomeConfiguration(Side::kLeft), qr = m.HomeConfiguration(Side::kRight);
  EXPECT_LT(std::sin(ql[1]), 0.0);
  EXPECT_GT(std::sin(qr[1]), 0.0);
}

TEST(LoadRemoteRobotModel, EmptySectionGivesTheDefaults) {
  const RemoteRobotModel m = LoadRemoteRobotModel(ConfigNode::Empty());
  const RemoteRobotModel d;
  EXPECT_EQ(m.arm[0].q_min, d.arm[0].q_min);
  EXPECT_EQ(m.arm[1].qd_max, d.arm[1].qd_max);
  EXPECT_EQ(m.arm[0].elbow, 1);
  EXPECT_EQ(m.arm[1].elbow, -1);
  EXPECT_EQ(m.max_effort, d.max_effort);
  EXPECT_DOUBLE_EQ(m.mount_height, d.mount_height);
}

TEST(LoadRemoteRobotModel, ReadsTheShippedFile) {
  const std::string root = std::getenv("TP_ROOT") ? std::getenv("TP_ROOT") : ".";
  const RemoteRobotModel m = LoadRemoteRobotModelFile(root + "/config/remote_robot.yaml");
  EXPECT_DOUBLE_EQ(m.arm_spacing, 0.5);
  EXPECT_DOUBLE_EQ(m.arm_offset, 0.15);
  EXPECT_DOUBLE_EQ(m.arm[0].l2, 0.35);
}

TEST(LoadRemoteRobotModel, RejectsInconsistentValuesNamingTheKey) {
  try {
    LoadRemoteRobotModel(ConfigNode::LoadString("arm: {l2_m: 0.3, l3_m: 0.3, reach_max_m: 0.65}",
                                                "robot.yaml"));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.yaml: key 'arm.reach_max_m'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(LoadRemoteRobotModel(ConfigNode::LoadString("arm: {max_effort: [1, 2]}")),
               ConfigError);
  EXPECT_THROW(LoadRemoteRobotModel(ConfigNode::LoadString("arm: {elbow: sideways}")), ConfigError);
}

}  // namespace
}  // namespace tp::remote
