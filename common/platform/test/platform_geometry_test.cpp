#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/platform/platform_geometry.hpp"

namespace tp {
namespace {

using ::testing::HasSubstr;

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

TEST(ResolveConfigPath, IsRelativeToTheFileTheKeyCameFrom) {
  const std::string dir = ::testing::TempDir() + "/tp_resolve";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/sim.yaml") << "platform_file: platform.yaml\n";
  const ConfigNode n = ConfigNode::LoadFile(dir + "/sim.yaml");
  EXPECT_EQ(ResolveConfigPath(n, "platform.yaml"), dir + "/platform.yaml");
  EXPECT_EQ(ResolveConfigPath(n, "/abs/p.yaml"), "/abs/p.yaml");
  const ConfigNode s = ConfigNode::LoadString("{}");
  EXPECT_EQ(ResolveConfigPath(s, "platform.yaml"), std::string(std::getenv("TP_ROOT")) + "/config/platform.yaml");
}

}  // namespace
}  // namespace tp
