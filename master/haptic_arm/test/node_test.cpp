// tp-haptic-arm's node on an in-memory bus, answered by the ArmSim mechanics; and its config file.
#include "master/haptic_arm/node.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include "master/arm_sim/arm_sim.hpp"
#include "common/testing/capture_bus.hpp"
#include "common/testing/estop_station.hpp"

namespace tp {
namespace {

std::string ConfigPath() {
  const char* root = std::getenv("TP_ROOT");
  return std::string(root ? root : ".") + "/config/haptic_arm.yaml";
}

// The node plus a simulated arm on a CaptureBus, cycled by hand in simulated time (1 kHz).
struct NodeRig {
  NodeRig() : cfg(LoadHapticArmConfig(ConfigNode::Empty(), "left")), sim(ArmSimConfig{}, cfg.model, 5) {
    for (const char* c : {"HAPTIC_LEFT_COMMAND", "HAPTIC_LEFT_STATE", "TP_HEARTBEAT"}) bus.Record(c);
    node = std::make_unique<HapticArmNode>(bus, cfg, MakeHapticDevice(bus, cfg));
  }

  void Cycle(const haptic_sensor_t* override_sensor = nullptr) {
    now += 0.001;
    haptic_sensor_t s{};
    sim.FillSensor(&s);
    if (override_sensor) s = *override_sensor;
    s.seq = ++seq;
    bus.Deliver("HAPTIC_LEFT_SENSOR", s, now);
    bus.Deliver(channels::kEstop, station.Next(), now);
    node->Cycle(now, 0.001, nullptr);
    if (bus.Last("HAPTIC_LEFT_COMMAND", &command)) sim.ApplyCommand(command);
    bus.Last("HAPTIC_LEFT_STATE", &state);
    bus.Last("TP_HEARTBEAT", &heartbeat);
    sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  void Estop(bool engage) {
    if (engage) station.Engage(); else station.Release();
  }

  testutil::CaptureBus bus;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  HapticArmConfig cfg;
  ArmSim sim;
  std::unique_ptr<HapticArmNode> node;
  haptic_command_t command{};
  haptic_state_t state{};
  heartbeat_t heartbeat{};
  double now = 10.0;
  int64_t seq = 0;
};

TEST(HapticArmNode, PublishesTheStateEveryCycleAndAHeartbeat) {
  NodeRig rig;
  for (int i = 0; i < 400; ++i) rig.Cycle();
  EXPECT_EQ(rig.bus.count("HAPTIC_LEFT_STATE"), 400);
  EXPECT_EQ(rig.bus.count("HAPTIC_LEFT_COMMAND"), 400);
  EXPECT_EQ(rig.bus.count("TP_HEARTBEAT"), 4);  // 10 Hz over 0.4 s
  EXPECT_EQ(rig.heartbeat.process, "tp-haptic-arm-left");
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::RUNNING});
  EXPECT_GE(rig.heartbeat.rx_messages, 300);
  EXPECT_EQ(rig.state.flags & haptic_state_t::FLAG_HOLDING, 0);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_PLATFORM_STALE);  // nobody sends PLATFORM_STATE
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_FEEDBACK_STALE);
  EXPECT_EQ(rig.sim.rejected_commands(), 0);
}

TEST(HapticArmNode, RejectsInvalidSensorMessagesCountsThemAndHolds) {
  NodeRig rig;
  for (int i = 0; i < 300; ++i) rig.Cycle();
  haptic_sensor_t bad{};
  rig.sim.FillSensor(&bad);
  bad.q[2] = NAN;
  for (int i = 0; i < 200; ++i) rig.Cycle(&bad);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_SENSOR_STALE);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_HOLDING);
  EXPECT_FALSE(rig.command.enable);
  EXPECT_GE(rig.heartbeat.rx_rejected, 100);
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::SAFE_STOP});
  EXPECT_GE(rig.heartbeat.rx_stale_events, 1);
}

TEST(HapticArmNode, EstopHoldsUntilAReleaseAndAnEnable) {
  NodeRig rig;
  for (int i = 0; i < 300; ++i) rig.Cycle();
  ASSERT_TRUE(rig.command.enable);
  rig.Estop(true);
  rig.Cycle();
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_ESTOP);
  EXPECT_FALSE(rig.command.enable);
  rig.Estop(false);
  for (int i = 0; i < 200; ++i) rig.Cycle();
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_ESTOP) << "released, not enabled: still holding";
  EXPECT_FALSE(rig.command.enable);
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::HOLD});
  rig.station.Enable();
  rig.Cycle();
  EXPECT_FALSE(rig.state.flags & haptic_state_t::FLAG_ESTOP);
  EXPECT_TRUE(rig.command.enable);
}

TEST(HapticArmNode, HoldsWithoutItsEstopStation) {
  NodeRig rig;
  for (int i = 0; i < 300; ++i) rig.Cycle();
  ASSERT_TRUE(rig.command.enable);
  // The station falls silent: engaged after its 0.5 s timeout, within one cycle.
  for (int i = 0; i < 500; ++i) {
    rig.now += 0.001;
    rig.node->Cycle(rig.now, 0.001, nullptr);
  }
  rig.bus.Last("HAPTIC_LEFT_STATE", &rig.state);
  EXPECT_FALSE(rig.state.flags & haptic_state_t::FLAG_ESTOP) << "0.5 s of silence";
  rig.now += 0.0015;
  rig.node->Cycle(rig.now, 0.001, nullptr);
  rig.bus.Last("HAPTIC_LEFT_STATE", &rig.state);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_ESTOP) << "0.5015 s of silence";
}

TEST(HapticArmNode, RejectsImplausiblePlatformAndWrenchMessages) {
  platform_state_t p{};
  EXPECT_EQ(ValidatePlatformState(p), "");
  p.psi = NAN;
  EXPECT_NE(ValidatePlatformState(p), "");
  p.psi = 0;
  p.vx = 50;
  EXPECT_NE(ValidatePlatformState(p), "");
  wrench_t w{};
  EXPECT_EQ(ValidateWrench(w), "");
  w.torque[2] = INFINITY;
  EXPECT_NE(ValidateWrench(w), "");
  haptic_sensor_t s{};
  const Vishard7Model m;
  for (int i = 0; i < 7; ++i) s.q[i] = HomeConfiguration(m)[i];
  EXPECT_EQ(ValidateSensor(s, m), "");
  s.grip = 2;
  EXPECT_NE(ValidateSensor(s, m), "");
  s.grip = 0;
  s.q[5] = -1.0;  // far beyond the q6 limit
  EXPECT_NE(ValidateSensor(s, m), "");
}

TEST(HapticArmConfig, TheShippedFileLoadsForBothSidesAndUsesEveryKey) {
  const ConfigNode root = ConfigNode::LoadFile(ConfigPath());
  const HapticArmConfig left = LoadHapticArmConfig(root, "left");
  const HapticArmConfig right = LoadHapticArmConfig(root, "right");
  root.CheckAllKeysUsed();
  // The file states the defaults.
  const HapticArmConfig d = LoadHapticArmConfig(ConfigNode::Empty(), "left");
  EXPECT_EQ(left.model.qd_max, d.model.qd_max);
  EXPECT_EQ(left.model.q_min, d.model.q_min);
  EXPECT_EQ(left.model.q_max, d.model.q_max);
  EXPECT_EQ(left.model.qdd_max, d.model.qdd_max);
  EXPECT_EQ(left.mounting.p_PN_P, d.mounting.p_PN_P);
  EXPECT_NEAR(left.optimum.r_opt, 0.42, 0.005);
  EXPECT_NEAR(left.mounting.p_PN_P.y(), -0.25, 1e-12);
  EXPECT_NEAR(right.mounting.p_PN_P.y(), 0.25, 1e-12);
  EXPECT_EQ(right.SideUpper(), "RIGHT");
}

TEST(HapticArmConfig, UnknownKeysAndBadValuesAreErrorsNamingFileAndKey) {
  const ConfigNode typo = ConfigNode::LoadString("admittance: {mass_horizonal_kg: 2}", "arm.yaml");
  LoadHapticArmConfig(typo, "left");
  try {
    typo.CheckAllKeysUsed();
    ADD_FAILURE() << "unknown key accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mass_horizonal_kg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("arm.yaml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadHapticArmConfig(ConfigNode::LoadString("admittance: {mass_vertical_kg: 0}"), "left"),
               ConfigError);
  EXPECT_THROW(LoadHapticArmConfig(ConfigNode::LoadString("device: jr3"), "left"), ConfigError);
  EXPECT_THROW(LoadHapticArmConfig(ConfigNode::LoadString("timeouts: {sensor_s: 0.001}"), "left"),
               ConfigError);
  EXPECT_THROW(LoadHapticArmConfig(ConfigNode::Empty(), "middle"), ConfigError);
}

}  // namespace
}  // namespace tp
