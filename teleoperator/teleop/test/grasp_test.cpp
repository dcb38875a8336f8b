// The bimanual grasp force controller (grasp.hpp): two tp-teleop-arm nodes (left, right) drive
// tp-remote-sim's node with the Bullet simulation, a box on a table between the hands, all on one
// capture bus cycled by hand in simulated time (1 ms). The test's operator holds the handles still
// at the box's sides, grips, lifts, squeezes with a force on the handles, and opens.
// Truth: the simulation's grip wrenches (the forces the hands apply to the box, not the wrist
// sensors the controller reads), the box pose and the simulation's slip count.
#include "teleoperator/teleop/grasp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/geometry/geometry.hpp"
#include "common/testing/capture_bus.hpp"
#include "common/testing/estop_station.hpp"
#include "teleoperator/remote_node/remote_node.hpp"
#include "teleoperator/remote_sim/test/sim_test_util.hpp"
#include "teleoperator/teleop/teleop.hpp"

namespace tp::teleop {
namespace {

using Eigen::Vector3d;
using remote::Side;

std::string ConfigFile(const char* name) {
  const char* root = std::getenv("TP_ROOT");
  return std::string(root ? root : ".") + "/config/" + name;
}

struct GraspRig {
  explicit GraspRig(const std::string& name, const TeleopArmConfig& arm_config)
      : cfg(arm_config), sim_cfg([&] {
          remote::testing::TestWorld w;
          w.table = true;
          w.box = true;
          w.box_xyz = Vector3d(0.6, 0.0, 0.70 + 0.125 + 5e-4);
          w.noise_force = 0.05;  // the shipped sensor noise
          // The shipped grip (config/remote_sim.yaml): 5 Hz for the 3 kg box, 2960 N/m per hand.
          w.extra = "grasp: {bandwidth_hz: 5, rotation_bandwidth_hz: 3, max_force_n: 300}\n";
          box_half = w.box_half;
          return remote::testing::MakeConfig(remote::testing::TempDir(name), w);
        }()) {
    for (const char* c : {"REMOTE_STATE", "REMOTE_LEFT_ARM_COMMAND", "REMOTE_RIGHT_ARM_COMMAND",
                          "REMOTE_LEFT_WRENCH", "REMOTE_RIGHT_WRENCH", "TP_HEARTBEAT"})
      bus.Record(c);
    cfg.robot = sim_cfg.robot;
    sim = std::make_unique<remote::RemoteNode>(bus, remote::RemoteNodeConfig{},
                                               std::make_unique<remote::RemoteSim>(sim_cfg));
    for (Side s : remote::kSides) arm[remote::Index(s)] = std::make_unique<TeleopArmNode>(bus, cfg, s);
    box = static_cast<remote::RemoteSim&>(sim->robot()).FindObject("box");
    const double r = sim_cfg.robot.hand_radius;
    for (Side s : remote::kSides) {
      const int i = remote::Index(s);
      const remote::ArmState& a = sim->robot().arm(s);
      R_WE[i] = a.X_WH.linear();
      start[i] = a.X_WH.translation();
      // At the box's sides, 2 mm into it (as remote_sim_test's GraspAndLift).
      side[i] = Vector3d(0.6, (s == Side::kLeft ? -1.0 : 1.0) * (box_half.y() + r - 0.002), 0.825);
      handle[i] = side[i];
    }
    sim->Step(now);
  }
  remote::RemoteSim& physics() { return static_cast<remote::RemoteSim&>(sim->robot()); }
  // The squeeze the hands put on the box, from the simulation's grip wrenches (truth) [N].
  double Squeeze() {
    const Vector3d pl = physics().arm(Side::kLeft).X_WH.translation();
    const Vector3d pr = physics().arm(Side::kRight).X_WH.translation();
    const Vector3d u = (pr - pl).normalized();
    const auto& gl = physics().arm(Side::kLeft).grip_wrench_W;
    const auto& gr = physics().arm(Side::kRight).grip_wrench_W;
    return 0.5 * (gl.head<3>() - gr.head<3>()).dot(u);
  }
  double MaxGripForce() {
    return std::max(physics().arm(Side::kLeft).grip_wrench_W.head<3>().norm(),
                    physics().arm(Side::kRight).grip_wrench_W.head<3>().norm());
  }
  Vector3d Box() { return physics().objects()[box].X_WO.translation(); }
  bool Held() { return physics().arm(Side::kLeft).grasped == box && physics().arm(Side::kRight).grasped == box; }

  // One 1 ms cycle: handle states in, both arm nodes, their commands to the simulation, its state
  // back to the arm nodes (read in their next cycle).
  void Cycle() {
    now += 0.001;
    ++seq;
    const Vector3d u = (handle[1] - handle[0]).normalized();
    for (Side s : remote::kSides) {
      const int i = remote::Index(s);
      haptic_state_t h{};
      h.seq = seq;
      h.side = static_cast<int8_t>(i);
      for (int k = 0; k < 3; ++k) h.p_WE_W[k] = h.p_PE_P[k] = handle[i][k];  // platform = base at 0
      ToWxyz(Eigen::Quaterniond(R_WE[i]), h.quat_WE);
      h.grip = grip;
      const Vector3d f = (i == 0 ? 1.0 : -1.0) * squeeze_n * u;  // towards the other handle
      for (int k = 0; k < 3; ++k) h.f_operator_W[k] = f[k];
      // The operator's hands put work into the channel (the lift, the squeeze): plenty of it, so
      // the channel's passivity controller never shortens the motion here (teleop_test tests it):
      // 100 W.
      for (double& e : h.energy_in_J) e = 0.1 * static_cast<double>(seq);
      bus.Deliver(i == 0 ? "HAPTIC_LEFT_STATE" : "HAPTIC_RIGHT_STATE", h, now);
    }
    bus.Deliver("TP_ESTOP", station.Next(), now);
    for (auto& a : arm) a->Step(now, 0.001, {}, 0);
    remote_arm_command_t c{};
    if (bus.Last("REMOTE_LEFT_ARM_COMMAND", &c)) bus.Deliver("REMOTE_LEFT_ARM_COMMAND", c, now);
    if (bus.Last("REMOTE_RIGHT_ARM_COMMAND", &c)) bus.Deliver("REMOTE_RIGHT_ARM_COMMAND", c, now);
    sim->Step(now);
    remote_state_t r{};
    if (bus.Last("REMOTE_STATE", &r)) bus.Deliver("REMOTE_STATE", r, now);
    max_grip_n = std::max(max_grip_n, MaxGripForce());
    if (Held()) max_squeeze_n = std::max(max_squeeze_n, Squeeze());
  }
  void Run(double seconds) {
    for (int i = 0, n = static_cast<int>(std::lround(seconds * 1000)); i < n; ++i) Cycle();
  }
  // The operator's hands: to the box's sides, grip, lift by lift_m.
  void GraspAndLift(double lift_m) {
    auto move = [&](const Vector3d* from, const Vector3d* to, int n) {
      for (int k = 0; k < n; ++k) {
        const double f = std::min(1.0, (k + 1.0) / (0.7 * n));
        for (int i = 0; i < 2; ++i) handle[i] = from[i] + f * (to[i] - from[i]);
        Cycle();
      }
    };
    Vector3d beside[2];  // 3 cm out from the box's sides, then in
    for (int i = 0; i < 2; ++i) beside[i] = side[i] + 0.03 * (side[i] - side[1 - i]).normalized();
    move(start, beside, 1500);
    move(beside, side, 500);
    grip = 1.0;
    Run(0.2);
    Vector3d lifted[2];
    for (int i = 0; i < 2; ++i) lifted[i] = side[i] + Vector3d(0, 0, lift_m);
    move(side, lifted, 1500);
  }

  testutil::CaptureBus bus;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  TeleopArmConfig cfg;
  Vector3d box_half;
  remote::RemoteSimConfig sim_cfg;
  std::unique_ptr<remote::RemoteNode> sim;
  std::unique_ptr<TeleopArmNode> arm[2];
  int box = -1;
  Eigen::Matrix3d R_WE[2];
  Vector3d start[2], side[2], handle[2];
  double grip = 0.0, squeeze_n = 0.0;  // the operator's grip and squeeze on each handle [N]
  double now = 1.0;
  int64_t seq = 0;
  double max_grip_n = 0, max_squeeze_n = 0;
};

// The shipped configuration with the grasp force on (it ships off: docs/demo_history.md).
TeleopArmConfig Shipped() {
  TeleopArmConfig c = LoadTeleopArmConfig(ConfigNode::LoadFile(ConfigFile("teleop_arm.yaml")));
  c.grasp.enabled = true;
  return c;
}

// The squeeze follows the operator's: 10 N on each handle through the gain 0.25 asks 40 N, then
// 20 N asks 80 N; the handles stay where they are (2 mm into the box), so the position errors
// alone would squeeze with whatever the grip's compression is. After 2 s of settling the squeeze
// is within 10 % of its target, and it never passed max_n by more than that.
TEST(GraspForce, TheSqueezeOnAHeldBoxTracksTheOperatorsSqueeze) {
  const TeleopArmConfig shipped = Shipped();
  GraspRig rig("track", shipped);
  rig.squeeze_n = 10.0;
  rig.GraspAndLift(0.05);
  ASSERT_TRUE(rig.Held());
  const double gain = shipped.force_feedback_gain;
  for (double op : {10.0, 20.0}) {
    rig.squeeze_n = op;
    rig.Run(2.0);
    const double target = op / gain;
    std::printf("[ measured ] operator %.0f N -> squeeze %.1f N (target %.0f N), left offset %.1f mm\n", op,
                rig.Squeeze(), target, 1e3 * rig.arm[0]->grasp().offset().norm());
    EXPECT_NEAR(rig.Squeeze(), target, 0.1 * target);
    EXPECT_NEAR(rig.arm[0]->grasp().output().target_n, target, 0.005 * target);  // u: hands vs handles
    EXPECT_TRUE(rig.arm[0]->flags() & kArmGraspHolding);
    EXPECT_TRUE(rig.arm[1]->flags() & kArmGraspHolding);
  }
  // The box's weight is shared: each hand carries half of it (within 10 %).
  const double weight = 3.0 * 9.81;
  EXPECT_NEAR(rig.physics().arm(Side::kLeft).grip_wrench_W[2], 0.5 * weight, 0.1 * weight);
  EXPECT_NEAR(rig.physics().arm(Side::kRight).grip_wrench_W[2], 0.5 * weight, 0.1 * weight);
  EXPECT_TRUE(rig.Held());
  EXPECT_NEAR(rig.Box().z(), 0.825 + 0.05, 0.01);
  EXPECT_LT(rig.max_squeeze_n, 1.1 * shipped.grasp.max_n);
  EXPECT_EQ(rig.physics().slip_events(), 0);
}

// However hard the operator squeezes (100 N on each handle asks 400 N), the squeeze settles at
// max_n and never comes near the grip's 300 N slip limit, also when the handles jump 5 cm closer
// together at once; the control case, the same run with the grasp force off, squeezes with the
// position error (148 N: just below the contact yield's 150 N).
TEST(GraspForce, AHardSqueezeIsClampedWellBelowTheSlipLimit) {
  const TeleopArmConfig shipped = Shipped();
  GraspRig rig("clamp", shipped);
  rig.squeeze_n = 100.0;
  rig.GraspAndLift(0.05);
  for (int i = 0; i < 2; ++i) rig.handle[i] += 0.05 * (rig.handle[1 - i] - rig.handle[i]).normalized();
  rig.Run(3.0);
  std::printf("[ measured ] hard squeeze: %.1f N (max_n %.0f N), max %.1f N, max grip force %.1f N\n",
              rig.Squeeze(), shipped.grasp.max_n, rig.max_squeeze_n, rig.max_grip_n);
  EXPECT_NEAR(rig.Squeeze(), shipped.grasp.max_n, 0.1 * shipped.grasp.max_n);
  EXPECT_LT(rig.max_squeeze_n, 1.1 * shipped.grasp.max_n);
  EXPECT_LT(rig.max_grip_n, 0.5 * rig.sim_cfg.grasp_max_force_n);
  EXPECT_TRUE(rig.arm[0]->flags() & kArmGraspClamped);
  EXPECT_TRUE(rig.Held());
  EXPECT_EQ(rig.physics().slip_events(), 0);

  TeleopArmConfig off = shipped;
  off.grasp.enabled = false;
  GraspRig control("clamp_off", off);
  control.squeeze_n = 100.0;
  control.GraspAndLift(0.05);
  for (int i = 0; i < 2; ++i)
    control.handle[i] += 0.05 * (control.handle[1 - i] - control.handle[i]).normalized();
  control.Run(3.0);
  std::printf("[ measured ] control (grasp force off): squeeze %.1f N\n", control.Squeeze());
  EXPECT_GT(control.Squeeze(), 1.3 * shipped.grasp.max_n);  // the grip's 2960 N/m times 5 cm
}

// The operator opens both hands (grip 0, his hands 1.5 cm apart each, as tp-master-sim's
// operator): the grip stays closed until the squeeze is off, then the box is let go without a
// slip and settles back on the table where it was lifted, not thrown.
TEST(GraspForce, OpeningTheHandsUnloadsAndReleasesTheBoxCleanly) {
  const TeleopArmConfig shipped = Shipped();
  GraspRig rig("release", shipped);
  rig.squeeze_n = 15.0;  // asks 60 N
  rig.GraspAndLift(0.0);
  rig.Run(2.0);
  ASSERT_TRUE(rig.Held());
  ASSERT_GT(rig.Squeeze(), 50.0);
  const Vector3d box0 = rig.Box();
  rig.grip = 0.0;
  rig.squeeze_n = 0.0;
  for (int i = 0; i < 2; ++i) rig.handle[i] += 0.015 * (rig.handle[i] - rig.handle[1 - i]).normalized();
  double squeeze_at_release = NAN, released_after_s = NAN;
  for (int k = 0; k < 3000; ++k) {
    const double before = rig.Squeeze();
    const bool held = rig.Held();
    rig.Cycle();
    if (held && !rig.Held() && std::isnan(squeeze_at_release)) {
      squeeze_at_release = before;
      released_after_s = 0.001 * (k + 1);
    }
  }
  std::printf("[ measured ] released after %.3f s at a squeeze of %.1f N\n", released_after_s,
              squeeze_at_release);
  EXPECT_FALSE(rig.Held());
  EXPECT_EQ(rig.physics().arm(Side::kLeft).grasped, -1);
  EXPECT_EQ(rig.physics().arm(Side::kRight).grasped, -1);
  EXPECT_LT(squeeze_at_release, shipped.grasp.release_force_n + 2.0);
  EXPECT_LE(released_after_s, shipped.grasp.release_timeout_s + 0.01);
  EXPECT_EQ(rig.physics().slip_events(), 0);
  EXPECT_LT((rig.Box() - box0).norm(), 0.01);  // on the table, where it was
  const remote::ArmState& l = rig.physics().arm(Side::kLeft);
  EXPECT_LT(l.wrench_W.head<3>().norm(), 2.0);  // the hands are off the box
  EXPECT_FALSE(rig.arm[0]->flags() & (kArmGraspHolding | kArmGraspReleasing));
}

// The controller alone: the two sides move opposite and equal, the handles' separation is fed
// forward, hostile numbers freeze it.
TEST(GraspForce, BothSidesMoveOppositeAndEqualAndBadInputFreezes) {
  GraspForceConfig c;
  c.enabled = true;
  GraspForceControl left(c, true), right(c, false);
  GraspInput in;
  in.trusted = in.gripping = in.held = true;
  in.p_left = Vector3d(0, -0.2, 1);
  in.p_right = Vector3d(0, 0.2, 1);
  in.f_left = Vector3d(0, 10, 20);    // squeezes 10 N, carries 20 N
  in.f_right = Vector3d(0, -10, 5);   // squeezes 10 N, carries 5 N
  in.f_op_left = Vector3d(0, 10, 0);  // asks 40 N at gain 0.25
  in.f_op_right = Vector3d(0, -10, 0);
  in.force_feedback_gain = 0.25;
  for (int i = 0; i < 100; ++i) {
    left.Step(in, 0.001);
    right.Step(in, 0.001);
  }
  EXPECT_NEAR(left.output().target_n, 40.0, 1e-9);
  EXPECT_NEAR(left.output().internal_n, 10.0, 1e-9);
  EXPECT_LT((left.offset() + right.offset()).norm(), 1e-12);  // opposite and equal
  EXPECT_GT(left.offset().y(), 0);   // too little squeeze: the left hand moves to the right one
  EXPECT_LT(left.offset().z(), 0);   // it carries more: it moves down, the right one up
  // The handles' separation grows by 2 cm (the operator pulls them apart): each hand's offset takes
  // half of it out, so the hands' separation stays where the force loop put it.
  GraspForceControl moved = left;
  GraspInput apart = in;
  apart.handle_left = in.handle_left - Vector3d(0, 0.01, 0);
  apart.handle_right = in.handle_right + Vector3d(0, 0.01, 0);
  GraspForceControl still = left;
  still.Step(in, 0.001);
  moved.Step(apart, 0.001);
  EXPECT_NEAR((moved.offset() - still.offset()).y(), 0.01, 1e-5);  // less this cycle's return
  const Vector3d frozen = left.offset();
  GraspInput bad = in;
  bad.f_right.x() = NAN;
  left.Step(bad, 0.001);
  EXPECT_EQ(left.offset(), frozen);
  bad = in;
  bad.p_right = bad.p_left;  // hands on top of each other: no grasp axis
  left.Step(bad, 0.001);
  EXPECT_EQ(left.offset(), frozen);
  bad = in;
  bad.trusted = false;
  left.Step(bad, 0.001);
  EXPECT_EQ(left.offset(), frozen);
}

}  // namespace
}  // namespace tp::teleop
