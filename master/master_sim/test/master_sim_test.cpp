#include "master/master_sim/master_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "common/can/wheel_protocol.hpp"
#include "common/testing/estop_station.hpp"
#include "common/geometry/geometry.hpp"
#include "master/tracking/tracking.hpp"

namespace tp {
namespace {

std::string Root() { return std::getenv("TP_ROOT"); }

// The shipped configuration with the built-in arm defaults (the test must not depend on
// config/haptic_arm.yaml's tuning) and the shipped platform file.
MasterSimConfig TestConfig(const Scenario& sc, const std::string& extra = "") {
  const std::string yaml = "haptic_arm_file: ''\nplatform: {platform_file: " + Root() +
                           "/config/platform.yaml}\n" + extra;
  return LoadMasterSimConfig(ConfigNode::LoadString(yaml, "test.yaml"), sc);
}

Scenario Load(const std::string& name) {
  return LoadScenarioFile(Root() + "/config/scenarios/" + name + ".yaml");
}

struct Rig {
  MemoryBus bus;
  Scenario scenario;
  MasterSimConfig config;
  std::vector<std::string> datagrams;
  MasterSim sim;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  Publisher<estop_t> estop_pub{bus, channels::kEstop};
  Rig(const std::string& name, const std::string& extra = "")
      : scenario(Load(name)),
        config(TestConfig(scenario, extra)),
        sim(bus, config, scenario, 1000.0, [this](const char* d, size_t n) {
          datagrams.emplace_back(d, n);
          return true;
        }) {}
  void Run(double seconds) {
    const int n = static_cast<int>(std::lround(seconds * 1000));
    for (int i = 0; i < n; ++i) {
      estop_pub.PublishAsIs(station.Next());
      bus.HandleAll();
      sim.Step(0.001);
      bus.HandleAll();
    }
  }
};

TEST(MasterSim, PlacesThePlatformSoTheHandlesStartUnderTheHands) {
  Rig rig("short_straight");
  const OperatorModel& op = rig.sim.operator_model();
  const Eigen::Vector3d hands = 0.5 * (op.p_des_W(0) + op.p_des_W(1));
  const Eigen::Vector3d handles = 0.5 * (rig.sim.handle(0).p_WE + rig.sim.handle(1).p_WE);
  EXPECT_NEAR((hands - handles).head<2>().norm(), 0.0, 1e-9);
  // The platform faces the operator: x_P points from the platform to the hands.
  EXPECT_NEAR(WrapAngle(rig.sim.platform().psi() - (op.walker().yaw() + M_PI)), 0.0, 1e-12);
  const Eigen::Vector2d to_hands = hands.head<2>() - Eigen::Vector2d(rig.sim.platform().x(), rig.sim.platform().y());
  EXPECT_GT(to_hands.dot(Eigen::Vector2d(std::cos(rig.sim.platform().psi()), std::sin(rig.sim.platform().psi()))), 0.3);
  // The left hand holds the left handle (y_P < 0).
  const Eigen::Vector3d left_P = rig.sim.X_WP().inverse() * rig.sim.handle(0).p_WE;
  EXPECT_LT(left_P.y(), 0.0);
}

TEST(MasterSim, PublishesSensorsEveryStepTruthAtItsRateAndTrackerFramesAt60Hz) {
  Rig rig("stand_still");
  Subscriber<haptic_sensor_t> left(rig.bus, channels::HapticSensor("LEFT"));
  Subscriber<haptic_sensor_t> right(rig.bus, channels::HapticSensor("RIGHT"));
  Subscriber<master_sim_truth_t> truth(rig.bus, kMasterSimTruthChannel);
  rig.Run(1.0);
  EXPECT_EQ(left.counters().accepted, 1000);
  EXPECT_EQ(right.counters().accepted, 1000);
  EXPECT_NEAR(truth.counters().accepted, 100, 1);
  EXPECT_NEAR(static_cast<double>(rig.datagrams.size()), 60, 1);
  const master_sim_truth_t t = truth.Latest()->msg;  // a copy: Latest() returns a temporary
  EXPECT_EQ(t.scenario, "stand_still");
  EXPECT_NEAR(t.sim_time_s, 0.991, 0.011);
  EXPECT_NEAR(t.grip, 1.0, 1e-12);  // gripped at 0.5 s over 0.3 s
  // Sensor grip follows the operator's trigger.
  EXPECT_NEAR(left.Latest()->msg.grip, 1.0, 1e-12);
}

TEST(MasterSim, TrackerDatagramsCarryTheTrueTorsoAndPlatform) {
  Rig rig("stand_still", "tracker: {dropout_probability: 0.0, occlusion_rate_hz: 0.0}");
  rig.Run(0.5);
  TrackingReceiver rx(LoadTrackingConfig(ConfigNode::Empty()), 0.0);
  for (const std::string& d : rig.datagrams) ASSERT_EQ(rx.OnDatagram(d.data(), d.size(), 1.0), dtrack::Error::kNone);
  tracking_operator_t op{};
  tracking_platform_t pl{};
  rx.FillOperator(1.0, &op);
  rx.FillPlatform(1.0, &pl);
  const Eigen::Vector3d p = rig.sim.operator_model().X_WO().translation();
  EXPECT_NEAR(op.p_WT[0], p.x(), 2e-3);
  EXPECT_NEAR(op.p_WT[1], p.y(), 2e-3);
  EXPECT_NEAR(op.p_WT[2], p.z(), 2e-3);
  EXPECT_NEAR(pl.x, rig.sim.platform().x(), 2e-3);
  EXPECT_NEAR(pl.y, rig.sim.platform().y(), 2e-3);
  EXPECT_NEAR(WrapAngle(pl.psi - rig.sim.platform().psi()), 0.0, 0.01);
}

TEST(MasterSim, WheelModulesAnswerSyncFramesOnTheLcmBus) {
  Rig rig("stand_still");
  QueueSubscriber<can_frame_t> rx(rig.bus, channels::kCanRx, 256);
  Publisher<can_frame_t> tx(rig.bus, channels::kCanTx);
  can_frame_t m{};
  ToLcm(wheelcan::EncodeSync(1), &m);
  tx.Publish(m);
  rig.bus.HandleAll();
  rig.Run(0.01);
  std::vector<Sample<can_frame_t>> frames;
  rx.Drain(&frames);
  int status = 0;
  for (const auto& s : frames) {
    CanFrame f;
    ASSERT_EQ(FromLcm(s.msg, &f), nullptr);
    wheelcan::Message msg;
    if (wheelcan::DecodeForController(f, &msg) == wheelcan::DecodeResult::kOk &&
        msg.kind == wheelcan::Kind::kStatus)
      ++status;
  }
  EXPECT_EQ(status, 4);  // one STATUS per module
}

TEST(MasterSim, JointCommandsMoveTheArmAndInvalidOnesAreRejected) {
  Rig rig("stand_still");
  Publisher<haptic_command_t> cmd(rig.bus, channels::HapticCommand("RIGHT"));
  const Vector7d q0 = rig.sim.arm(1).q();
  haptic_command_t m{};
  for (int i = 0; i < 7; ++i) m.q_ref[i] = q0[i];
  m.q_ref[1] += 0.05;  // q2 by 0.05 rad
  m.enable = true;
  for (int k = 0; k < 500; ++k) {
    cmd.Publish(m);
    rig.bus.HandleAll();
    rig.sim.Step(0.001);
  }
  EXPECT_NEAR(rig.sim.arm(1).q()[1], q0[1] + 0.05, 5e-3);
  EXPECT_NEAR(rig.sim.arm(0).q()[1], rig.sim.arm(0).q()[1], 0);
  m.q_ref[2] = NAN;
  cmd.Publish(m);
  rig.bus.HandleAll();
  rig.sim.Step(0.001);
  EXPECT_EQ(rig.sim.rx_counters().rejected, 1);
}

TEST(MasterSim, EstopMakesTheOperatorStandStill) {
  // The operator does not wait for the handles here (nothing moves them in this test).
  // Thresholds at the top of their ranges ([0.005, 2] m and [0.01, 3] m): the torso walks well
  // under 1 m here, so the hands never lag that far behind the handles.
  Rig rig("short_straight", "operator: {wait_error_start_m: 2.0, wait_error_stop_m: 3.0}");
  rig.Run(3.5);  // settle 2 s, then 1.5 s of walking
  const double s = rig.sim.operator_model().walker().s();
  ASSERT_GT(s, 0.2);
  ASSERT_EQ(rig.sim.operator_model().speed_scale(), 1.0);  // not waiting for the handles
  rig.station.Engage("test");
  rig.Run(2.0);
  EXPECT_TRUE(rig.sim.estopped());
  const double s_stopped = rig.sim.operator_model().walker().s();
  EXPECT_LT(s_stopped - s, 0.15);  // braking only
  rig.Run(1.0);
  EXPECT_DOUBLE_EQ(rig.sim.operator_model().walker().s(), s_stopped);
}

// The paper's path laid out in the 5 m room (config/scenes/room5x5.yaml: inner wall faces at
// +-2.5 m, pilasters 5 cm deep): with the platform where tp-master-sim puts it at S (the handles
// under the hands) and kept at that pose relative to the walking torso, the remote base's
// footprint (config/remote_robot.yaml base.length_m x width_m), which mirrors the platform,
// keeps clear of every wall along the whole walk of both presets. The real platform deviates from
// this nominal pose (it lags and weaves), hence the margin.
TEST(MasterSim, ThePaperPathKeepsTheRobotInsideTheRoom) {
  constexpr double kWallClearLine = 2.45;  // pilasters' faces [m]
  constexpr double kMargin = 0.1;          // [m]
  const ConfigNode base = ConfigNode::LoadFile(Root() + "/config/remote_robot.yaml").Child("base");
  const double half_l = 0.5 * base.Require<double>("length_m");
  const double half_w = 0.5 * base.Require<double>("width_m");
  const Scenario sc = Load("paper_path");
  for (const std::string style : {"unexperienced", "experienced"}) {
    MemoryBus bus;
    const MasterSimConfig config =
        LoadMasterSimConfig(ConfigNode::LoadFile(Root() + "/config/master_sim.yaml"), sc, style);
    MasterSim sim(bus, config, sc, 1000.0, [](const char*, size_t) { return true; });
    const Walker& start = sim.operator_model().walker();
    const Eigen::Rotation2Dd R_WO(start.yaw());
    const Eigen::Vector2d p_OP_O = R_WO.inverse() * (Eigen::Vector2d(sim.platform().x(), sim.platform().y()) - start.p());
    const double psi_OP = WrapAngle(sim.platform().psi() - start.yaw());
    Walker walker(sim.operator_model().plan());
    double clearance = 1e9, at_s = 0;
    while (!walker.done()) {
      walker.Step(0.01, 1.0);
      const Eigen::Vector2d p_WP = walker.p() + Eigen::Rotation2Dd(walker.yaw()) * p_OP_O;
      const Eigen::Rotation2Dd R_WP(walker.yaw() + psi_OP);
      for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0}) {
          const Eigen::Vector2d corner = p_WP + R_WP * Eigen::Vector2d(sx * half_l, sy * half_w);
          const double c = kWallClearLine - corner.cwiseAbs().maxCoeff();
          if (c < clearance) {
            clearance = c;
            at_s = walker.s();
          }
        }
      }
    }
    std::cout << "[ measured ] " << style << ": the base keeps " << clearance << " m from the walls (closest "
              << at_s << " m along the path)\n";
    EXPECT_GT(clearance, kMargin) << style << ", at " << at_s << " m along the path";
  }
}

}  // namespace
}  // namespace tp
