// tp-platform's library driving the simulated wheel modules (tp_wheel_sim) in one process over an
// in-memory LCM: convergence, stops and their latches, input validation. Simulated time, no sleeps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/testing/estop_station.hpp"
#include "tp/fault_reset_t.hpp"

#include <cmath>
#include <memory>

#include "common/can/can_bus.hpp"
#include "common/runtime/node.hpp"
#include "master/platform/platform_node.hpp"
#include "master/wheel_sim/platform_sim.hpp"
#include "test/platform/fake_arms.hpp"

namespace tp {
namespace {

using Eigen::Vector2d;
using platform_test::FakeArms;
using ::testing::HasSubstr;
using ::testing::Not;

// The controller's end of the bus, with a switch that makes it what a SocketCAN interface that
// went down is: nothing goes out or comes in, sends fail, and fault() says so.
class LinkCanBus final : public CanBus {
 public:
  explicit LinkCanBus(CanBus& inner) : inner_(&inner) {}
  bool Send(const CanFrame& f) override {
    if (down) {
      fault_ = &kDown;
      return false;
    }
    fault_ = &kNoFault;
    return inner_->Send(f);
  }
  int Receive(CanFrame* out, int max) override {
    const int n = inner_->Receive(out, max);
    return down ? 0 : n;
  }
  CanBusCounters counters() const override { return inner_->counters(); }
  std::string name() const override { return inner_->name(); }
  const std::string& fault() const override { return *fault_; }
  bool down = false;

 private:
  static inline const std::string kDown = "CAN test: interface is down";
  CanBus* inner_;
  const std::string* fault_ = &kNoFault;
};

struct Rig {
  explicit Rig(PlatformNodeConfig config = LoadPlatformNodeConfig(ConfigNode::Empty()),
               PlatformSimConfig sim_config = PlatformSimConfig{})
      : cfg(config),
        world(node_bus.medium()),
        node_can(node_bus, channels::kCanTx, channels::kCanRx),
        sim_can(world, channels::kCanRx, channels::kCanTx),
        node_link(node_can),
        node(node_bus, node_link, cfg),
        sim(sim_config),
        left(world, channels::HapticState("LEFT")),
        right(world, channels::HapticState("RIGHT")),
        tracking(world, channels::kTrackingPlatform),
        op(world, channels::kTrackingOperator),
        estop(world, channels::kEstop),
        fault_reset(world, channels::kFaultReset),
        heartbeat(world, channels::kHeartbeat, {}, Publishers::kMany) {
    platform_test::OptimalHandlesInP(arms.mounting, arms.r_opt, 0.4, &arms.p_WL, &arms.p_WR);
    p_WT = 0.5 * (arms.p_WL + arms.p_WR) + Vector2d(0.37, 0.0);
  }

  // One 4 ms controller cycle with four 1 ms simulation steps.
  void Cycle() {
    arms.p_WL += 0.004 * handle_velocity;
    arms.p_WR += 0.004 * handle_velocity;
    p_WT += 0.004 * handle_velocity;
    if (turn_rate != 0) {  // the operator turns, the handles with him
      const double a = turn_rate * 0.004, c = std::cos(a), s = std::sin(a);
      auto turn = [&](Vector2d* p) {
        const Vector2d r = *p - p_WT;
        *p = p_WT + Vector2d(c * r.x() - s * r.y(), s * r.x() + c * r.y());
      };
      turn(&arms.p_WL);
      turn(&arms.p_WR);
      yaw_WT += a;
    }
    world.HandleAll();
    CanFrame frames[64];
    for (int n; (n = sim_can.Receive(frames, 64)) > 0;) {
      for (int i = 0; i < n; ++i) sim.OnFrame(frames[i]);
    }
    std::vector<CanFrame> out;
    for (int j = 0; j < 4; ++j) sim.Step(0.001, &out);
    for (const CanFrame& f : out) sim_can.Send(f);
    if (publish_handles) {
      haptic_state_t l = arms.State(haptic_state_t::LEFT, sim.x(), sim.y(), sim.psi());
      haptic_state_t r = arms.State(haptic_state_t::RIGHT, sim.x(), sim.y(), sim.psi());
      l.flags |= left_flags;
      left.Publish(l);
      right.Publish(r);
    }
    if (publish_operator) {
      tracking_operator_t o{};
      o.p_WT[0] = p_WT.x();
      o.p_WT[1] = p_WT.y();
      o.yaw = yaw_WT;
      o.v_WT[0] = handle_velocity.x();
      o.v_WT[1] = handle_velocity.y();
      const Vector2d left(-0.19 * std::sin(yaw_WT), 0.19 * std::cos(yaw_WT));
      for (int k = 0; k < 2; ++k) {
        o.p_WSl[k] = p_WT[k] + left[k];
        o.p_WSr[k] = p_WT[k] - left[k];
      }
      op.Publish(o);
    }
    if (publish_tracking) {
      tracking_platform_t t{};
      t.x = sim.x();
      t.y = sim.y();
      t.psi = sim.psi();
      tracking.Publish(t);
    }
    estop.PublishAsIs(station.Next());
    node_bus.HandleAll();
    node.Step(t, 0.004, stats);
    t += 0.004;
  }
  void Run(double seconds) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds / 0.004)); ++k) Cycle();
  }
  // A release, then (after the node heard it) an enable: what the operator does after an e-stop.
  void ReleaseAndEnable() {
    station.Release();
    Run(0.1);
    station.Enable();
  }
  // TP_FAULT_RESET and an enable: what the operator does after a wheel module fault.
  void ResetFaultsAndEnable() {
    fault_reset_t m{};
    m.source = "test";
    fault_reset.Publish(m);
    Run(0.1);
    station.Enable();
  }
  double Speed() const { return std::hypot(sim.vx(), sim.vy()); }
  // Distance of each handle from its arm base in the true platform frame, minus r_opt.
  double WorstROptError() const {
    double worst = 0;
    for (int8_t side : {haptic_state_t::LEFT, haptic_state_t::RIGHT}) {
      const haptic_state_t m = arms.State(side, sim.x(), sim.y(), sim.psi());
      worst = std::max(worst, std::abs(std::hypot(m.p_NE_N[0], m.p_NE_N[1]) - arms.r_opt));
    }
    return worst;
  }

  PlatformNodeConfig cfg;
  MemoryBus node_bus, world;
  LcmCanBus node_can, sim_can;
  LinkCanBus node_link;  // between node_can and the node
  PlatformNode node;
  PlatformSim sim;
  Publisher<haptic_state_t> left, right;
  Publisher<tracking_platform_t> tracking;
  Publisher<tracking_operator_t> op;
  Publisher<estop_t> estop;
  Publisher<fault_reset_t> fault_reset;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  Subscriber<heartbeat_t> heartbeat;
  FakeArms arms;
  LoopStats stats;
  bool publish_handles = true, publish_tracking = true;
  bool publish_operator = false;  // TRACKING_OPERATOR: the torso behind the handles (feed-forward)
  Vector2d p_WT = Vector2d::Zero();  // the operator's torso: 0.37 m behind the handles, facing -x
  double yaw_WT = M_PI;
  double turn_rate = 0;              // the operator turning on the spot [rad/s]
  int32_t left_flags = 0;  // added to the left arm's state flags
  Vector2d handle_velocity = Vector2d::Zero();  // the operator walking [m/s in W]
  double t = 100.0;
};

TEST(PlatformClosedLoop, WaitsForTheWheelModulesBeforeMoving) {
  Rig rig;
  rig.sim.SetModuleSilent(0, true);
  rig.arms.p_WL.x() += 0.3;
  rig.arms.p_WR.x() += 0.3;
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::STARTING);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_WHEEL_STALE);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_STOPPED);
  EXPECT_EQ(rig.sim.x(), 0.0);
  rig.sim.SetModuleSilent(0, false);
  rig.Run(0.5);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
  EXPECT_GT(rig.sim.x(), 0.05);
}

// Handles displaced by 0.3 m (diagonally) and the handle line turned by 10 deg: the platform
// drives until both handles are back on the r_opt circle of their arm bases.
TEST(PlatformClosedLoop, BringsDisplacedHandlesBackToTheOptimum) {
  Rig rig;
  const Vector2d shift(0.3 * std::cos(0.5), 0.3 * std::sin(0.5));
  const Vector2d mid = 0.5 * (rig.arms.p_WL + rig.arms.p_WR) + shift;
  const double a = 10 * M_PI / 180;
  auto turn = [&](const Vector2d& p) {
    const double dx = p.x() + shift.x() - mid.x(), dy = p.y() + shift.y() - mid.y();
    return Vector2d(mid.x() + std::cos(a) * dx - std::sin(a) * dy,
                    mid.y() + std::sin(a) * dx + std::cos(a) * dy);
  };
  rig.arms.p_WL = turn(rig.arms.p_WL);
  rig.arms.p_WR = turn(rig.arms.p_WR);
  ASSERT_GT(rig.WorstROptError(), 0.15);
  double top_speed = 0;
  for (int k = 0; k < 1500; ++k) {  // 6 s
    rig.Cycle();
    top_speed = std::max(top_speed, rig.Speed());
  }
  EXPECT_LE(top_speed, rig.cfg.cycle.controller.speed_max + 1e-6);
  // The bound: dead band 1 cm and 1 deg, plus the P output below min_speed (0.005 / 1.5 = 3 mm):
  // the platform within 1.5 cm and 1.5 deg of the optimum, each handle within 2 cm of its r_opt
  // circle (1.5 deg of heading moves a handle 0.2 m off the centre line by 5 mm).
  EXPECT_LT(rig.WorstROptError(), 0.02);
  EXPECT_NEAR(rig.sim.psi(), a, 1.5 * M_PI / 180);
  EXPECT_LT(std::hypot(rig.node.target().x_rel, rig.node.target().y_rel), 0.015);
  EXPECT_LT(std::abs(rig.node.target().psi_rel), 1.5 * M_PI / 180);
  EXPECT_LT(rig.Speed(), 1e-3);
  // The estimate follows the true pose.
  EXPECT_NEAR(rig.node.state().x, rig.sim.x(), 0.005);
  EXPECT_NEAR(rig.node.state().y, rig.sim.y(), 0.005);
  EXPECT_TRUE(rig.node.state().tracking_fused);
}

TEST(PlatformClosedLoop, UsesTheMountingTheArmsReport) {
  Rig rig;
  rig.arms.mounting = SymmetricMounting(0.5, 0.15);
  platform_test::OptimalHandlesInP(rig.arms.mounting, rig.arms.r_opt, 0.45, &rig.arms.p_WL, &rig.arms.p_WR);
  rig.Run(2.0);
  EXPECT_TRUE(rig.node.mounting_from_arms());
  EXPECT_NEAR(rig.node.mounting().d_P(), 0.5, 1e-12);
  EXPECT_NEAR(rig.node.mounting().n_P(), 0.15, 1e-12);
  // Already optimal for that mounting (not for the config's d_P = 0.4): the platform stays.
  EXPECT_LT(std::hypot(rig.sim.x(), rig.sim.y()), 0.005);
}

// The operator walks off faster than the platform's speed bound: it follows at top speed.
void DriveFast(Rig* rig) {
  rig->handle_velocity = Vector2d(0.85, 0.0);
  rig->Run(2.5);
  ASSERT_NEAR(std::hypot(rig->node.state().cmd_vx, rig->node.state().cmd_vy),
              rig->cfg.cycle.controller.speed_max, 1e-9);
  rig->handle_velocity.setZero();  // the operator stops, about 0.6 m ahead of the optimum
}

// The operator (tracked, TRACKING_OPERATOR) walks at v or turns on the spot at w for `seconds`,
// with the feed-forward share `feedforward`.
std::unique_ptr<Rig> FollowOperator(double feedforward, const Vector2d& v, double w, double seconds) {
  PlatformNodeConfig cfg = LoadPlatformNodeConfig(ConfigNode::Empty());
  cfg.cycle.controller.feedforward = feedforward;
  auto rig = std::make_unique<Rig>(cfg);
  rig->publish_operator = true;
  rig->handle_velocity = v;
  rig->turn_rate = w;
  rig->Run(seconds);
  return rig;
}

// The operator walks towards the platform at 0.4 m/s (the paper's subjects: 0.2-0.29 m/s on
// average): with his tracked walking speed fed forward the platform backs off with him and the
// handles stay near r_opt; the paper's P-controller alone lags by v / gain = 0.2 m.
TEST(PlatformClosedLoop, FollowsAWalkingOperatorWithoutLag) {
  const ControllerConfig k;
  const auto p_only = FollowOperator(0.0, Vector2d(-0.4, 0.0), 0.0, 4.0);
  EXPECT_NEAR(p_only->node.target().x_rel, -(0.4 / k.gain_translation + k.deadband_translation), 0.01);
  const auto ff = FollowOperator(1.0, Vector2d(-0.4, 0.0), 0.0, 4.0);
  EXPECT_LT(std::abs(ff->node.target().x_rel), 0.02);
  EXPECT_LT(ff->WorstROptError(), 0.02);
  for (const Rig* rig : {p_only.get(), ff.get()}) EXPECT_NEAR(rig->sim.vx(), -0.4, 0.01);
}

// The operator turns on the spot at 0.5 rad/s: the platform, 1 m in front of him, has to circle
// round him. His tracked yaw rate fed forward keeps its heading within 3 deg; the P-controller
// alone lags by w / K_r = 14 deg.
TEST(PlatformClosedLoop, FollowsATurningOperatorWithoutLag) {
  const ControllerConfig k;
  const auto p_only = FollowOperator(0.0, Vector2d::Zero(), 0.5, 5.0);
  EXPECT_NEAR(p_only->node.target().psi_rel, 0.5 / k.gain_rotation + k.deadband_rotation, 0.02);
  const auto ff = FollowOperator(1.0, Vector2d::Zero(), 0.5, 5.0);
  EXPECT_LT(std::abs(ff->node.target().psi_rel), 3 * M_PI / 180);
  EXPECT_LT(ff->WorstROptError(), 0.03);
  for (const Rig* rig : {p_only.get(), ff.get()}) EXPECT_NEAR(rig->sim.psi_dot(), 0.5, 0.02);
}

TEST(PlatformClosedLoop, ASilentWheelModuleStopsThePlatformUntilAReset) {
  Rig rig(LoadPlatformNodeConfig(ConfigNode::LoadString("can: {stale_recovery_s: 0}")));  // latch only
  DriveFast(&rig);
  rig.sim.SetModuleSilent(1, true);
  double prev = rig.node.state().cmd_vx;
  int cycles = 0;
  while (!(rig.node.state().flags & platform_state_t::FLAG_STOPPED) && cycles < 500) {
    rig.Cycle();
    const double v = rig.node.state().cmd_vx;
    EXPECT_LE(prev - v, rig.cfg.cycle.controller.stop_decel * 0.004 + 1e-9);  // controlled
    prev = v;
    ++cycles;
  }
  // Status timeout 40 ms, then 0.8 m/s at 1.5 m/s^2: about 0.57 s.
  EXPECT_NEAR(cycles * 0.004, 0.04 + 0.8 / 1.5, 0.03);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::FAULT);  // latched until a reset
  EXPECT_THAT(rig.node.status(), HasSubstr("FR"));
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_WHEEL_STALE);
  // The module returns: still stopped (latched) ...
  rig.sim.SetModuleSilent(1, false);
  rig.Run(1.0);
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  EXPECT_LT(rig.Speed(), 0.02);
  // ... until a reset; then it drives to the optimum again.
  const double error_stopped = std::hypot(rig.node.target().x_rel, rig.node.target().y_rel);
  EXPECT_GT(error_stopped, 0.1);
  rig.station.Release();  // an e-stop release is not a fault reset
  rig.Run(1.0);
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  rig.ResetFaultsAndEnable();
  rig.Run(5.0);  // the stop left the platform yawed: heading and position converge together
  EXPECT_FALSE(rig.node.wheel_stop_latched());
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
  EXPECT_LT(std::hypot(rig.node.target().x_rel, rig.node.target().y_rel), 0.015);
}

TEST(PlatformClosedLoop, WithStaleRecoveryASilenceClearsAfterAHealthySpellButAFaultDoesNot) {
  PlatformNodeConfig cfg = LoadPlatformNodeConfig(ConfigNode::LoadString("can: {stale_recovery_s: 0.5}"));
  Rig rig(cfg);
  DriveFast(&rig);
  rig.sim.SetModuleSilent(2, true);
  rig.Run(0.2);
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  rig.sim.SetModuleSilent(2, false);
  rig.Run(0.4);  // answering again, but not yet for 0.5 s
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  rig.Run(0.2);
  EXPECT_FALSE(rig.node.wheel_stop_latched());
  rig.Run(5.0);
  EXPECT_LT(std::hypot(rig.node.target().x_rel, rig.node.target().y_rel), 0.015);
}

// The CAN interface going down while the platform drives: it stops at once and says why (the
// modules, without setpoints, brake by their own watchdog); once frames go out again and every
// module answered for stale_recovery_s, it resumes by itself.
TEST(PlatformClosedLoop, TheCanInterfaceGoingDownStopsThePlatformWithAClearStatus) {
  Rig rig(LoadPlatformNodeConfig(ConfigNode::LoadString("can: {stale_recovery_s: 0.5}")));
  DriveFast(&rig);
  ASSERT_GT(rig.Speed(), 0.5);
  rig.node_link.down = true;
  rig.Cycle();  // the sends of this cycle fail
  rig.Cycle();
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::SAFE_STOP);
  EXPECT_THAT(rig.node.status(), HasSubstr("interface is down"));
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_WHEEL_STALE);
  rig.Run(1.0);  // module watchdog 0.1 s, then braking from 0.8 m/s
  EXPECT_LT(rig.Speed(), 1e-3);
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  rig.node_link.down = false;
  rig.Run(0.3);
  EXPECT_THAT(rig.node.status(), Not(HasSubstr("interface is down")));
  EXPECT_TRUE(rig.node.wheel_stop_latched());  // not yet 0.5 s of answers
  rig.Run(0.5);
  EXPECT_FALSE(rig.node.wheel_stop_latched());
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
}

TEST(PlatformClosedLoop, AResetIsRefusedWhileAModuleIsStillSilent) {
  Rig rig;
  DriveFast(&rig);
  rig.sim.SetModuleSilent(3, true);
  rig.Run(1.0);
  rig.ResetFaultsAndEnable();
  rig.Run(0.5);
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  EXPECT_LT(rig.Speed(), 1e-3);
  EXPECT_THAT(rig.node.status(), HasSubstr("RR"));
}

TEST(PlatformClosedLoop, AFaultingWheelModuleStopsThePlatform) {
  Rig rig;
  DriveFast(&rig);
  rig.sim.SetModuleFaults(2, wheelcan::kFaultDriveOvercurrent);
  rig.Run(1.0);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_WHEEL_FAULT);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_STOPPED);
  EXPECT_THAT(rig.node.status(), HasSubstr("RL reports a fault"));
  // The module's fault goes away: still latched until a fault reset, then holding until an enable.
  rig.sim.SetModuleFaults(2, 0);
  rig.Run(1.0);
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  fault_reset_t m{};
  m.source = "test";
  rig.fault_reset.Publish(m);
  rig.Run(1.0);
  EXPECT_FALSE(rig.node.wheel_stop_latched());
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::HOLD) << "a fault reset moves nothing";
  EXPECT_LT(rig.Speed(), 1e-3);
  rig.station.Enable();
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
}

// A wheel latch that needs a fault reset is the lifecycle's Fault (FAULT in the heartbeat), and
// Lifecycle::Reset is what clears it: neither the cause going away nor an enable do;
// TP_FAULT_RESET does, and then the platform holds until an enable given after it.
TEST(PlatformClosedLoop, AWheelFaultIsALifecycleFaultThatOnlyAResetClears) {
  Rig rig;
  DriveFast(&rig);
  rig.sim.SetModuleFaults(2, wheelcan::kFaultDriveOvercurrent);
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::FAULT);
  EXPECT_EQ(rig.node.lifecycle().state(), NodeState::kFault);
  EXPECT_TRUE(rig.node.lifecycle().fault_latched());
  rig.sim.SetModuleFaults(2, 0);
  rig.Run(0.5);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::FAULT) << "the cause gone, the fault stays latched";
  rig.station.Enable();
  rig.Run(0.5);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::FAULT) << "an enable leaves the fault";
  EXPECT_TRUE(rig.node.wheel_stop_latched());
  EXPECT_LT(rig.Speed(), 1e-3);
  fault_reset_t m{};
  m.source = "test";
  rig.fault_reset.Publish(m);
  rig.Run(0.5);
  EXPECT_FALSE(rig.node.lifecycle().fault_latched());
  EXPECT_FALSE(rig.node.wheel_stop_latched());
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::HOLD) << "the enable before the reset does not count";
  EXPECT_LT(rig.Speed(), 1e-3);
  rig.station.Enable();
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
}

// A clean shutdown: the wheels are braked, the node deactivates and says so.
TEST(PlatformClosedLoop, AShutdownBrakesAndDeactivates) {
  Rig rig;
  DriveFast(&rig);
  ASSERT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
  rig.node.Shutdown(rig.t);
  EXPECT_EQ(rig.node.lifecycle().state(), NodeState::kInactive);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::STARTING);
  EXPECT_THAT(rig.node.status(), HasSubstr("shut down"));
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_STOPPED);
}

// An e-stop release is refused while a wheel module reports a fault, but not for a module that is
// silent for a moment (the platform stays stopped by the silence itself until it answers again).
TEST(PlatformClosedLoop, AnEstopReleaseIsRefusedForAFaultNotForAMomentsSilence) {
  Rig rig;
  DriveFast(&rig);
  rig.station.Engage("test");
  rig.Run(0.5);
  rig.sim.SetModuleSilent(1, true);
  rig.Run(0.2);
  rig.station.Release();
  rig.Run(0.1);
  EXPECT_NE(rig.node.heartbeat_state(), +heartbeat_t::ESTOPPED) << "released despite the silence";
  EXPECT_LT(rig.Speed(), 1e-3);
  rig.sim.SetModuleSilent(1, false);
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::HOLD) << rig.node.status();
  rig.station.Engage("test");
  rig.sim.SetModuleFaults(2, wheelcan::kFaultDriveOvercurrent);
  rig.Run(0.5);
  rig.station.Release();
  rig.Run(0.5);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::ESTOPPED) << "a reported fault refuses the release";
}

TEST(PlatformClosedLoop, EstopDeceleratesToAStopAndHoldsUntilReset) {
  Rig rig;
  DriveFast(&rig);
  rig.station.Engage("test");
  double prev = rig.node.state().cmd_vx;
  for (int k = 0; k < 250; ++k) {
    rig.Cycle();
    EXPECT_LE(prev - rig.node.state().cmd_vx, rig.cfg.cycle.controller.stop_decel * 0.004 + 1e-9);
    prev = rig.node.state().cmd_vx;
  }
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::ESTOPPED);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_ESTOP);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_STOPPED);
  const double x_stopped = rig.sim.x();
  rig.Run(1.0);
  EXPECT_NEAR(rig.sim.x(), x_stopped, 1e-3);
  const double error_stopped = rig.node.target().x_rel;
  ASSERT_GT(error_stopped, 0.15);  // the operator is still ahead
  rig.station.Release();
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::HOLD);
  EXPECT_NEAR(rig.sim.x(), x_stopped, 1e-3) << "a release alone moves nothing";
  rig.station.Enable();
  rig.Run(3.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
  EXPECT_GT(rig.sim.x(), x_stopped + error_stopped - 0.03);  // it drove the rest of the way
  EXPECT_LT(std::abs(rig.node.target().x_rel), 0.03);
}

TEST(PlatformClosedLoop, StaleHandleStatesStopThePlatformAndFreshOnesResume) {
  Rig rig;
  DriveFast(&rig);
  rig.publish_handles = false;
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::SAFE_STOP);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_HANDLES_STALE);
  EXPECT_LT(rig.Speed(), 1e-3);
  const double x_stopped = rig.sim.x();
  rig.publish_handles = true;
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
  EXPECT_GT(rig.sim.x(), x_stopped + 0.1);  // 0.29 m to go at the restart
}

TEST(PlatformClosedLoop, AnArmThatHoldsStopsThePlatformAndItResumesWhenTheArmFollowsAgain) {
  // A holding arm keeps its handle still on the platform; following it would chase the platform's
  // own motion (seen in the loopback when an arm's loop faulted: the platform drove in circles).
  Rig rig;
  DriveFast(&rig);
  rig.left_flags = haptic_state_t::FLAG_HOLDING;
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::SAFE_STOP);
  EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_HANDLES_STALE);
  EXPECT_LT(rig.Speed(), 1e-3);
  const double x_stopped = rig.sim.x();
  rig.left_flags = 0;
  rig.Run(1.0);
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);
  EXPECT_GT(rig.sim.x(), x_stopped + 0.1);
}

TEST(PlatformClosedLoop, RejectsAndCountsInvalidInputs) {
  Rig rig;
  rig.Run(0.2);
  haptic_state_t bad = rig.arms.State(haptic_state_t::LEFT, 0, 0, 0);
  bad.p_PE_P[0] = NAN;
  rig.left.Publish(bad);
  bad = rig.arms.State(haptic_state_t::LEFT, 0, 0, 0);
  rig.right.Publish(bad);  // a left state on the right channel
  CanFrame wrong = wheelcan::EncodeStatus(0, wheelcan::Status{});
  wrong.dlc = 4;
  for (int i = 4; i < 8; ++i) wrong.data[i] = 0;
  rig.sim_can.Send(wrong);
  CanFrame unknown;
  unknown.id = 0x123;
  rig.sim_can.Send(unknown);
  rig.Run(0.5);
  EXPECT_EQ(rig.node.can_counters().bad_length, 1);
  EXPECT_EQ(rig.node.can_counters().bad_id, 1);
  EXPECT_EQ(rig.node.rx_counters().rejected, 4);
  ASSERT_TRUE(rig.heartbeat.Latest().has_value());
  EXPECT_EQ(rig.heartbeat.Latest()->msg.rx_rejected, 4);
  EXPECT_EQ(rig.heartbeat.Latest()->msg.process, "tp-platform");
  EXPECT_EQ(rig.node.heartbeat_state(), +heartbeat_t::RUNNING);  // rejected, not fatal
}

// Odometry drifts when the wheels' ground speed differs from what they report; the tracked pose
// removes the drift.
TEST(PlatformClosedLoop, FusesTheTrackedPoseAgainstOdometryDrift) {
  PlatformSimConfig sim_config;
  sim_config.ground_speed_scale = 0.95;
  for (bool track : {false, true}) {
    Rig rig(LoadPlatformNodeConfig(ConfigNode::Empty()), sim_config);
    rig.publish_tracking = track;
    DriveFast(&rig);
    rig.Run(2.0);
    const double error = std::abs(rig.node.state().x - rig.sim.x());
    if (track) {
      EXPECT_LT(error, 0.02);  // bias 0.04 m/s x tau 0.3 s = 1.2 cm
      EXPECT_FALSE(rig.node.state().flags & platform_state_t::FLAG_TRACKING_STALE);
    } else {
      EXPECT_GT(error, 0.1);  // 5 % of about 3 m
      EXPECT_TRUE(rig.node.state().flags & platform_state_t::FLAG_TRACKING_STALE);
    }
  }
}

TEST(PlatformClosedLoop, ArmWorkspaceStrategyFollowsTheOperatorsShoulders) {
  PlatformNodeConfig cfg = LoadPlatformNodeConfig(ConfigNode::LoadString("strategy: arm_workspace"));
  Rig rig(cfg);
  rig.Run(1.0);
  // No TRACKING_OPERATOR yet: falls back to the manipulability optimum.
  EXPECT_TRUE(rig.node.target().flags & platform_target_t::FLAG_NO_OPERATOR);
  EXPECT_EQ(rig.node.target().strategy, +platform_target_t::MANIPULABILITY);
  // Operator with bent arms: shoulders 0.15 m behind the handles (+x_P), facing -x_P.
  Publisher<tracking_operator_t> op(rig.world, channels::kTrackingOperator);
  tracking_operator_t m{};
  m.yaw = M_PI;
  m.p_WSl[0] = rig.arms.p_WL.x() + 0.15;
  m.p_WSl[1] = rig.arms.p_WL.y();
  m.p_WSr[0] = rig.arms.p_WR.x() + 0.15;
  m.p_WSr[1] = rig.arms.p_WR.y();
  for (int k = 0; k < 1000; ++k) {
    if (k % 10 == 0) op.Publish(m);
    rig.Cycle();
  }
  EXPECT_EQ(rig.node.target().strategy, +platform_target_t::ARM_WORKSPACE);
  EXPECT_FALSE(rig.node.target().flags & platform_target_t::FLAG_NO_OPERATOR);
  // Effective handles 0.25 m from the shoulders: the platform moved 0.1 m away from the hands.
  EXPECT_NEAR(rig.sim.x(), -0.1, 0.015);
  EXPECT_NEAR(rig.node.target().p_PL_eff[0], rig.arms.p_WL.x() - 0.1 - rig.sim.x(), 0.002);
}

}  // namespace
}  // namespace tp
