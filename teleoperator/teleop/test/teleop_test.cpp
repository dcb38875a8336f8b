// tp-teleop-arm and tp-teleop-base nodes on a capture bus, cycled by hand in simulated time.
// Truth: the remote arm's forward kinematics (round trip handle pose -> joints -> hand pose), the
// configured joint limits, rotation of the wrench by the site offset, and the P law.
#include "teleoperator/teleop/teleop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include "common/geometry/geometry.hpp"
#include "common/testing/capture_bus.hpp"
#include "common/testing/estop_station.hpp"
#include "tp/estop_t.hpp"

namespace tp::teleop {
namespace {

using remote::ArmVector;
using remote::Side;

std::string ConfigFile(const char* name) {
  const char* root = std::getenv("TP_ROOT");
  return std::string(root ? root : ".") + "/config/" + name;
}

struct ArmRig {
  explicit ArmRig(TeleopArmConfig config = LoadTeleopArmConfig(ConfigNode::LoadFile(ConfigFile("teleop_arm.yaml"))))
      : cfg(std::move(config)) {
    for (const char* c : {"REMOTE_LEFT_ARM_COMMAND", "REMOTE_LEFT_WRENCH", "TP_HEARTBEAT"}) bus.Record(c);
    node = std::make_unique<TeleopArmNode>(bus, cfg, Side::kLeft);
    q_robot = cfg.robot.HomeConfiguration(Side::kLeft);
    remote.base_x = 0.3;
    remote.base_y = -0.2;
    remote.base_psi = 0.4;
  }
  // The handle pose in W that corresponds to remote joint positions q (through the site offset).
  Eigen::Isometry3d HandleFor(const ArmVector& q) const {
    const Eigen::Isometry3d X_RH = PlanarPose(remote.base_x, remote.base_y, remote.base_psi) *
                                   cfg.robot.X_BA(Side::kLeft) *
                                   remote::ArmForwardKinematics(cfg.robot.kinematics(Side::kLeft), q);
    return cfg.site.X_RW().inverse() * X_RH;
  }
  // The handle pose in W, and on the platform: the platform is where the remote base is (mapped
  // back through the site offset), as when the base follows it exactly.
  void SetHandle(const Eigen::Isometry3d& X_WE) {
    const Eigen::Vector3d p_PE = PlanarPose(remote.base_x, remote.base_y, remote.base_psi).inverse() *
                                 cfg.site.X_RW() * X_WE.translation();
    for (int i = 0; i < 3; ++i) handle.p_WE_W[i] = X_WE.translation()[i];
    for (int i = 0; i < 3; ++i) handle.p_PE_P[i] = p_PE[i];
    ToWxyz(Eigen::Quaterniond(X_WE.linear()), handle.quat_WE);
  }
  // One cycle: the robot follows its last command exactly (an ideal servo), then the node runs.
  void Cycle(bool send_handle = true, bool send_remote = true) {
    now += 0.001;
    if (command.enable)
      for (int j = 0; j < 7; ++j) q_robot[j] = command.q[j];
    for (int j = 0; j < 7; ++j) remote.q_left[j] = q_robot[j];
    handle.seq = ++seq;
    remote.seq = seq;
    if (send_handle) bus.Deliver("HAPTIC_LEFT_STATE", handle, now);
    if (send_remote) bus.Deliver("REMOTE_STATE", remote, now);
    if (bridge) bus.Deliver("TP_BRIDGE_STATS", *bridge, now);
    bus.Deliver("TP_ESTOP", station.Next(), now);
    node->Step(now, 0.001, {}, now_utime);
    bus.Last("REMOTE_LEFT_ARM_COMMAND", &command);
    bus.Last("REMOTE_LEFT_WRENCH", &wrench);
    bus.Last("TP_HEARTBEAT", &heartbeat);
  }
  Eigen::Vector3d HandInW() const { return HandleFor(q_robot).translation(); }

  testutil::CaptureBus bus;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  TeleopArmConfig cfg;
  std::unique_ptr<TeleopArmNode> node;
  ArmVector q_robot;
  haptic_state_t handle{};
  remote_state_t remote{};
  remote_arm_command_t command{};
  wrench_t wrench{};
  heartbeat_t heartbeat{};
  std::optional<bridge_stats_t> bridge;  // TP_BRIDGE_STATS, when a bridge is in the way
  int64_t now_utime = 0;                 // 0: the node reads the wall clock
  double now = 5.0;
  int64_t seq = 0;
};

TEST(TeleopArm, RemoteHandReachesTheHandlePose) {
  TeleopArmConfig cfg = LoadTeleopArmConfig(ConfigNode::LoadFile(ConfigFile("teleop_arm.yaml")));
  cfg.site = SiteOffset{1.0, -2.0, 0.5};  // the remote world is shifted and turned
  ArmRig rig(cfg);
  ArmVector q_goal = rig.q_robot;
  q_goal[0] += 0.1;   // 10 cm up
  q_goal[1] += 0.3;   // SCARA moves
  q_goal[2] -= 0.2;
  q_goal[3] = -(q_goal[1] + q_goal[2]) + rig.cfg.robot.kinematics(Side::kLeft).q4_0;  // decoupling
  const Eigen::Isometry3d X_WE = rig.HandleFor(q_goal);
  rig.SetHandle(X_WE);
  for (int i = 0; i < 3000; ++i) rig.Cycle();
  EXPECT_TRUE(rig.command.enable);
  EXPECT_LT((rig.HandInW() - X_WE.translation()).norm(), 1e-6);
  const Eigen::Isometry3d X_got = rig.HandleFor(rig.q_robot);
  EXPECT_LT(Eigen::AngleAxisd(X_got.linear().transpose() * X_WE.linear()).angle(), 1e-6);
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::RUNNING});
}

// A clean shutdown: the robot is told to hold (enable = false), the node deactivates, and its last
// heartbeat, published at once, says so.
TEST(TeleopArm, AShutdownTellsTheRobotToHoldAndDeactivates) {
  ArmRig rig;
  rig.SetHandle(rig.HandleFor(rig.q_robot));
  for (int i = 0; i < 500; ++i) rig.Cycle();
  ASSERT_TRUE(rig.command.enable);
  ASSERT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::RUNNING});
  rig.node->Shutdown(rig.now + 1e-4);
  rig.bus.Last("REMOTE_LEFT_ARM_COMMAND", &rig.command);
  rig.bus.Last("TP_HEARTBEAT", &rig.heartbeat);
  EXPECT_FALSE(rig.command.enable);
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::STARTING});
  EXPECT_NE(rig.heartbeat.status.find("shut down"), std::string::npos) << rig.heartbeat.status;
  EXPECT_EQ(rig.node->lifecycle().state(), NodeState::kInactive);
}

// Passivity (common/tdpa): the hand pushes its environment along +x with 20 N; a handle moving
// into that force asks for work the operator side must have put into the channel first.
TEST(TeleopArm, ShortensTheHandMotionIntoAForceToTheHandlesEnergyAndReturnsTheDriftWithIt) {
  ArmRig rig;
  rig.remote.wrench_left[0] = 20.0;
  const Eigen::Isometry3d start = rig.HandleFor(rig.q_robot);
  rig.SetHandle(start);
  for (int i = 0; i < 200; ++i) rig.Cycle();  // engaged, the fed-back wrench settled
  const double gain = rig.cfg.force_feedback_gain;
  EXPECT_NEAR(rig.wrench.force[0], 20.0 * gain, 1e-6);
  // The handle moves 3 cm into the force over 0.3 s; the operator side has put nothing in.
  Eigen::Isometry3d X = start;
  for (int i = 0; i < 300; ++i) {
    X.translation().x() += 1e-4;
    rig.SetHandle(X);
    rig.Cycle();
  }
  for (int i = 0; i < 300; ++i) rig.Cycle();
  EXPECT_LT(rig.HandInW().x() - start.translation().x(), 0.002);
  EXPECT_NEAR(rig.wrench.drift_m, 0.03, 0.002);
  EXPECT_GT(rig.wrench.energy_dissipated_J[0], 0.9 * 20.0 * gain * 0.03);
  EXPECT_LT(rig.wrench.energy_out_J[0], 1e-3);
  // Now the operator side has put energy in: the drift returns and the hand reaches the handle.
  rig.handle.energy_in_J[0] = 10.0;
  for (int i = 0; i < 3000; ++i) rig.Cycle();
  EXPECT_LT((rig.HandInW() - X.translation()).norm(), 1e-4);
  EXPECT_LT(rig.wrench.drift_m, 1e-4);
  EXPECT_NEAR(rig.wrench.energy_out_J[0], 20.0 * gain * 0.03, 0.05 * 20.0 * gain * 0.03);
}

TEST(TeleopArm, FollowsMotionAgainstTheForceWithoutEnergyAndCountsItAsInput) {
  ArmRig rig;
  rig.remote.wrench_left[0] = 20.0;
  const Eigen::Isometry3d start = rig.HandleFor(rig.q_robot);
  rig.SetHandle(start);
  for (int i = 0; i < 200; ++i) rig.Cycle();
  Eigen::Isometry3d X = start;
  X.translation().x() -= 0.03;  // backing away from the environment gives energy to the channel
  for (int i = 0; i < 300; ++i) {
    rig.SetHandle(Eigen::Translation3d(-1e-4 * (i + 1), 0, 0) * start);
    rig.Cycle();
  }
  for (int i = 0; i < 2000; ++i) rig.Cycle();
  EXPECT_LT((rig.HandInW() - X.translation()).norm(), 1e-4);
  EXPECT_EQ(rig.wrench.drift_m, 0.0);
  EXPECT_NEAR(rig.wrench.energy_in_J[0], 20.0 * rig.cfg.force_feedback_gain * 0.03, 1e-3);
  EXPECT_EQ(rig.wrench.energy_dissipated_J[0], 0.0);
}

// Bounded age: with the bridge's clock offset (operator clock 3 s ahead here), a handle state
// sent more than handle_max_age_s ago holds the arm even though it arrived just now.
TEST(TeleopArm, HoldsOnAHandleStateOlderThanTheBoundThroughTheBridgesClockOffset) {
  ArmRig rig;
  rig.SetHandle(rig.HandleFor(rig.q_robot));
  constexpr int64_t kLocalUtime = 1'800'000'000'000'000, kOffsetUs = 3'000'000;
  for (int i = 0; i < 50; ++i) rig.Cycle();
  EXPECT_TRUE(rig.command.enable);  // no bridge: no offset estimate, no age check (utime 0 here)
  EXPECT_TRUE(std::isnan(rig.node->handle_age_s()));
  rig.bridge = bridge_stats_t{};
  rig.bridge->clock_offset_ms = 1e-3 * kOffsetUs;
  rig.bridge->clock_offset_uncertainty_ms = 50;
  rig.now_utime = kLocalUtime;
  for (const double age_s : {0.2, 1.5, 0.2}) {
    rig.handle.utime = kLocalUtime + kOffsetUs - static_cast<int64_t>(age_s * 1e6);
    for (int i = 0; i < 50; ++i) rig.Cycle();
    EXPECT_NEAR(rig.node->handle_age_s(), age_s - 0.05, 1e-6);
    EXPECT_EQ(rig.command.enable, age_s < 1.0) << age_s;
    EXPECT_EQ((rig.node->flags() & kArmHandleTooOld) != 0, age_s > 1.0) << age_s;
    if (age_s > 1.0) {
      EXPECT_NE(rig.node->status().find("older than 1 s"), std::string::npos);
    }
  }
}

TEST(TeleopArm, ReferencesRespectTheJointSpeedAndAccelerationLimits) {
  ArmRig rig;
  ArmVector q_goal = rig.q_robot;
  q_goal[1] += 1.0;
  rig.SetHandle(rig.HandleFor(q_goal));
  ArmVector q_prev = rig.q_robot, qd_prev = ArmVector::Zero();
  double peak_speed = 0;
  for (int i = 0; i < 2000; ++i) {
    rig.Cycle();
    for (int j = 0; j < 7; ++j) {
      const remote::AxisLimits lim = rig.cfg.robot.JointLimits(Side::kLeft, j);
      const double qd = (rig.command.q[j] - q_prev[j]) / 0.001;
      EXPECT_LE(std::abs(qd), lim.max_velocity * (1 + 1e-9) + 1e-9) << "joint " << j + 1;
      EXPECT_LE(std::abs(qd - qd_prev[j]) / 0.001, lim.max_acceleration * (1 + 1e-6) + 1e-6)
          << "joint " << j + 1 << " cycle " << i;
      if (j == 1) peak_speed = std::max(peak_speed, std::abs(qd));
      qd_prev[j] = qd;
      q_prev[j] = rig.command.q[j];
    }
  }
  // The big move of joint 2 reaches its speed limit (the limiter is not just slow).
  EXPECT_NEAR(peak_speed, rig.cfg.robot.JointLimits(Side::kLeft, 1).max_velocity, 1e-6);
}

// The handle moves at a constant 0.4 m/s for 0.3 s. With the handle's velocity fed forward the
// references keep the hand on it; as a target at rest, each joint lags it by the distance from
// which it brakes to rest on it, q_d^2 / (2 a) + q_d dt / 2 (TrackStep's law), mapped to the hand
// through the Jacobian.
double LagOfAHandleMovingAtConstantSpeed(bool feedforward, double* predicted_m = nullptr) {
  TeleopArmConfig cfg = LoadTeleopArmConfig(ConfigNode::LoadFile(ConfigFile("teleop_arm.yaml")));
  cfg.velocity_feedforward = feedforward;
  ArmRig rig(cfg);
  const Eigen::Isometry3d X_WE0 = rig.HandleFor(rig.q_robot);
  const Eigen::Vector3d v_W(0.4 * std::cos(0.3), 0.4 * std::sin(0.3), 0.0);
  Eigen::Isometry3d X_WE = X_WE0;
  for (int i = 0; i < 300; ++i) {
    X_WE.translation() = X_WE0.translation() + v_W * (i * 0.001);
    rig.SetHandle(X_WE);
    for (int k = 0; k < 3; ++k) rig.handle.v_WE_W[k] = v_W[k];
    rig.Cycle();
    EXPECT_FALSE(rig.node->flags() & (kArmIkClamped | kArmPassivity)) << "cycle " << i;
  }
  if (predicted_m) {
    const remote::ArmKinematics& k = rig.cfg.robot.kinematics(Side::kLeft);
    const Eigen::Matrix3d R_AW = (PlanarPose(rig.remote.base_x, rig.remote.base_y, rig.remote.base_psi) *
                                  rig.cfg.robot.X_BA(Side::kLeft)).linear().transpose();  // site offset 0
    const ArmVector qd = remote::ArmJointVelocities(k, rig.q_robot, R_AW * v_W, Eigen::Vector3d::Zero());
    ArmVector lag;
    for (int j = 0; j < 7; ++j) {
      const double a = rig.cfg.robot.JointLimits(Side::kLeft, j).max_acceleration;
      lag[j] = std::copysign(qd[j] * qd[j] / (2 * a) + std::abs(qd[j]) * 0.0005, qd[j]);
    }
    *predicted_m = (remote::ArmGeometricJacobian(k, rig.q_robot).topRows<3>() * lag).norm();
  }
  // The command of the last cycle answers the handle state it read.
  return (rig.HandInW() - X_WE.translation()).norm();
}

TEST(TeleopArm, AHandleMovingAtConstantSpeedIsFollowedWithoutLagWithItsVelocityFedForward) {
  double predicted = 0;
  const double with = LagOfAHandleMovingAtConstantSpeed(true);
  const double without = LagOfAHandleMovingAtConstantSpeed(false, &predicted);
  std::printf("[ measured ] hand lag at 0.4 m/s: %.3f mm fed forward, %.3f mm without (braking law %.3f mm)\n",
              with * 1e3, without * 1e3, predicted * 1e3);
  EXPECT_LT(with, 1e-4);
  EXPECT_NEAR(without, predicted, 0.3 * predicted);
  EXPECT_GT(without, 10 * with);
}

// The handle is carried by the moving remote base (it is still on the platform): the hand moves
// with the base and the arm's joints stay where they are.
TEST(TeleopArm, AHandleCarriedByTheMovingBaseAsksNoJointMotion) {
  ArmRig rig;
  const ArmVector q0 = rig.q_robot;
  const Eigen::Isometry3d X_AE = (PlanarPose(rig.remote.base_x, rig.remote.base_y, rig.remote.base_psi) *
                                  rig.cfg.robot.X_BA(Side::kLeft)).inverse() * rig.HandleFor(q0);
  rig.remote.base_vx = 0.5;
  rig.remote.base_vy = -0.3;
  rig.remote.base_psi_dot = 0.8;
  double qd_max = 0;
  for (int i = 0; i < 300; ++i) {
    rig.remote.base_x += rig.remote.base_vx * 0.001;
    rig.remote.base_y += rig.remote.base_vy * 0.001;
    rig.remote.base_psi += rig.remote.base_psi_dot * 0.001;
    const Eigen::Isometry3d X_WA = PlanarPose(rig.remote.base_x, rig.remote.base_y, rig.remote.base_psi) *
                                   rig.cfg.robot.X_BA(Side::kLeft);  // site offset 0: W' = W
    const Eigen::Isometry3d X_WE = X_WA * X_AE;
    rig.SetHandle(X_WE);
    const Eigen::Vector3d w(0, 0, rig.remote.base_psi_dot);
    const Eigen::Vector3d v = Eigen::Vector3d(rig.remote.base_vx, rig.remote.base_vy, 0) +
                              w.cross(X_WE.translation() - Eigen::Vector3d(rig.remote.base_x, rig.remote.base_y, 0));
    for (int k = 0; k < 3; ++k) {
      rig.handle.v_WE_W[k] = v[k];
      rig.handle.w_WE_W[k] = w[k];
    }
    rig.Cycle();
    for (int j = 0; j < 7; ++j) qd_max = std::max(qd_max, std::abs(rig.command.qd[j]));
  }
  EXPECT_LT(qd_max, 1e-3) << "the base's own motion was fed forward to the joints";
  EXPECT_LT((rig.q_robot - q0).norm(), 1e-4);
}

TEST(TeleopArm, AHandleStateWithANonFiniteOrImplausibleVelocityIsRejected) {
  haptic_state_t m{};
  m.quat_WE[0] = 1;
  EXPECT_EQ(ValidateHapticState(m), "");
  m.v_WE_W[1] = NAN;
  EXPECT_NE(ValidateHapticState(m), "");
  m.v_WE_W[1] = 0;
  m.w_WE_W[2] = 1e3;
  EXPECT_NE(ValidateHapticState(m).find("implausible"), std::string::npos);
}

TEST(TeleopArm, StaleHandleHoldsAtTheMeasuredConfigurationAndResumesWithoutAJump) {
  ArmRig rig;
  ArmVector q_goal = rig.q_robot;
  q_goal[1] += 0.5;
  rig.SetHandle(rig.HandleFor(q_goal));
  for (int i = 0; i < 100; ++i) rig.Cycle();
  ASSERT_TRUE(rig.command.enable);
  // Handle states stop: within handle_stale_s (20 ms) + one cycle the command disables.
  int cycles_to_hold = -1;
  for (int i = 0; i < 100; ++i) {
    rig.Cycle(/*send_handle=*/false);
    if (!rig.command.enable) {
      cycles_to_hold = i + 1;
      break;
    }
  }
  ASSERT_GT(cycles_to_hold, 0);
  EXPECT_LE(cycles_to_hold, 22);
  for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(rig.command.q[j], rig.q_robot[j]);
  for (int i = 0; i < 150; ++i) rig.Cycle(/*send_handle=*/false);  // heartbeats are 10 Hz
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::SAFE_STOP});
  EXPECT_FALSE(rig.command.enable);
  // Resume: the first reference is one limited step from the held configuration.
  const ArmVector held = rig.q_robot;
  rig.Cycle();
  ASSERT_TRUE(rig.command.enable);
  for (int j = 0; j < 7; ++j) {
    const remote::AxisLimits lim = rig.cfg.robot.JointLimits(Side::kLeft, j);
    EXPECT_LE(std::abs(rig.command.q[j] - held[j]), lim.max_acceleration * 1e-6 + 1e-12);
  }
}

TEST(TeleopArm, EstopAndHandleHoldDisableTheArm) {
  ArmRig rig;
  rig.SetHandle(rig.HandleFor(rig.q_robot));
  for (int i = 0; i < 10; ++i) rig.Cycle();
  ASSERT_TRUE(rig.command.enable);
  rig.handle.flags = haptic_state_t::FLAG_HOLDING;
  rig.Cycle();
  EXPECT_FALSE(rig.command.enable);
  rig.handle.flags = 0;
  rig.Cycle();
  EXPECT_TRUE(rig.command.enable);
  rig.bus.Deliver("TP_ESTOP", testutil::EstopStation::EngageEvent("tp-platform"), rig.now);
  rig.Cycle();
  EXPECT_FALSE(rig.command.enable) << "stopped within one cycle";
  for (int i = 0; i < 150; ++i) rig.Cycle();  // heartbeats are 10 Hz
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::ESTOPPED});
  EXPECT_FALSE(rig.command.enable) << "e-stop latches";
  rig.station.Release();
  for (int i = 0; i < 150; ++i) rig.Cycle();
  EXPECT_EQ(rig.heartbeat.state, int8_t{heartbeat_t::HOLD});
  EXPECT_FALSE(rig.command.enable) << "a release alone moves nothing";
  rig.station.Enable();
  rig.Cycle();
  EXPECT_TRUE(rig.command.enable) << "the enable after the release";
}

TEST(TeleopArm, InvalidHandleStatesAreRejectedAndNeverCommanded) {
  ArmRig rig;
  rig.SetHandle(rig.HandleFor(rig.q_robot));
  for (int i = 0; i < 10; ++i) rig.Cycle();
  haptic_state_t bad = rig.handle;
  bad.p_WE_W[0] = NAN;
  for (int i = 0; i < 30; ++i) {
    rig.now += 0.001;
    bad.seq = ++rig.seq;
    rig.bus.Deliver("HAPTIC_LEFT_STATE", bad, rig.now);
    rig.remote.seq = rig.seq;
    rig.bus.Deliver("REMOTE_STATE", rig.remote, rig.now);
    rig.node->Step(rig.now, 0.001);
  }
  rig.bus.Last("REMOTE_LEFT_ARM_COMMAND", &rig.command);
  EXPECT_FALSE(rig.command.enable) << "only rejected messages for 30 ms: stale";
  for (double v : rig.command.q) EXPECT_TRUE(std::isfinite(v));
  rig.handle.side = haptic_state_t::RIGHT;  // the other arm's state on our channel
  rig.Cycle();
  rig.Cycle();
  EXPECT_FALSE(rig.command.enable);
}

// Input-clocked (clock: input): each output goes out once per new input of its own, so a cycle
// woken by a remote state sends the wrench now without a second copy of the command.
TEST(TeleopArm, InputClockedCyclesPublishEachOutputOncePerNewInput) {
  ArmRig rig;
  ASSERT_EQ(rig.cfg.clock, "input");
  rig.SetHandle(rig.HandleFor(rig.q_robot));
  rig.Cycle();
  const int64_t cmds = rig.bus.count("REMOTE_LEFT_ARM_COMMAND"), wrenches = rig.bus.count("REMOTE_LEFT_WRENCH");
  ASSERT_GT(cmds, 0);
  ASSERT_GT(wrenches, 0);
  // A remote state arrives 0.3 ms later: the wrench goes out, the command does not.
  rig.remote.seq = ++rig.seq;
  rig.bus.Deliver("REMOTE_STATE", rig.remote, rig.now + 0.0003);
  rig.node->Step(rig.now + 0.0003, 0.0003);
  EXPECT_EQ(rig.bus.count("REMOTE_LEFT_ARM_COMMAND"), cmds);
  EXPECT_EQ(rig.bus.count("REMOTE_LEFT_WRENCH"), wrenches + 1);
  // Then a handle state: the command goes out, the wrench does not.
  rig.handle.seq = ++rig.seq;
  rig.bus.Deliver("HAPTIC_LEFT_STATE", rig.handle, rig.now + 0.0005);
  rig.node->Step(rig.now + 0.0005, 0.0002);
  EXPECT_EQ(rig.bus.count("REMOTE_LEFT_ARM_COMMAND"), cmds + 1);
  EXPECT_EQ(rig.bus.count("REMOTE_LEFT_WRENCH"), wrenches + 1);
  // Nothing new for a whole period (the 2-period timeout cycle): both go out again, so a silent
  // input still produces outputs that carry the hold.
  rig.node->Step(rig.now + 0.0016, 0.0011);
  EXPECT_EQ(rig.bus.count("REMOTE_LEFT_ARM_COMMAND"), cmds + 2);
  EXPECT_EQ(rig.bus.count("REMOTE_LEFT_WRENCH"), wrenches + 2);

  // With clock: timer both go out every cycle.
  TeleopArmConfig timer = rig.cfg;
  timer.clock = "timer";
  ArmRig t(timer);
  t.SetHandle(t.HandleFor(t.q_robot));
  t.Cycle();
  const int64_t c0 = t.bus.count("REMOTE_LEFT_ARM_COMMAND");
  t.node->Step(t.now + 0.0003, 0.0003);
  EXPECT_EQ(t.bus.count("REMOTE_LEFT_ARM_COMMAND"), c0 + 1);
}

TEST(TeleopArm, WrenchIsRotatedIntoWFilteredAndBounded) {
  TeleopArmConfig cfg = LoadTeleopArmConfig(ConfigNode::LoadFile(ConfigFile("teleop_arm.yaml")));
  cfg.site = SiteOffset{0, 0, M_PI / 2};
  cfg.force_feedback_gain = 1.0;  // the gain is checked below
  ArmRig rig(cfg);
  rig.SetHandle(rig.HandleFor(rig.q_robot));
  rig.remote.wrench_left[0] = 10.0;  // hand pushes along x_W'
  rig.remote.wrench_left[5] = 1.0;   // torque about z
  rig.Cycle();
  // First-order filter: the first sample initialises, so no step through zero.
  EXPECT_NEAR(rig.wrench.force[1], -10.0, 1e-9);  // x_W' is -y_W when W' = Rz(90) W
  EXPECT_NEAR(rig.wrench.force[0], 0.0, 1e-9);
  EXPECT_NEAR(rig.wrench.torque[2], 1.0, 1e-9);
  EXPECT_TRUE(rig.wrench.valid);
  // A step of +10 N: after one time constant (1 / (2 pi f_c)) the filter has gone 63 %.
  rig.remote.wrench_left[0] = 20.0;
  const int tau_cycles = static_cast<int>(std::round(1000.0 / (2 * M_PI * cfg.wrench_cutoff_hz)));
  for (int i = 0; i < tau_cycles; ++i) rig.Cycle();
  EXPECT_NEAR(-rig.wrench.force[1], 10.0 + 10.0 * (1 - std::exp(-tau_cycles * 2 * M_PI * cfg.wrench_cutoff_hz / 1000.0)), 1e-6);
  // Beyond the bound: scaled to the bound, direction kept.
  rig.remote.wrench_left[0] = 3000.0;
  for (int i = 0; i < 500; ++i) rig.Cycle();
  EXPECT_NEAR(std::hypot(rig.wrench.force[0], rig.wrench.force[1]), cfg.wrench_force_max_n, 1e-6);
  EXPECT_TRUE(rig.node->flags() & kArmWrenchLimited);
  // The feedback gain scales the rendered wrench.
  cfg.force_feedback_gain = 0.25;
  ArmRig scaled(cfg);
  scaled.SetHandle(scaled.HandleFor(scaled.q_robot));
  scaled.remote.wrench_left[2] = 40.0;
  for (int i = 0; i < 10; ++i) scaled.Cycle();
  EXPECT_NEAR(scaled.wrench.force[2], 10.0, 1e-9);
  // The remote side goes silent: feedback invalid and zero.
  for (int i = 0; i < 60; ++i) rig.Cycle(true, false);
  EXPECT_FALSE(rig.wrench.valid);
  EXPECT_EQ(rig.wrench.force[1], 0.0);
}

// A spring wall (3000 N/m, the grip's stiffness order) in front of the hand and a handle 15 cm
// beyond it: unlimited, the hand pushes with K * 0.15 = 450 N; with the limit it settles at the
// limit, K^-1 * limit into the wall, and once the handle is back out of contact the hand returns
// onto the handle.
TEST(TeleopArm, ContactForceIsLimitedByYieldingAlongTheWristForce) {
  const TeleopArmConfig shipped = LoadTeleopArmConfig(ConfigNode::LoadFile(ConfigFile("teleop_arm.yaml")));
  ASSERT_GT(shipped.yield.force_limit_n, 0);
  constexpr double kWallStiffness = 3000, kDepth = 0.15;
  struct Result { double force, hand_x, wall_x, handle_x; int32_t flags; };
  auto push = [&](ArmRig* rig) {
    const Eigen::Isometry3d home = rig->HandleFor(rig->q_robot);
    const double wall_x = home.translation().x() + 0.02;  // the wall's face, normal -x
    Eigen::Isometry3d target = home;
    target.translation().x() = wall_x + kDepth;
    rig->SetHandle(target);
    double force = 0;
    for (int i = 0; i < 4000; ++i) {
      force = kWallStiffness * std::max(0.0, rig->HandInW().x() - wall_x);
      rig->remote.wrench_left[0] = force;  // the hand pushes the wall along +x
      rig->Cycle();
    }
    return Result{force, rig->HandInW().x(), wall_x, target.translation().x(), rig->node->flags()};
  };
  TeleopArmConfig off = shipped;
  off.yield.force_limit_n = 0;
  ArmRig free_rig(off);
  const Result unlimited = push(&free_rig);
  EXPECT_NEAR(unlimited.force, kWallStiffness * kDepth, 5.0);  // the control case: 450 N
  EXPECT_FALSE(unlimited.flags & kArmContactYielding);

  ArmRig rig(shipped);
  const Result limited = push(&rig);
  const double limit = shipped.yield.force_limit_n;
  std::printf("[ measured ] wall push: unlimited %.1f N, limited %.1f N (limit %.0f N), hand %.1f mm into the wall\n",
              unlimited.force, limited.force, limit, 1e3 * (limited.hand_x - limited.wall_x));
  EXPECT_GT(limited.force, limit);         // it yields only beyond the limit ...
  EXPECT_LT(limited.force, 1.05 * limit);  // ... and settles there
  EXPECT_NEAR(limited.hand_x - limited.wall_x, limit / kWallStiffness, 0.003);
  EXPECT_TRUE(limited.flags & kArmContactYielding);
  EXPECT_NEAR(-rig.node->yield_offset().x(), limited.handle_x - limited.hand_x, 1e-3);

  // Out of contact again (handle 5 cm in front of the wall): the hand returns onto the handle.
  Eigen::Isometry3d back = rig.HandleFor(rig.q_robot);
  back.translation().x() = limited.wall_x - 0.05;
  rig.SetHandle(back);
  rig.remote.wrench_left[0] = 0;
  for (int i = 0; i < 8000; ++i) rig.Cycle();
  EXPECT_LT(rig.node->yield_offset().norm(), 1e-3);
  EXPECT_NEAR(rig.HandInW().x(), back.translation().x(), 1e-3);
  EXPECT_FALSE(rig.node->flags() & kArmContactYielding);

  // However hard the push, the target yields at most max_offset_m from the handle.
  ArmRig far(shipped);
  far.SetHandle(far.HandleFor(far.q_robot));
  far.remote.wrench_left[1] = 5000;  // a sensor reading that no yielding relieves
  for (int i = 0; i < 3000; ++i) far.Cycle();
  EXPECT_NEAR(far.node->yield_offset().norm(), shipped.yield.max_offset_m, 1e-9);
  EXPECT_LT(far.node->yield_offset().y(), 0);  // away from the force
}

// The remote base lags the platform by 30 cm (the handle's place on the platform, mapped onto the
// measured base, is 30 cm from its place in the world): the hand target stays within
// base_lag_max_m of the base-relative place instead of stretching the arm 30 cm; within the bound
// the hand goes exactly to the handle's world pose.
TEST(TeleopArm, ALaggingBaseCarriesTheHandsAlongWithinTheBound) {
  const TeleopArmConfig cfg = LoadTeleopArmConfig(ConfigNode::LoadFile(ConfigFile("teleop_arm.yaml")));
  ASSERT_GT(cfg.base_lag_max_m, 0);
  ArmRig rig(cfg);
  Eigen::Isometry3d X_WE = rig.HandleFor(rig.q_robot);
  X_WE.translation().x() += 0.05;
  rig.SetHandle(X_WE);
  const Eigen::Vector3d p_PE(rig.handle.p_PE_P[0], rig.handle.p_PE_P[1], rig.handle.p_PE_P[2]);
  // The platform (and so the handle in the world) is 30 cm ahead of the remote base along x_W.
  X_WE.translation().x() += 0.30;
  for (int i = 0; i < 3; ++i) rig.handle.p_WE_W[i] = X_WE.translation()[i];
  for (int i = 0; i < 3; ++i) rig.handle.p_PE_P[i] = p_PE[i];
  for (int i = 0; i < 2000; ++i) rig.Cycle();
  const Eigen::Vector3d on_base =
      PlanarPose(rig.remote.base_x, rig.remote.base_y, rig.remote.base_psi) * p_PE;  // site offset 0
  EXPECT_NEAR((rig.HandInW() - on_base).norm(), cfg.base_lag_max_m, 1e-4);
  EXPECT_NEAR((rig.HandInW() - X_WE.translation()).norm(), 0.30 - cfg.base_lag_max_m, 1e-4);
  EXPECT_TRUE(rig.node->flags() & kArmBaseLagClamped);
  // The base catches up to 3 cm: the hand is on the handle in the world again.
  rig.remote.base_x += 0.27 * std::cos(0.0);  // x_W' = x_W here
  for (int i = 0; i < 2000; ++i) rig.Cycle();
  EXPECT_LT((rig.HandInW() - X_WE.translation()).norm(), 1e-4);
  EXPECT_FALSE(rig.node->flags() & kArmBaseLagClamped);
}

// ---------------------------------------------------------------------------------------------

struct BaseRig {
  explicit BaseRig(TeleopBaseConfig config = LoadTeleopBaseConfig(ConfigNode::LoadFile(ConfigFile("teleop_base.yaml"))))
      : cfg(std::move(config)) {
    bus.Record("REMOTE_BASE_COMMAND");
    node = std::make_unique<TeleopBaseNode>(bus, cfg);
  }
  // The robot integrates its command exactly; the platform moves at its velocity.
  void Cycle(double dt = 0.005, bool send_platform = true) {
    now += dt;
    platform.x += platform.vx * dt;
    platform.y += platform.vy * dt;
    platform.psi += platform.psi_dot * dt;
    if (cmd.enable) {
      remote.base_x += cmd.vx * dt;
      remote.base_y += cmd.vy * dt;
      remote.base_psi += cmd.psi_dot * dt;
    }
    platform.seq = remote.seq = ++seq;
    if (send_platform) bus.Deliver("PLATFORM_STATE", platform, now);
    bus.Deliver("REMOTE_STATE", remote, now);
    if (bridge) bus.Deliver("TP_BRIDGE_STATS", *bridge, now);
    bus.Deliver("TP_ESTOP", station.Next(), now);
    node->Step(now, dt, {}, now_utime);
    bus.Last("REMOTE_BASE_COMMAND", &cmd);
  }
  testutil::CaptureBus bus;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  TeleopBaseConfig cfg;
  std::unique_ptr<TeleopBaseNode> node;
  platform_state_t platform{};
  remote_state_t remote{};
  remote_base_command_t cmd{};
  std::optional<bridge_stats_t> bridge;  // TP_BRIDGE_STATS, when a bridge is in the way
  int64_t now_utime = 0;                 // 0: the node reads the wall clock
  double now = 1.0;
  int64_t seq = 0;
};

TEST(TeleopBase, MirrorsAMovingPlatformWithoutSteadyStateError) {
  BaseRig rig;
  rig.platform.x = 0.5;
  rig.platform.y = -0.3;
  rig.platform.psi = 1.0;
  rig.platform.vx = 0.25;   // a walking operator (paper: 0.2-0.29 m/s)
  rig.platform.vy = -0.1;
  rig.platform.psi_dot = 0.2;
  for (int i = 0; i < 2000; ++i) rig.Cycle();  // 10 s
  EXPECT_NEAR(rig.remote.base_x, rig.platform.x, 1e-4);
  EXPECT_NEAR(rig.remote.base_y, rig.platform.y, 1e-4);
  EXPECT_NEAR(WrapAngle(rig.remote.base_psi - rig.platform.psi), 0.0, 1e-4);
  EXPECT_NEAR(rig.cmd.vx, 0.25, 1e-4);
  EXPECT_TRUE(rig.cmd.enable);
}

TEST(TeleopBase, ObeysTheBaseLimitsAndTheSiteOffset) {
  TeleopBaseConfig cfg = LoadTeleopBaseConfig(ConfigNode::LoadFile(ConfigFile("teleop_base.yaml")));
  cfg.site = SiteOffset{2.0, 1.0, M_PI / 2};
  BaseRig rig(cfg);
  rig.platform.x = 1.0;  // in W; in W' that is (2, 2) with psi = pi/2
  double v_prev = 0, a_max = 0, v_max = 0;
  for (int i = 0; i < 2000; ++i) {
    rig.Cycle();
    const double v = std::hypot(rig.cmd.vx, rig.cmd.vy);
    v_max = std::max(v_max, v);
    a_max = std::max(a_max, std::abs(v - v_prev) / 0.005);
    v_prev = v;
  }
  EXPECT_NEAR(rig.remote.base_x, 2.0, 1e-4);
  EXPECT_NEAR(rig.remote.base_y, 2.0, 1e-4);
  EXPECT_NEAR(rig.remote.base_psi, M_PI / 2, 1e-4);
  EXPECT_LE(v_max, cfg.limits.max_speed + 1e-9);
  EXPECT_LE(a_max, cfg.limits.max_accel + 1e-6);
}

TEST(TeleopBase, StalePlatformStopsTheBase) {
  BaseRig rig;
  rig.platform.vx = 0.3;
  for (int i = 0; i < 400; ++i) rig.Cycle();
  ASSERT_TRUE(rig.cmd.enable);
  int cycles = 0;
  while (rig.cmd.enable && cycles < 100) {
    rig.Cycle(0.005, /*send_platform=*/false);
    ++cycles;
  }
  EXPECT_FALSE(rig.cmd.enable);
  EXPECT_LE(cycles * 0.005, rig.cfg.platform_stale_s + 0.0051);
  EXPECT_EQ(rig.cmd.vx, 0.0);
  EXPECT_TRUE(rig.node->flags() & kBasePlatformStale);
}

// Bounded age, as the arm's: a platform state that arrives now but was sent 2 s ago (the bridge
// says both clocks agree within 10 ms) stops the base; a fresh one lets it follow again.
TEST(TeleopBase, StopsOnAPlatformStateOlderThanTheBound) {
  BaseRig rig;
  rig.platform.vx = 0.3;
  rig.bridge = bridge_stats_t{};
  rig.bridge->clock_offset_uncertainty_ms = 10;
  rig.now_utime = 1'800'000'000'000'000;
  for (const double age_s : {0.1, 2.0, 0.1}) {
    rig.platform.utime = rig.now_utime - static_cast<int64_t>(age_s * 1e6);
    for (int i = 0; i < 100; ++i) rig.Cycle();
    EXPECT_EQ(rig.cmd.enable, age_s < 1.0) << age_s;
    EXPECT_EQ((rig.node->flags() & kBasePlatformTooOld) != 0, age_s > 1.0) << age_s;
  }
}

// Late data in a burst: the platform walks, the link goes quiet (0.5 s or 2 s; the platform walks
// on for all but the last 0.1 s of it, then stops), then everything queued arrives at once. The
// base stops on the silence, then drives to where the platform stopped, within its limits, and
// never beyond it (a wall may be right there): the error after 2 s is 0.45 m, more than the P law
// alone can stop from within the base's deceleration.
TEST(TeleopBase, ALateBurstOfPlatformStatesDoesNotOvershootWhereThePlatformStopped) {
  for (const double outage_s : {0.5, 2.0}) {
    SCOPED_TRACE(outage_s);
    BaseRig rig;
    rig.platform.vx = 0.25;  // a walking operator
    for (int i = 0; i < 580; ++i) rig.Cycle();  // 2.9 s
    ASSERT_TRUE(rig.cmd.enable);
    std::vector<platform_state_t> queued;
    const int n = static_cast<int>(outage_s / 0.005 + 0.5);
    for (int i = 0; i < n; ++i) {
      if (i == n - 20) rig.platform.vx = 0;
      rig.Cycle(0.005, /*send_platform=*/false);
      queued.push_back(rig.platform);
    }
    EXPECT_FALSE(rig.cmd.enable) << "the silence stops the base";
    const double x_stop = rig.platform.x;
    EXPECT_NEAR(x_stop - rig.remote.base_x, 0.25 * (outage_s - 0.2), 0.01);
    for (const platform_state_t& m : queued) rig.bus.Deliver("PLATFORM_STATE", m, rig.now);
    double x_max = rig.remote.base_x;
    for (int i = 0; i < 800; ++i) {
      rig.Cycle();
      x_max = std::max(x_max, rig.remote.base_x);
    }
    std::printf("[ measured ] outage %.1f s: overshoot %.2f mm\n", outage_s, (x_max - x_stop) * 1e3);
    EXPECT_LE(x_max, x_stop + 0.002) << "overshoot " << (x_max - x_stop) * 1e3 << " mm";
    EXPECT_NEAR(rig.remote.base_x, x_stop, 1e-3);
  }
}

TEST(TeleopConfig, BadValuesNameTheKey) {
  try {
    LoadTeleopBaseConfig(ConfigNode::LoadString("limits: {max_speed_mps: 5.0}\n", "base.yaml"));
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("max_speed_mps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("base.yaml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadTeleopArmConfig(ConfigNode::LoadString("rate_hzz: 100\n", "arm.yaml")), ConfigError);
  // A base gain that would overshoot its target (TeleopBase.ALateBurst...: 54 mm at 30 1/s).
  try {
    LoadTeleopBaseConfig(ConfigNode::LoadString("robot_file: " + ConfigFile("remote_robot.yaml") +
                                                "\ngain_translation: 30\n", "base.yaml"));
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gain_translation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at most 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tp::teleop
