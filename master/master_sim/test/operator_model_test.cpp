#include "master/master_sim/operator_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

namespace tp {
namespace {

std::string ScenarioFile(const std::string& name) {
  return std::string(std::getenv("TP_ROOT")) + "/config/scenarios/" + name + ".yaml";
}

TEST(ArmWorkspace, ClampGivesTheNearestAdmissiblePoint) {
  const ArmReach r;
  const Eigen::Vector3d shoulder(0, 0.19, 0.15);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Admissible points to compare against.
  std::vector<Eigen::Vector3d> inside;
  while (inside.size() < 3000) {
    const Eigen::Vector3d q = shoulder + Eigen::Vector3d(u(rng), u(rng), u(rng)) * r.reach_max_m;
    if (InArmWorkspace(r, shoulder, q)) inside.push_back(q);
  }
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d target = shoulder + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1.2;
    bool clamped = false;
    const Eigen::Vector3d c = ClampToArmWorkspace(r, shoulder, target, &clamped);
    ASSERT_TRUE(InArmWorkspace(r, shoulder, c, 1e-9)) << target.transpose();
    EXPECT_EQ(clamped, !InArmWorkspace(r, shoulder, target));
    EXPECT_TRUE(ClampToArmWorkspace(r, shoulder, c).isApprox(c, 1e-12));  // idempotent
    const double d = (c - target).norm();
    for (const Eigen::Vector3d& q : inside) ASSERT_LE(d, (q - target).norm() + 1e-9);
  }
}

TEST(ArmWorkspace, KeepsReachableTargetsAndLimitsFarOnes) {
  const ArmReach r;
  const Eigen::Vector3d s(0, -0.19, 0.15);
  const Eigen::Vector3d hold(0.37, -0.25, -0.35);
  EXPECT_TRUE(ClampToArmWorkspace(r, s, hold).isApprox(hold));
  // 1 m straight ahead: pulled back onto the reach sphere in the same direction.
  const Eigen::Vector3d far = s + Eigen::Vector3d(1.0, 0, 0);
  EXPECT_TRUE(ClampToArmWorkspace(r, s, far).isApprox(s + Eigen::Vector3d(r.reach_max_m, 0, 0)));
  // Behind the back: onto the frontal plane.
  const Eigen::Vector3d behind = s + Eigen::Vector3d(-0.3, -0.3, 0);
  EXPECT_NEAR((ClampToArmWorkspace(r, s, behind) - s).x(), -r.behind_m, 1e-12);
}

TEST(HandSpring, IsASpringAndDamperWithLimits) {
  OperatorConfig c;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  HandWrench w = HandSpring(c, Eigen::Vector3d(0.1, 0, 0), z, I, z, z, z, I, z);
  EXPECT_TRUE(w.f_W.isApprox(Eigen::Vector3d(c.hand_stiffness_N_m * 0.1, 0, 0)));
  EXPECT_FALSE(w.force_limited);
  w = HandSpring(c, z, z, I, z, z, Eigen::Vector3d(0, 0.5, 0), I, z);  // handle moves away at 0.5 m/s
  EXPECT_TRUE(w.f_W.isApprox(Eigen::Vector3d(0, -c.hand_damping_Ns_m * 0.5, 0)));
  w = HandSpring(c, Eigen::Vector3d(0, 0, 1.0), z, I, z, z, z, I, z);  // 1 m off: limited
  EXPECT_NEAR(w.f_W.norm(), c.hand_force_max_N, 1e-9);
  EXPECT_TRUE(w.force_limited);
  // The wrist turns the handle towards the wanted orientation: +0.2 rad about z.
  const Eigen::Matrix3d R_des = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  w = HandSpring(c, z, z, R_des, z, z, z, I, z);
  EXPECT_TRUE(w.tau_W.isApprox(Eigen::Vector3d(0, 0, c.wrist_stiffness_Nm_rad * 0.2), 1e-9));
}

// Handles that follow the hands perfectly (an ideal haptic interface) or stay where they are.
struct Rig {
  OperatorModel op;
  HandleState h[2];
  explicit Rig(const std::string& scenario, OperatorConfig c = {})
      : Rig(LoadScenarioFile(ScenarioFile(scenario)), c) {}
  explicit Rig(const Scenario& scenario, OperatorConfig c = {}) : op(c, scenario, 1) {
    for (int s = 0; s < 2; ++s) h[s].p_WE = op.p_des_W(s);
  }
  void Step(bool follow, bool stop = false) {
    op.Step(0.001, h[0], h[1], stop);
    if (follow)
      for (int s = 0; s < 2; ++s) h[s].p_WE = op.p_des_W(s);
  }
};

// short_straight with the grip released at the end and no lift.
Scenario ReleasingShortStraight() {
  Scenario sc = LoadScenarioFile(ScenarioFile("short_straight"));
  sc.timing.release_at_end = true;
  sc.timing.lift_m = 0.0;
  return sc;
}

TEST(OperatorModel, GoesThroughItsPhasesAndWorksTheGrip) {
  Rig rig(ReleasingShortStraight());  // settle 2 s, grip at 0.5 s over 0.3 s, end hold 2 s, release
  EXPECT_EQ(rig.op.phase(), OperatorModel::Phase::kSettling);
  for (int i = 0; i < 500; ++i) rig.Step(true);
  EXPECT_EQ(rig.op.grip(), 0.0);
  for (int i = 0; i < 150; ++i) rig.Step(true);
  EXPECT_NEAR(rig.op.grip(), 0.5, 0.01);
  for (int i = 0; i < 1350; ++i) rig.Step(true);
  EXPECT_EQ(rig.op.grip(), 1.0);
  EXPECT_EQ(rig.op.walker().s(), 0.0);  // still settling at 2.0 s
  rig.Step(true);
  EXPECT_EQ(rig.op.phase(), OperatorModel::Phase::kWalking);
  double t = 2.0;
  while (rig.op.phase() == OperatorModel::Phase::kWalking && t < 30) {
    rig.Step(true);
    t += 0.001;
  }
  EXPECT_EQ(rig.op.phase(), OperatorModel::Phase::kHolding);
  EXPECT_NEAR(t - 2.0, 4.75, 0.1);  // the walker alone, never waiting
  for (int i = 0; i < 2001; ++i) rig.Step(true);
  EXPECT_EQ(rig.op.phase(), OperatorModel::Phase::kDone);
  EXPECT_EQ(rig.op.grip(), 0.0);  // released at the end
  EXPECT_NEAR(rig.op.walker().distance(), 1.2, 1e-6);
}

TEST(OperatorModel, WaitsForHandlesThatDoNotFollow) {
  OperatorConfig c;
  Rig rig("short_straight", c);
  const Eigen::Vector3d start_left = rig.h[0].p_WE;
  for (int i = 0; i < 10000; ++i) rig.Step(false);  // the handles stay at the start
  // The operator stops where the hands are wait_error_stop_m ahead of the handles (plus the
  // braking distance from the reduced speed), and keeps pulling with at most the spring force.
  const double lag = (rig.op.p_des_W(0) - start_left).norm();
  EXPECT_GT(lag, c.wait_error_start_m);
  EXPECT_LT(lag, c.wait_error_stop_m + 0.02);
  EXPECT_LT(rig.op.walker().speed(), 1e-9);
  EXPECT_EQ(rig.op.speed_scale(), 0.0);
  EXPECT_EQ(rig.op.phase(), OperatorModel::Phase::kWalking);
  EXPECT_NEAR(rig.op.wrench(0).f_W.norm(), std::min(c.hand_force_max_N, c.hand_stiffness_N_m * lag), 0.5);
  EXPECT_GT(rig.op.wrench(0).f_W.x(), 0.0);  // pulls the handle forward (+x_W)
}

TEST(OperatorModel, SqueezesTheHandlesTogetherWhileGripping) {
  OperatorConfig c;
  Rig rig(ReleasingShortStraight(), c);  // grip closes at 0.5 s over 0.3 s; walking starts at 2 s
  for (int i = 0; i < 1000; ++i) rig.Step(false);  // handles stay where the hands took them
  ASSERT_EQ(rig.op.grip(), 1.0);
  const Eigen::Matrix3d R_OW = rig.op.X_WO().linear().transpose();
  const Eigen::Vector3d f_left_O = R_OW * rig.op.wrench(0).f_W;
  const Eigen::Vector3d f_right_O = R_OW * rig.op.wrench(1).f_W;
  // The hand springs pull each handle squeeze_m towards the other (left hand at +y_O).
  EXPECT_NEAR(f_left_O.y(), -c.hand_stiffness_N_m * c.squeeze_m, 1e-6);
  EXPECT_NEAR(f_right_O.y(), c.hand_stiffness_N_m * c.squeeze_m, 1e-6);
  EXPECT_NEAR(f_left_O.x(), 0.0, 1e-6);
  EXPECT_NEAR(f_left_O.z(), 0.0, 1e-6);
}

TEST(OperatorModel, LiftsTheHandsOnceTheGripIsClosed) {
  OperatorConfig c;
  c.squeeze_m = 0.0;
  Scenario sc = LoadScenarioFile(ScenarioFile("short_straight"));
  sc.timing.lift_m = 0.1;
  sc.timing.lift_s = 0.5;
  Rig rig(sc, c);
  for (int i = 0; i < 800; ++i) rig.Step(false);  // grip closed at 0.8 s: no lift yet
  EXPECT_NEAR(rig.op.wrench(0).f_W.z(), 0.0, 1e-6);
  for (int i = 0; i < 250; ++i) rig.Step(false);  // half way through the lift: smoothstep(0.5) = 0.5
  EXPECT_NEAR(rig.op.wrench(0).f_W.z(), c.hand_stiffness_N_m * 0.05, 1e-6);
  for (int i = 0; i < 500; ++i) rig.Step(false);
  EXPECT_NEAR(rig.op.wrench(0).f_W.z(), c.hand_stiffness_N_m * 0.1, 1e-6);
  EXPECT_NEAR(rig.op.wrench(1).f_W.z(), c.hand_stiffness_N_m * 0.1, 1e-6);
}

TEST(OperatorModel, StopStandsStillWhileHolding) {
  Rig rig("short_straight");
  for (int i = 0; i < 3000; ++i) rig.Step(true);
  const double s = rig.op.walker().s();
  ASSERT_GT(s, 0.05);
  for (int i = 0; i < 2000; ++i) rig.Step(true, /*stop=*/true);
  EXPECT_NEAR(rig.op.walker().s(), s, 0.3 * 0.3 / (2 * 0.4) + 1e-3);  // only the braking distance
  const double s_stopped = rig.op.walker().s();
  for (int i = 0; i < 1000; ++i) rig.Step(true, true);
  EXPECT_DOUBLE_EQ(rig.op.walker().s(), s_stopped);
}

TEST(OperatorModel, FlagsHandlesOutOfReach) {
  Rig rig("stand_still");
  rig.Step(false);
  EXPECT_FALSE(rig.op.out_of_reach(0));
  // The right hand holds at (0.37, -0.25, -0.35) in O, 0.625 m from its shoulder (0, -0.19, 0.15).
  // 0.6 m higher the handle is only (0.37, -0.06, 0.10) = 0.388 m from the shoulder: still reachable.
  rig.h[1].p_WE += Eigen::Vector3d(0, 0, 0.6);
  rig.Step(false);
  EXPECT_FALSE(rig.op.out_of_reach(0));
  EXPECT_FALSE(rig.op.out_of_reach(1));
  // 1.2 m higher it is (0.37, -0.06, 0.70) = 0.794 m away, beyond reach_max_m = 0.65 (+ 0.01 tolerance).
  rig.h[1].p_WE += Eigen::Vector3d(0, 0, 0.6);
  rig.Step(false);
  EXPECT_FALSE(rig.op.out_of_reach(0));
  EXPECT_TRUE(rig.op.out_of_reach(1));
  EXPECT_LT(rig.op.wrench(1).f_W.z(), 0.0);  // pulls it back down
}

TEST(OperatorConfig, RejectsAHoldingPositionOutOfReach) {
  EXPECT_THROW(LoadOperatorConfig(ConfigNode::LoadString("p_OLh_O: [0.9, 0.2, -0.3]"), "nominal"),
               ConfigError);
  EXPECT_THROW(LoadOperatorConfig(ConfigNode::LoadString("reach: {reach_min_m: 0.7}"), "nominal"),
               ConfigError);
  const ConfigNode ok = ConfigNode::LoadString("style: {speed_mps: 0.2}");
  EXPECT_DOUBLE_EQ(LoadOperatorConfig(ok, "experienced").style.speed_mps, 0.2);
}

}  // namespace
}  // namespace tp
