#include "common/config/model_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace tp {
namespace {

using ::testing::HasSubstr;

TEST(Vishard7Config, DefaultsAreTheTablesAndKeysOverrideThem) {
  const Vishard7Model d = LoadVishard7Model(ConfigNode::Empty());
  EXPECT_EQ(d.l2, 0.35);
  EXPECT_EQ(d.l4v, 0.3411);
  EXPECT_NEAR(d.qd_max[0] * d.MetresPerRadian(), 0.895, 1e-3);  // 5370 rpm x 10 mm
  EXPECT_EQ(d.force_vertical_max, 533.0);
  const ConfigNode n = ConfigNode::LoadString(R"(
l2_m: 0.30
joints:
  q1: {min_m: -0.2, max_m: 0.25}
  q3: {v_max_rad_s: 3.0}
workspace: {r_max_m: 0.55}
peak: {force_horizontal_N: 100}
)", "test.yaml");
  const Vishard7Model m = LoadVishard7Model(n);
  n.CheckAllKeysUsed();
  EXPECT_EQ(m.l2, 0.30);
  EXPECT_NEAR(m.q_min[0] * m.MetresPerRadian(), -0.2, 1e-12);
  EXPECT_NEAR(m.q_max[0] * m.MetresPerRadian(), 0.25, 1e-12);
  EXPECT_EQ(m.qd_max[2], 3.0);
  EXPECT_EQ(m.r_max, 0.55);
  EXPECT_EQ(m.force_horizontal_max, 100.0);
}

TEST(Vishard7Config, InconsistentLimitsAreRejectedNamingTheKey) {
  auto load = [](const std::string& text) {
    return LoadVishard7Model(ConfigNode::LoadString(text, "arm.yaml"));
  };
  EXPECT_THROW(load("joints: {q3: {max_deg: 10}}"), ConfigError);
  EXPECT_THROW(load("joints: {q6: {min_deg: -10}}"), ConfigError);
  EXPECT_THROW(load("joints: {q2: {min_deg: 50, max_deg: 40}}"), ConfigError);
  EXPECT_THROW(load("workspace: {r_min_m: 0.6, r_max_m: 0.5}"), ConfigError);
  EXPECT_THROW(load("l2_m: -1"), ConfigError);
  try {
    load("joints: {q3: {max_deg: 10}}");
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("q3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("arm.yaml"), std::string::npos) << e.what();
  }
}

TEST(LoadWheelGeometry, ReadsPositionsAndLimits) {
  const ConfigNode n = ConfigNode::LoadString(R"(
wheels:
  positions: {fl: [0.4, 0.3], fr: [0.4, -0.3], rl: [-0.4, 0.3], rr: [-0.4, -0.3]}
  steer_rate_max: 2.5
  speed_max: 1.6
)");
  const WheelGeometry g = LoadWheelGeometry(n.Child("wheels"));
  EXPECT_EQ(g.p_PW[0], Eigen::Vector2d(0.4, 0.3));
  EXPECT_EQ(g.p_PW[3], Eigen::Vector2d(-0.4, -0.3));
  EXPECT_EQ(g.steer_rate_max, 2.5);
  EXPECT_EQ(g.speed_max, 1.6);
  EXPECT_EQ(g.accel_max, WheelGeometry{}.accel_max);
  n.CheckAllKeysUsed();
}

TEST(LoadWheelGeometry, RejectsBadValuesNamingTheKey) {
  auto load = [](const std::string& yaml) {
    LoadWheelGeometry(ConfigNode::LoadString(yaml, "p.yaml").Child("wheels"));
  };
  try {
    load("wheels: {speed_max: 9}");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("p.yaml: key 'wheels.speed_max'"));
  }
  EXPECT_THROW(load("wheels: {positions: {fl: [0.35, -0.3]}}"), ConfigError);  // on top of fr
  EXPECT_THROW(load("wheels: {positions: {rr: [0.01, 0.0]}}"), ConfigError);   // at the centre
  EXPECT_THROW(load("wheels: {positions: {rr: [0.1]}}"), ConfigError);         // not [x, y]
  EXPECT_THROW(load("wheels: {steer_angle_max: 1.0}"), ConfigError);           // < pi/2
}

TEST(LoadWheelGeometryFile, ReadsTheShippedConfigAndRejectsUnknownWheelKeys) {
  const char* root = std::getenv("TP_ROOT");
  ASSERT_NE(root, nullptr);
  const WheelGeometry g = LoadWheelGeometryFile(std::string(root) + "/config/platform.yaml");
  EXPECT_GT(g.p_PW[0].x(), 0);
  EXPECT_GT(g.p_PW[0].y(), 0);  // FL: front left
  const std::string path = ::testing::TempDir() + "/bad_platform.yaml";
  std::ofstream(path) << "rate_hz: 250\nwheels:\n  spede_max: 1.0\n";
  try {
    LoadWheelGeometryFile(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("wheels.spede_max"));
  }
}

TEST(ResolveConfigPath, IsRelativeToTheFileTheKeyCameFromElseToTheConfigFolder) {
  const std::string dir = ::testing::TempDir() + "/tp_resolve";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/sim.yaml") << "platform_file: platform.yaml\n";
  const ConfigNode n = ConfigNode::LoadFile(dir + "/sim.yaml");
  EXPECT_EQ(ResolveConfigPath(n, "platform.yaml"),
            (std::filesystem::path(dir) / "platform.yaml").lexically_normal().string());
  EXPECT_EQ(ResolveConfigPath(n, "/abs/p.yaml"), "/abs/p.yaml");
  const ConfigNode s = ConfigNode::LoadString("{}");
  EXPECT_EQ(ResolveConfigPath(s, "platform.yaml"), std::string(std::getenv("TP_ROOT")) + "/config/platform.yaml");
  const ConfigNode named = ConfigNode::LoadString("{}", "/etc/tp/remote_sim.yaml");
  EXPECT_EQ(ResolveConfigPath(named, "scenes/../scenes/room.yaml"), "/etc/tp/scenes/room.yaml");
}

TEST(Vishard7Mounting, DefaultsAreMirroredAndKeysOverrideThem) {
  const Vishard7Mounting l = LoadVishard7Mounting(ConfigNode::Empty(), "left");
  const Vishard7Mounting r = LoadVishard7Mounting(ConfigNode::Empty(), "right");
  EXPECT_EQ(l.p_PN_P.y(), -r.p_PN_P.y());
  EXPECT_EQ(l.p_PN_P.z(), 0.95);
  const Vishard7Mounting m =
      LoadVishard7Mounting(ConfigNode::LoadString("{p_PN_P_m: [0.2, 0.3, 1.0], yaw_PN_rad: 0.5}"), "left");
  const Eigen::Isometry3d X = m.X_PN();
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(0.2, 0.3, 1.0)).norm(), 0, 1e-12);
  EXPECT_NEAR(X.linear()(1, 0), std::sin(0.5), 1e-12);
  EXPECT_THROW(LoadVishard7Mounting(ConfigNode::LoadString("{yaw_PN_rad: 4}"), "left"), ConfigError);
}

}  // namespace
}  // namespace tp
