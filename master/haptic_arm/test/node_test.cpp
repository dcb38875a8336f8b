// tp-haptic-arm's node on an in-memory bus with each device implementation (the sim device
// answered by the ArmSim mechanics, the ideal device); and its config file.
#include "master/haptic_arm/node.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include "master/arm_sim/arm_sim.hpp"
#include "master/haptic_arm/ideal_device.hpp"
#include "common/testing/capture_bus.hpp"
#include "common/testing/estop_station.hpp"

namespace tp {
namespace {

std::string ConfigPath() {
  const char* root = std::getenv("TP_ROOT");
  return std::string(root ? root : ".") + "/config/haptic_arm.yaml";
}

// The node plus an arm, cycled by hand in simulated time (1 kHz) on a CaptureBus. The arm is
// the device `backend` names: "sim", the SimHapticDevice answered over the bus by the ArmSim
// mechanics (as tp-master-sim does); "ideal", the in-process IdealHapticDevice.
struct NodeRig {
  explicit NodeRig(const std::string& backend)
      : cfg(Config(backend)), sim(ArmSimConfig{}, cfg.model, 5) {
    for (const char* c : {"HAPTIC_LEFT_COMMAND", "HAPTIC_LEFT_STATE", "TP_HEARTBEAT"}) bus.Record(c);
    std::unique_ptr<HapticDevice> device = MakeHapticDevice(bus, cfg);
    ideal = dynamic_cast<IdealHapticDevice*>(device.get());
    node = std::make_unique<HapticArmNode>(bus, cfg, std::move(device));
  }
  static HapticArmConfig Config(const std::string& backend) {
    HapticArmConfig c = LoadHapticArmConfig(ConfigNode::Empty(), "left");
    c.device_backend = backend;
    return c;
  }

  void Cycle(const haptic_sensor_t* override_sensor = nullptr) {
    now += 0.001;
    if (ideal) {
      ideal->SetOperatorWrench(f_hand_N, tau_hand_N);
      if (override_sensor) ideal->Inject(*override_sensor);
    } else {
      haptic_sensor_t s{};
      sim.FillSensor(&s);
      if (override_sensor) s = *override_sensor;
      s.seq = ++seq;
      bus.Deliver("HAPTIC_LEFT_SENSOR", s, now);
    }
    bus.Deliver(channels::kEstop, station.Next(), now);
    node->Cycle(now, 0.001, nullptr);
    if (ideal) {
      command = ideal->last_command();
    } else if (bus.Last("HAPTIC_LEFT_COMMAND", &command)) {
      sim.ApplyCommand(command);
    }
    bus.Last("HAPTIC_LEFT_STATE", &state);
    bus.Last("TP_HEARTBEAT", &heartbeat);
    sim.Step(0.001, f_hand_N, tau_hand_N);
  }
  void Estop(bool engage) {
    if (engage) station.Engage(); else station.Release();
  }
  // Commands the arm took (sim: published on HAPTIC_LEFT_COMMAND; ideal: written to it).
  int64_t commands() const { return ideal ? ideal->commands_taken() : bus.count("HAPTIC_LEFT_COMMAND"); }
  int64_t rejected_commands() const { return ideal ? ideal->rejected_commands() : sim.rejected_commands(); }
  Vector7d q() const { return ideal ? ideal->q() : sim.q(); }

  testutil::CaptureBus bus;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  HapticArmConfig cfg;
  ArmSim sim;  // the sim backend's mechanics (stepped but unused with "ideal")
  IdealHapticDevice* ideal = nullptr;  // owned by the node
  std::unique_ptr<HapticArmNode> node;
  Eigen::Vector3d f_hand_N = Eigen::Vector3d::Zero(), tau_hand_N = Eigen::Vector3d::Zero();
  haptic_command_t command{};
  haptic_state_t state{};
  heartbeat_t heartbeat{};
  double now = 10.0;
  int64_t seq = 0;
};

// Every node test runs on both devices: the safety around the device is the node's, not theirs.
class HapticArmNodeTest : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Devices, HapticArmNodeTest, ::testing::Values("sim", "ideal"),
                         [](const auto& info) { return info.param; });

TEST_P(HapticArmNodeTest, PublishesTheStateEveryCycleAndAHeartbeat) {
  NodeRig rig(GetParam());
  for (int i = 0; i < 400; ++i) rig.Cycle();
  EXPECT_EQ(rig.bus.count("HAPTIC_LEFT_STATE"), 400);
  EXPECT_EQ(rig.commands(), 400);
  EXPECT_EQ(rig.bus.count("TP_HEARTBEAT"), 4);  // 10 Hz over 0.4 s
  EXPECT_EQ(rig.heartbeat.process, "tp-haptic-arm-left");
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::RUNNING});
  EXPECT_GE(rig.heartbeat.rx_messages, 300);
  EXPECT_EQ(rig.state.flags & haptic_state_t::FLAG_HOLDING, 0);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_PLATFORM_STALE);  // nobody sends PLATFORM_STATE
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_FEEDBACK_STALE);
  EXPECT_EQ(rig.rejected_commands(), 0);
}

TEST_P(HapticArmNodeTest, RejectsInvalidSensorMessagesCountsThemAndHolds) {
  NodeRig rig(GetParam());
  for (int i = 0; i < 300; ++i) rig.Cycle();
  haptic_sensor_t bad{};
  for (int i = 0; i < 7; ++i) bad.q[i] = rig.q()[i];
  bad.q[2] = NAN;
  for (int i = 0; i < 200; ++i) rig.Cycle(&bad);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_SENSOR_STALE);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_HOLDING);
  EXPECT_FALSE(rig.command.enable);
  EXPECT_GE(rig.heartbeat.rx_rejected, 100);
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::SAFE_STOP});
  EXPECT_GE(rig.heartbeat.rx_stale_events, 1);
}

TEST_P(HapticArmNodeTest, EstopHoldsUntilAReleaseAndAnEnable) {
  NodeRig rig(GetParam());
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

TEST_P(HapticArmNodeTest, HoldsWithoutItsEstopStation) {
  NodeRig rig(GetParam());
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

TEST_P(HapticArmNodeTest, AFaultReportedByTheDeviceHolds) {
  NodeRig rig(GetParam());
  for (int i = 0; i < 300; ++i) rig.Cycle();
  ASSERT_TRUE(rig.command.enable);
  if (rig.ideal) rig.ideal->SetFault(1); else rig.sim.SetFault(1);
  for (int i = 0; i < 3; ++i) rig.Cycle();
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_DEVICE_FAULT);
  EXPECT_TRUE(rig.state.flags & haptic_state_t::FLAG_HOLDING);
  EXPECT_FALSE(rig.command.enable);
}

// Where the two devices should agree: the same push on the handle moves it the same way through
// the admittance (the sim's joint loops lag the references by a few ms and its sensor has an
// offset the tare removes and 0.05 N of noise; the ideal device has neither).
TEST(HapticArmDevices, TheIdealDeviceMovesLikeTheSimulatedArm) {
  NodeRig sim("sim"), ideal("ideal");
  for (NodeRig* r : {&sim, &ideal}) {
    for (int i = 0; i < 300; ++i) r->Cycle();  // tare, then running
    ASSERT_TRUE(r->command.enable) << r->cfg.device_backend;
    r->f_hand_N = Eigen::Vector3d(2.0, -1.5, 2.5);  // [N] on the handle, in N
  }
  const Eigen::Vector3d p0 = ForwardKinematics(sim.cfg.model, sim.q()).translation();
  EXPECT_LT((p0 - ForwardKinematics(ideal.cfg.model, ideal.q()).translation()).norm(), 1e-3);
  double max_gap = 0;
  for (int i = 0; i < 1000; ++i) {
    sim.Cycle();
    ideal.Cycle();
    const Eigen::Vector3d a = ForwardKinematics(sim.cfg.model, sim.q()).translation();
    const Eigen::Vector3d b = ForwardKinematics(ideal.cfg.model, ideal.q()).translation();
    max_gap = std::max(max_gap, (a - b).norm());
  }
  const Eigen::Vector3d moved = ForwardKinematics(ideal.cfg.model, ideal.q()).translation() - p0;
  EXPECT_GT(moved.norm(), 0.05) << "the push moved the handle (admittance: F/m t^2/2 before damping)";
  EXPECT_GT(moved.dot(ideal.f_hand_N.normalized()), 0.95 * moved.norm()) << "along the push";
  EXPECT_LT(max_gap, 0.002) << "handle positions of the two devices over 1 s of pushing";
  RecordProperty("moved_m", std::to_string(moved.norm()));
  RecordProperty("max_gap_m", std::to_string(max_gap));
  // The compensated operator force both report, in W (the rig's platform pose is the identity).
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sim.state.f_operator_W[i], ideal.state.f_operator_W[i], 0.3) << i;
  }
  for (NodeRig* r : {&sim, &ideal}) {
    EXPECT_EQ(r->state.flags & haptic_state_t::FLAG_HOLDING, 0) << r->cfg.device_backend;
    EXPECT_EQ(r->rejected_commands(), 0) << r->cfg.device_backend;
  }
}

TEST(HapticArmDevices, AnUnknownBackendIsRefusedNamingTheChoices) {
  try {
    LoadHapticArmConfig(ConfigNode::LoadString("device: {backend: vishard7}", "arm.yaml"), "left");
    ADD_FAILURE() << "unknown backend accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    for (const char* word : {"arm.yaml", "device.backend", "vishard7", "sim", "ideal"}) {
      EXPECT_NE(what.find(word), std::string::npos) << word << " in: " << what;
    }
  }
  HapticArmConfig c = LoadHapticArmConfig(ConfigNode::Empty(), "left");
  c.device_backend = "vishard7";
  testutil::CaptureBus bus;
  EXPECT_THROW(MakeHapticDevice(bus, c), ConfigError);
  EXPECT_EQ(HapticDeviceBackends(), (std::vector<std::string>{"sim", "ideal"}));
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
  EXPECT_THROW(LoadHapticArmConfig(ConfigNode::LoadString("device: {backend: jr3}"), "left"), ConfigError);
  EXPECT_THROW(LoadHapticArmConfig(ConfigNode::LoadString("timeouts: {sensor_s: 0.001}"), "left"),
               ConfigError);
  EXPECT_THROW(LoadHapticArmConfig(ConfigNode::Empty(), "middle"), ConfigError);
}

}  // namespace
}  // namespace tp
