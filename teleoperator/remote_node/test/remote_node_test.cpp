// tp-remote-sim's message boundary: commands in, REMOTE_STATE and heartbeat out, safe behaviour.
// Every test runs on both implementations of RemoteRobot, the Bullet simulation and the kinematic
// robot: the safety logic is the node's, the same for any robot behind it.
#include <gtest/gtest.h>

#include "common/testing/estop_station.hpp"

#include "common/runtime/node.hpp"
#include "teleoperator/remote_app/backends.hpp"
#include "teleoperator/remote_node/remote_node.hpp"
#include "teleoperator/remote_sim/test/sim_test_util.hpp"

namespace tp::remote {
namespace {

using testing::TempDir;
using testing::TestWorld;
using testing::WriteConfig;

class RemoteNodeTest : public ::testing::TestWithParam<std::string> {
 protected:
  explicit RemoteNodeTest()
      : setup_(LoadRemoteSetup(WriteConfig(TempDir("node"), [] {
          TestWorld w;
          w.box = true;
          w.box_xyz = Eigen::Vector3d(1.5, 0.0, 0.13);
          w.backend = GetParam();
          return w;
        }()))),
        config_(setup_.node),
        model_(setup_.robot->model()),
        node_(bus_, setup_.node, std::move(setup_.robot)),
        left_(bus_, channels::RemoteArmCommand("LEFT")),
        right_(bus_, channels::RemoteArmCommand("RIGHT")),
        base_(bus_, channels::kRemoteBaseCommand),
        estop_pub_(bus_, channels::kEstop),
        state_(bus_, channels::kRemoteState),
        heartbeat_(bus_, channels::kHeartbeat, {}, Publishers::kMany) {
    for (Side s : kSides) {
      arm_[Index(s)] = remote_arm_command_t{};
      const ArmVector home = model_.HomeConfiguration(s);
      for (int j = 0; j < kArmDofs; ++j) arm_[Index(s)].q[j] = home[j];
      arm_[Index(s)].enable = true;
    }
    base_cmd_ = remote_base_command_t{};
    base_cmd_.enable = true;
  }

  // One 1 ms cycle: publish what is asked, deliver, step the node, deliver its output.
  void Cycle(bool send_arms = true, bool send_base = true) {
    if (send_arms) {
      left_.Publish(arm_[0]);
      right_.Publish(arm_[1]);
    }
    if (send_base) base_.Publish(base_cmd_);
    estop_pub_.PublishAsIs(station_.Next());
    bus_.HandleAll();
    node_.Step(t_);
    bus_.HandleAll();
    t_ += node_.robot().period_s();
  }
  void Cycles(int n, bool send_arms = true, bool send_base = true) {
    for (int i = 0; i < n; ++i) Cycle(send_arms, send_base);
  }
  int32_t Flags() { return state_.Latest()->msg.flags; }

  RemoteSetup setup_;
  const RemoteNodeConfig config_;
  const RemoteRobotModel model_;
  MemoryBus bus_;
  RemoteNode node_;
  Publisher<remote_arm_command_t> left_, right_;
  Publisher<remote_base_command_t> base_;
  Publisher<estop_t> estop_pub_;
  Subscriber<remote_state_t> state_;
  Subscriber<heartbeat_t> heartbeat_;
  remote_arm_command_t arm_[2];
  remote_base_command_t base_cmd_;
  double t_ = 0;
  testutil::EstopStation station_ = testutil::EstopStation::StackStart();
};

TEST_P(RemoteNodeTest, PublishesStateAndHoldsWhileNoCommandsArrive) {
  Cycles(200, false, false);
  const auto s = state_.Latest();
  ASSERT_TRUE(s);
  EXPECT_EQ(state_.counters().accepted, 200);  // every cycle at 1 kHz
  EXPECT_NEAR(s->msg.sim_time_s, 0.2, 1e-9);
  ASSERT_EQ(s->msg.num_objects, 1);
  EXPECT_EQ(s->msg.objects[0].name, "box");
  EXPECT_NEAR(s->msg.objects[0].p[0], 1.5, 1e-3);
  EXPECT_EQ(s->msg.flags, int{remote_state_t::FLAG_ARM_STALE} | int{remote_state_t::FLAG_BASE_STALE} |
                              int{remote_state_t::FLAG_HOLDING});
  const auto hb = heartbeat_.Latest();
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->msg.process, "tp-remote-sim");
  EXPECT_EQ(hb->msg.state, +heartbeat_t::SAFE_STOP);
  EXPECT_EQ(hb->msg.flags, s->msg.flags);
}

TEST_P(RemoteNodeTest, FollowsArmAndBaseCommands) {
  arm_[0].q[0] += 0.1;  // left hand 10 cm up
  arm_[1].q[1] += 0.2;
  arm_[0].grip = 0.3;
  base_cmd_.vx = 0.2;
  Cycles(1000);
  const remote_state_t s = state_.Latest()->msg;
  EXPECT_EQ(s.flags, 0);
  EXPECT_NEAR(s.q_left[0], arm_[0].q[0], 1e-4);
  EXPECT_NEAR(s.q_right[1], arm_[1].q[1], 1e-4);
  EXPECT_NEAR(s.base_vx, 0.2, 1e-6);
  const double a = model_.base_limits.max_accel;  // ramp to 0.2 m/s at the drive limit
  EXPECT_NEAR(s.base_x, 0.2 * 1.0 - 0.2 * 0.2 / (2.0 * a), 2e-3);
  EXPECT_NEAR(node_.robot().arm(Side::kLeft).grip, 0.3, 1e-12);
  EXPECT_NEAR(s.p_WH_left[2], model_.mount_height + arm_[0].q[0], 1e-4);
  EXPECT_EQ(heartbeat_.Latest()->msg.state, +heartbeat_t::RUNNING);
}

TEST_P(RemoteNodeTest, StaleArmCommandsStopTheArmAndHoldIt) {
  // Move joint 2 at constant speed, then go silent.
  const double speed = 1.0;
  for (int i = 0; i < 500; ++i) {
    arm_[0].q[1] -= speed * 1e-3;
    arm_[0].qd[1] = -speed;
    Cycle();
  }
  ASSERT_LT(state_.Latest()->msg.qd_left[1], -0.9 * speed);
  int stale_after = -1;
  for (int i = 0; i < 100 && stale_after < 0; ++i) {
    Cycle(false, true);
    if (Flags() & remote_state_t::FLAG_ARM_STALE) stale_after = i;
  }
  // Stale after timeouts.arm_command_s (20 ms), not before.
  EXPECT_NEAR(stale_after * 1e-3, config_.arm_stale_s, 1.5e-3);
  EXPECT_TRUE(Flags() & remote_state_t::FLAG_HOLDING);
  EXPECT_FALSE(Flags() & remote_state_t::FLAG_BASE_STALE);
  Cycles(300, false, true);
  const double q_hold = state_.Latest()->msg.q_left[1];
  EXPECT_LT(std::abs(state_.Latest()->msg.qd_left[1]), 1e-3);
  // It comes to rest no farther than the braking distance v^2 / (2 a) beyond the last command.
  const double a = model_.JointLimits(Side::kLeft, 1).max_acceleration;
  EXPECT_NEAR(q_hold, arm_[0].q[1] - speed * speed / (2 * a), 2e-3);
  Cycles(500, false, true);
  EXPECT_NEAR(state_.Latest()->msg.q_left[1], q_hold, 1e-5);
  EXPECT_EQ(heartbeat_.Latest()->msg.state, +heartbeat_t::SAFE_STOP);
  EXPECT_GE(heartbeat_.Latest()->msg.rx_stale_events, 1);
}

TEST_P(RemoteNodeTest, StaleBaseCommandsStopTheBase) {
  base_cmd_.vy = 0.5;
  Cycles(1000);
  ASSERT_NEAR(state_.Latest()->msg.base_vy, 0.5, 1e-6);
  int stale_after = -1;
  for (int i = 0; i < 300 && stale_after < 0; ++i) {
    Cycle(true, false);
    if (Flags() & remote_state_t::FLAG_BASE_STALE) stale_after = i;
  }
  EXPECT_NEAR(stale_after * 1e-3, config_.base_stale_s, 1.5e-3);
  Cycles(600, true, false);  // 0.5 m/s at 1 m/s^2: stopped after 0.5 s
  EXPECT_NEAR(state_.Latest()->msg.base_vy, 0.0, 1e-6);
}

TEST_P(RemoteNodeTest, RejectsInvalidCommandsAndCountsThem) {
  remote_arm_command_t bad = arm_[0];
  bad.q[2] = NAN;
  left_.Publish(bad);
  bad = arm_[0];
  bad.q[0] = 5.0;  // far beyond the linear axis
  left_.Publish(bad);
  bad = arm_[0];
  bad.grip = 1.5;
  left_.Publish(bad);
  remote_base_command_t bad_base = base_cmd_;
  bad_base.vx = INFINITY;
  base_.Publish(bad_base);
  Cycles(200, false, false);
  EXPECT_EQ(heartbeat_.Latest()->msg.rx_rejected, 4);
  EXPECT_EQ(node_.rx().accepted, 0);
  EXPECT_TRUE(Flags() & remote_state_t::FLAG_ARM_STALE);  // nothing valid arrived: holding
  EXPECT_TRUE(ValidateArmCommand(model_, Side::kLeft, arm_[0]).empty());
}

TEST_P(RemoteNodeTest, EstopStopsEverythingUntilAReleaseAndAnEnable) {
  base_cmd_.vx = 0.3;
  Cycles(500);
  station_.Engage("button");
  arm_[0].q[0] += 0.2;  // commands keep coming; they must be ignored
  Cycles(600);
  EXPECT_TRUE(Flags() & remote_state_t::FLAG_ESTOP);
  EXPECT_NEAR(state_.Latest()->msg.base_vx, 0.0, 1e-6);
  const double z_held = state_.Latest()->msg.q_left[0];
  EXPECT_LT(std::abs(z_held - (arm_[0].q[0] - 0.2)), 1e-3);
  EXPECT_EQ(heartbeat_.Latest()->msg.state, +heartbeat_t::ESTOPPED);
  station_.Release();
  Cycles(600);
  EXPECT_EQ(heartbeat_.Latest()->msg.state, +heartbeat_t::HOLD);
  EXPECT_NEAR(state_.Latest()->msg.q_left[0], z_held, 1e-4) << "a release alone moves nothing";
  EXPECT_NEAR(state_.Latest()->msg.base_vx, 0.0, 1e-6);
  station_.Enable();
  Cycles(600);
  EXPECT_FALSE(Flags() & remote_state_t::FLAG_ESTOP);
  EXPECT_NEAR(state_.Latest()->msg.q_left[0], arm_[0].q[0], 1e-4);
  EXPECT_NEAR(state_.Latest()->msg.base_vx, 0.3, 1e-6);
}

TEST_P(RemoteNodeTest, DisabledCommandsHoldWithoutStaleness) {
  arm_[0].enable = false;
  arm_[0].q[0] += 0.2;
  Cycles(300);
  EXPECT_EQ(Flags(), +remote_state_t::FLAG_HOLDING);
  EXPECT_NEAR(state_.Latest()->msg.q_left[0], arm_[0].q[0] - 0.2, 1e-6);
}

// A clean shutdown while the base drives and an arm moves: both make a controlled stop to rest,
// the node deactivates, and its last heartbeat (published at once, not when next due) says so.
TEST_P(RemoteNodeTest, AShutdownStopsToRestThenDeactivates) {
  base_cmd_.vx = 0.3;
  Cycles(500);
  const double vx = state_.Latest()->msg.base_vx;
  ASSERT_GT(vx, 0.1);
  ASSERT_EQ(heartbeat_.Latest()->msg.state, +heartbeat_t::RUNNING);
  const int64_t heartbeats = heartbeat_.counters().accepted;
  const double t_robot = node_.robot().time();
  node_.Shutdown(t_);
  bus_.HandleAll();
  EXPECT_EQ(heartbeat_.counters().accepted, heartbeats + 1);
  const heartbeat_t hb = heartbeat_.Latest()->msg;
  EXPECT_EQ(hb.state, +heartbeat_t::STARTING);  // kInactive: configured, not running
  EXPECT_NE(hb.status.find("shut down"), std::string::npos) << hb.status;
  EXPECT_EQ(node_.lifecycle().state(), NodeState::kInactive);
  EXPECT_TRUE(state_.Latest()->msg.flags & remote_state_t::FLAG_HOLDING);
  // Stopped at the drive's deceleration limit (not at once), and at rest.
  const double a = model_.base_limits.max_accel;
  EXPECT_GE(node_.robot().time() - t_robot, vx / a - 2e-3);
  EXPECT_EQ(node_.robot().base().v_ref.vx, 0.0);
  for (Side s : kSides) EXPECT_TRUE(node_.robot().arm(s).qd_ref.isZero()) << SideName(s);
  EXPECT_LT(std::abs(state_.Latest()->msg.base_vx), 0.01);
}

// Shut down while e-stopped: Deactivate is refused (the e-stop latches), the last heartbeat still
// says ESTOPPED.
TEST_P(RemoteNodeTest, AShutdownWhileEstoppedStaysEstopped) {
  Cycles(100);
  station_.Engage("button");
  Cycles(100);
  node_.Shutdown(t_);
  bus_.HandleAll();
  EXPECT_EQ(heartbeat_.Latest()->msg.state, +heartbeat_t::ESTOPPED);
}

INSTANTIATE_TEST_SUITE_P(Robots, RemoteNodeTest, ::testing::Values("bullet", "kinematic"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace tp::remote
