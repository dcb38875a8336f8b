#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "master/wheel_sim/platform_sim.hpp"

namespace tp {
namespace {

using wheelcan::DecodeForController;
using wheelcan::DecodeResult;
using wheelcan::Kind;
using wheelcan::Message;

PlatformSimConfig Config() {
  PlatformSimConfig c;
  c.steer_time_constant_s = 0.03;
  c.drive_time_constant_s = 0.05;
  return c;
}

// Acceleration limit out of the way: the drive is a pure first-order lag, so a run at constant
// setpoint v for T >> tau covers v (T - tau).
PlatformSimConfig LagOnlyConfig() {
  PlatformSimConfig c = Config();
  c.geometry.accel_max = 50;
  return c;
}

// Sends the same setpoint to every wheel followed by a SYNC, as the controller does each cycle.
void Command(PlatformSim* sim, const std::array<double, 4>& angle, const std::array<double, 4>& speed,
             uint8_t counter, bool enable = true) {
  for (int i = 0; i < 4; ++i) {
    wheelcan::Setpoint s;
    s.angle = angle[i];
    s.speed = speed[i];
    s.enable = enable;
    s.counter = counter;
    sim->OnFrame(wheelcan::EncodeSetpoint(i, s));
  }
  sim->OnFrame(wheelcan::EncodeSync(counter));
}

// Runs `seconds` at a 4 ms controller cycle and 1 ms simulation steps.
void RunFor(PlatformSim* sim, double seconds, const std::array<double, 4>& angle,
         const std::array<double, 4>& speed, std::vector<CanFrame>* out = nullptr) {
  std::vector<CanFrame> frames;
  const int cycles = static_cast<int>(std::lround(seconds / 0.004));
  for (int k = 0; k < cycles; ++k) {
    Command(sim, angle, speed, static_cast<uint8_t>(k));
    for (int j = 0; j < 4; ++j) sim->Step(0.001, out ? out : &frames);
  }
}

TEST(PlatformSim, AnswersEverySyncWithOneStatusFramePerModule) {
  PlatformSim sim(Config());
  std::vector<CanFrame> out;
  Command(&sim, {0.1, 0.1, 0.1, 0.1}, {0, 0, 0, 0}, 42);
  sim.Step(0.001, &out);
  int status = 0, heartbeat = 0;
  for (const CanFrame& f : out) {
    Message m;
    ASSERT_EQ(DecodeForController(f, &m), DecodeResult::kOk);
    if (m.kind == Kind::kStatus) {
      ++status;
      EXPECT_EQ(m.status.sync_counter, 42);
    }
    heartbeat += m.kind == Kind::kHeartbeat;
  }
  EXPECT_EQ(status, 4);
  EXPECT_EQ(heartbeat, 4);
  out.clear();
  sim.Step(0.001, &out);  // no SYNC since: nothing due
  EXPECT_TRUE(out.empty());
}

TEST(PlatformSim, SteeringFollowsWithinItsRateAndAccelerationLimits) {
  PlatformSimConfig c = Config();
  PlatformSim sim(c);
  const double dt = 0.001;
  double prev_angle = 0, prev_rate = 0, max_rate = 0;
  std::vector<CanFrame> out;
  for (int k = 0; k < 2000; ++k) {
    if (k % 4 == 0) Command(&sim, {1.5, -1.5, 1.5, -1.5}, {0, 0, 0, 0}, static_cast<uint8_t>(k));
    sim.Step(dt, &out);
    const double rate = (sim.wheel_angle(0) - prev_angle) / dt;
    EXPECT_LE(std::abs(rate), c.geometry.steer_rate_max + 1e-9);
    EXPECT_LE(std::abs(rate - prev_rate), c.geometry.steer_accel_max * dt + 1e-9);
    EXPECT_LE(sim.wheel_angle(0), 1.5 + 1e-9) << "overshoot";
    max_rate = std::max(max_rate, std::abs(rate));
    prev_angle = sim.wheel_angle(0);
    prev_rate = rate;
  }
  EXPECT_NEAR(max_rate, c.geometry.steer_rate_max, 1e-9);  // a 1.5 rad turn reaches the limit
  EXPECT_NEAR(sim.wheel_angle(0), 1.5, 1e-4);
  EXPECT_NEAR(sim.wheel_angle(1), -1.5, 1e-4);
}

TEST(PlatformSim, DriveIsAFirstOrderLagUnderItsAccelerationLimit) {
  PlatformSimConfig c = Config();
  c.geometry.accel_max = 50;  // out of the way: pure first-order lag
  PlatformSim sim(c);
  RunFor(&sim, c.drive_time_constant_s, {0, 0, 0, 0}, {0.2, 0.2, 0.2, 0.2});
  // One time constant: 63 % (discretised at 1 ms, setpoint applied from the first SYNC).
  EXPECT_NEAR(sim.wheel_speed(0), 0.2 * (1 - std::exp(-1.0)), 0.005);
  PlatformSimConfig slow = Config();
  slow.geometry.accel_max = 1.0;
  PlatformSim sim2(slow);
  RunFor(&sim2, 0.1, {0, 0, 0, 0}, {1.0, 1.0, 1.0, 1.0});
  EXPECT_NEAR(sim2.wheel_speed(0), 0.1, 1e-9);  // 1 m/s^2 for 0.1 s
}

TEST(PlatformSim, IntegratesTheTruePoseOfAStraightRunAndAnInPlaceRotation) {
  PlatformSimConfig c = LagOnlyConfig();
  PlatformSim sim(c);
  sim.SetPose(1.0, 2.0, M_PI / 2);
  RunFor(&sim, 3.0, {0, 0, 0, 0}, {0.5, 0.5, 0.5, 0.5});
  // Facing +y in W: moves north. Lag: distance = 0.5 (T - tau) approximately.
  EXPECT_NEAR(sim.x(), 1.0, 1e-9);
  EXPECT_NEAR(sim.y() - 2.0, 0.5 * (3.0 - c.drive_time_constant_s), 0.005);
  EXPECT_NEAR(sim.vy(), 0.5, 1e-6);
  EXPECT_NEAR(sim.psi(), M_PI / 2, 1e-9);

  PlatformSim rot(c);
  const auto& p = c.geometry.p_PW;
  std::array<double, 4> angle{}, speed{};
  const double w = 0.5;
  for (int i = 0; i < 4; ++i) {
    angle[i] = std::atan2(p[i].x(), -p[i].y());  // tangential
    speed[i] = w * p[i].norm();
  }
  RunFor(&rot, 1.5, angle, {0, 0, 0, 0});  // turn the wheels first (2.28 rad at 3 rad/s)
  RunFor(&rot, 2.0, angle, speed);
  // Setpoints travel quantised (1e-4 rad, 1 mm/s): 0.23 m/s wheel speeds are 0.2 % off.
  EXPECT_NEAR(rot.x(), 0.0, 1e-5);
  EXPECT_NEAR(rot.y(), 0.0, 1e-5);
  EXPECT_NEAR(rot.psi_dot(), w, 0.5e-3 / 0.23 * w + 1e-6);
  EXPECT_NEAR(rot.psi(), w * (2.0 - c.drive_time_constant_s), 0.005);
}

TEST(PlatformSim, ReportsEncoderCountsOfTheDistanceTravelled) {
  PlatformSimConfig c = LagOnlyConfig();
  PlatformSim sim(c);
  std::vector<CanFrame> out;
  RunFor(&sim, 1.0, {0, 0, 0, 0}, {0.5, 0.5, 0.5, 0.5}, &out);
  uint16_t first = 0, last = 0;
  bool have_first = false;
  for (const CanFrame& f : out) {
    Message m;
    if (DecodeForController(f, &m) != DecodeResult::kOk || m.kind != Kind::kStatus || m.wheel != 0) continue;
    if (!have_first) first = m.status.encoder, have_first = true;
    last = m.status.encoder;
  }
  // About 0.5 m - lag at 20000 counts/m; the 16-bit counter wraps at 65536.
  const double travelled = static_cast<uint16_t>(last - first) / c.geometry.encoder_counts_per_m;
  EXPECT_NEAR(travelled, 0.5 * (1.0 - c.drive_time_constant_s), 0.005);
}

TEST(PlatformSim, ASilentModuleNeitherAnswersNorHeartbeats) {
  PlatformSim sim(Config());
  sim.SetModuleSilent(2, true);
  std::vector<CanFrame> out;
  RunFor(&sim, 0.2, {0, 0, 0, 0}, {0, 0, 0, 0}, &out);
  for (const CanFrame& f : out) {
    Message m;
    ASSERT_EQ(DecodeForController(f, &m), DecodeResult::kOk);
    EXPECT_NE(m.wheel, 2);
  }
  EXPECT_FALSE(out.empty());
}

TEST(PlatformSim, BrakesWhenSetpointsStopAndFlagsTheTimeout) {
  PlatformSimConfig c = Config();
  PlatformSim sim(c);
  RunFor(&sim, 1.0, {0, 0, 0, 0}, {0.5, 0.5, 0.5, 0.5});
  ASSERT_NEAR(sim.wheel_speed(0), 0.5, 1e-3);
  // Only SYNCs from now on (the controller's setpoint frames are lost).
  std::vector<CanFrame> out;
  for (int k = 0; k < 250; ++k) {
    sim.OnFrame(wheelcan::EncodeSync(static_cast<uint8_t>(k)));
    for (int j = 0; j < 4; ++j) sim.Step(0.001, &out);
  }
  EXPECT_NEAR(sim.wheel_speed(0), 0.0, 1e-6);
  Message m;
  bool flagged = false;
  for (auto it = out.rbegin(); it != out.rend(); ++it) {
    if (DecodeForController(*it, &m) == DecodeResult::kOk && m.kind == Kind::kStatus) {
      flagged = m.status.faults & wheelcan::kFaultSetpointTimeout;
      break;
    }
  }
  EXPECT_TRUE(flagged);
}

TEST(PlatformSim, RejectsAndCountsFramesThatDoNotDecode) {
  PlatformSim sim(Config());
  CanFrame bad = wheelcan::EncodeSetpoint(0, wheelcan::Setpoint{});
  bad.dlc = 3;
  sim.OnFrame(bad);
  sim.OnFrame(wheelcan::EncodeStatus(0, wheelcan::Status{}));  // not for the modules
  sim.OnFrame(wheelcan::EncodeSync(1));
  EXPECT_EQ(sim.counters().rejected(), 2);
  EXPECT_EQ(sim.counters().accepted, 1);
}

TEST(LoadPlatformSimConfig, ReadsTheGeometryFromThePlatformFileOrInline) {
  const ConfigNode inline_cfg = ConfigNode::LoadString(
      "wheels: {speed_max: 1.2}\ndrive_time_constant_s: 0.1\ninitial_pose: [1, 2, 0.5]\n");
  PlatformSimConfig c = LoadPlatformSimConfig(inline_cfg);
  EXPECT_EQ(c.geometry.speed_max, 1.2);
  EXPECT_EQ(c.drive_time_constant_s, 0.1);
  EXPECT_EQ(c.initial_y, 2.0);
  inline_cfg.CheckAllKeysUsed();
  // Default: platform.yaml beside the file, or $TP_ROOT/config/platform.yaml for strings.
  c = LoadPlatformSimConfig(ConfigNode::LoadString("{}"));
  EXPECT_EQ(c.geometry.p_PW[1], WheelGeometry{}.p_PW[1]);
  EXPECT_THROW(LoadPlatformSimConfig(ConfigNode::LoadString("platform_file: /nonexistent.yaml")),
               ConfigError);
  EXPECT_THROW(LoadPlatformSimConfig(ConfigNode::LoadString("setpoint_timeout_s: -1")), ConfigError);
}

}  // namespace
}  // namespace tp
