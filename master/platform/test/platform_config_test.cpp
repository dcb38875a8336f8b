#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "master/platform/platform_config.hpp"

namespace tp {
namespace {

using ::testing::HasSubstr;

std::string ShippedConfig() { return std::string(std::getenv("TP_ROOT")) + "/config/platform.yaml"; }

TEST(LoadPlatformNodeConfig, ReadsTheShippedFile) {
  const PlatformNodeConfig c = LoadPlatformNodeConfig(ConfigNode::LoadFile(ShippedConfig()));
  EXPECT_EQ(c.rate_hz, 250);
  EXPECT_EQ(c.can_backend, "lcm");
  EXPECT_EQ(c.cycle.strategy, Strategy::kManipulability);
  EXPECT_NEAR(c.cycle.controller.deadband_rotation, M_PI / 180, 1e-12);
  EXPECT_NEAR(c.cycle.arm_workspace.inner_half_angle, 80 * M_PI / 180, 1e-12);
  EXPECT_EQ(c.fallback_d_P, 0.4);
}

TEST(LoadPlatformNodeConfig, DefaultsEqualTheShippedFile) {
  const PlatformNodeConfig a = LoadPlatformNodeConfig(ConfigNode::Empty());
  const PlatformNodeConfig b = LoadPlatformNodeConfig(ConfigNode::LoadFile(ShippedConfig()));
  EXPECT_EQ(a.rate_hz, b.rate_hz);
  EXPECT_EQ(a.geometry.p_PW, b.geometry.p_PW);
  EXPECT_EQ(a.status_timeout_s, b.status_timeout_s);
  EXPECT_EQ(a.cycle.controller.speed_max, b.cycle.controller.speed_max);
  EXPECT_EQ(a.cycle.steering.rate_limit, b.cycle.steering.rate_limit);
  EXPECT_EQ(a.cycle.steering.align_full_error, b.cycle.steering.align_full_error);
  EXPECT_EQ(a.cycle.steering.align_stop_error, b.cycle.steering.align_stop_error);
  EXPECT_EQ(a.cycle.steering.park_after_s, b.cycle.steering.park_after_s);
  EXPECT_EQ(a.cycle.controller.gain_translation, b.cycle.controller.gain_translation);
  EXPECT_EQ(a.cycle.controller.gain_rotation, b.cycle.controller.gain_rotation);
  EXPECT_EQ(a.stale_recovery_s, b.stale_recovery_s);
  EXPECT_EQ(a.cycle.arm_workspace.inner_radius_max, b.cycle.arm_workspace.inner_radius_max);
  EXPECT_EQ(a.fusion.time_constant_s, b.fusion.time_constant_s);
  EXPECT_NEAR(a.fusion.reset_angle, b.fusion.reset_angle, 0.03);  // 0.5 rad vs 30 deg
}

void ExpectError(const std::string& yaml, const std::string& what) {
  try {
    LoadPlatformNodeConfig(ConfigNode::LoadString(yaml, "platform.yaml"));
    ADD_FAILURE() << "accepted: " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("platform.yaml"));
    EXPECT_THAT(e.what(), HasSubstr(what)) << yaml;
  }
}

TEST(LoadPlatformNodeConfig, RejectsUnknownKeysAndOutOfRangeValuesNamingTheKey) {
  ExpectError("controler: {gain_translation: 1}", "controler");
  ExpectError("controller: {gain: 1}", "controller.gain");
  ExpectError("rate_hz: 100", "rate_hz");
  ExpectError("controller: {speed_max: 2.0}", "controller.speed_max");  // above 1.5 m/s
  ExpectError("strategy: fastest", "strategy");
  ExpectError("can: {backend: usb}", "can.backend");
  ExpectError("arm_workspace: {inner_radius_min: 0.6}", "arm_workspace.inner_radius_min");
  ExpectError("steering: {rate_limit: 5.0}", "steering.rate_limit");  // above the wheels' 3 rad/s
  ExpectError("can: {status_timeout_s: 0.005}", "can.status_timeout_s");
}

TEST(LoadPlatformNodeConfig, RefusesARateWhoseWorstCaseBusLoadExceedsSixtyPercent) {
  LoadPlatformNodeConfig(ConfigNode::LoadString("rate_hz: 500"));  // 53.5 % at 1 Mbit/s: fine
  ExpectError("rate_hz: 500\ncan: {bitrate: 500000}", "bus load");
}

}  // namespace
}  // namespace tp
