// Physics of the simulated remote robot, checked against independent predictions.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "teleoperator/remote_model/kinematic_robot.hpp"
#include "teleoperator/remote_sim/remote_sim.hpp"
#include "teleoperator/remote_sim/test/sim_test_util.hpp"

namespace tp::remote {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using testing::HandCommand;
using testing::MakeConfig;
using testing::RunFor;
using testing::TempDir;
using testing::TestWorld;

// Hand position in the arm base frame A.
Vector3d HandInA(const RemoteSim& sim, Side s) {
  return (testing::BasePose(sim) * sim.config().robot.X_BA(s)).inverse() * sim.arm(s).X_WH.translation();
}

TEST(RemoteSim, StartsInTheConfiguredPoseWithTheHandsAtHome) {
  RemoteSimConfig cfg = LoadRemoteSimConfig(testing::SourceRoot() + "/config/remote_sim.yaml");
  cfg.sensor_noise_force_n = cfg.sensor_noise_torque_nm = 0.0;
  RemoteSim sim(cfg);
  EXPECT_NEAR(sim.base().x, -1.75, 1e-12);
  EXPECT_NEAR(sim.base().psi, -M_PI / 2, 1e-12);
  for (Side s : kSides) {
    Vector3d home = cfg.robot.home_p_AH_left;
    if (s == Side::kRight) home.y() = -home.y();
    EXPECT_LT((HandInA(sim, s) - home).norm(), 1e-9);
  }
  // The box waits on the table between the hands, each within grasping distance of a side
  // (config/scenes/make_room5x5.py) but not pressed against it.
  const int box = sim.FindObject("box");
  ASSERT_GE(box, 0);
  const Vector3d p_box = sim.objects()[box].X_WO.translation();
  const Vector3d mid = 0.5 * (sim.arm(Side::kLeft).X_WH.translation() + sim.arm(Side::kRight).X_WH.translation());
  EXPECT_LT((p_box - mid).head<2>().norm(), 0.02);
  RunFor(sim, 0.5);
  for (Side s : kSides) {
    EXPECT_GT(sim.arm(s).contact_points, 0);
    EXPECT_LT(sim.arm(s).wrench_W.norm(), 1e-6);
  }
  EXPECT_NEAR(sim.objects()[box].X_WO.translation().z(), 0.90, 2e-3);  // resting on the table
}

TEST(RemoteSim, BulletRobotMatchesTheKinematicModel) {
  const std::string dir = TempDir("fk");
  RemoteSim sim(MakeConfig(dir, TestWorld{}));
  const RemoteRobotModel& m = sim.config().robot;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    for (Side s : kSides) {
      const ArmKinematics& k = m.kinematics(s);
      ArmCommand c;
      for (int j = 0; j < kArmDofs; ++j) {
        const double lo = std::max(k.q_min[j], -1.5), hi = std::min(k.q_max[j], 1.5);
        c.q[j] = lo + (hi - lo) * u(rng);
      }
      sim.CommandArm(s, c);
    }
    RunFor(sim, 1.5);
    for (Side s : kSides) {
      const ArmState& a = sim.arm(s);
      ASSERT_LT((a.q - a.q_ref).cwiseAbs().maxCoeff(), 1e-6);
      const Isometry3d X = testing::BasePose(sim) * m.X_BA(s) * ArmForwardKinematics(m.kinematics(s), a.q);
      EXPECT_LT((X.translation() - a.X_WH.translation()).norm(), 1e-9);
      EXPECT_LT(Eigen::AngleAxisd(X.linear().transpose() * a.X_WH.linear()).angle(), 1e-9);
    }
  }
}

// The contact model: a hand sphere of radius r and surface stiffness k pressed a depth d into a
// rigid wall (static margin 0) by stiff position-controlled joints pushes with k d (static
// equilibrium, the damping term vanishes at rest).
TEST(RemoteSim, HandPressedIntoAWallPushesWithTheContactStiffnessTimesTheOverlap) {
  TestWorld w;
  w.wall = true;
  w.wall_lo = Vector3d(0.8, -1.0, 0.0);
  const std::string dir = TempDir("wall");
  RemoteSim sim(MakeConfig(dir, w));
  const RemoteRobotModel& m = sim.config().robot;
  // Stop 1 cm short of the wall and settle, then press in slowly along x only (a fast approach
  // would leave the servo lag as a sideways friction load, which is physical but not the point).
  const Vector3d p_home = sim.arm(Side::kLeft).X_WH.translation();
  const Vector3d p0(w.wall_lo.x() - m.hand_radius - 0.01, p_home.y(), p_home.z());
  for (int i = 0; i < 1500; ++i) {
    sim.CommandArm(Side::kLeft, HandCommand(sim, Side::kLeft, p_home + std::min(1.0, i / 1000.0) * (p0 - p_home)));
    sim.Step();
  }
  for (double overlap : {0.002, 0.005, 0.010}) {
    const Vector3d target(w.wall_lo.x() - m.hand_radius + overlap, p0.y(), p0.z());
    for (int i = 0; i < 2000; ++i) {
      sim.CommandArm(Side::kLeft, HandCommand(sim, Side::kLeft, p0 + std::min(1.0, i / 1500.0) * (target - p0)));
      sim.Step();
    }
    const Wrench wr = sim.arm(Side::kLeft).wrench_W;
    const double predicted = m.hand_contact_stiffness * overlap;
    EXPECT_NEAR(wr[0], predicted, 0.01 * predicted) << "overlap " << overlap;
    // Almost purely normal: what is left sideways is static friction holding the servo's last
    // micrometres of sideways motion, and it acts at the sphere's surface, one radius from H.
    const double tangential = wr.segment<2>(1).norm();
    EXPECT_LT(tangential, 0.05 * predicted);
    EXPECT_NEAR(wr.tail<3>().norm(), m.hand_radius * tangential, 1e-3);
    EXPECT_EQ(sim.arm(Side::kRight).wrench_W.norm(), 0.0);  // the other hand touches nothing
  }
}

// Coulomb friction of the hand on the table: sliding at constant speed the tangential force is
// the combined friction coefficient (hand 1.0 x table 0.6, Bullet multiplies them) times the
// normal force, and opposes the motion of the hand (the hand drags the table along).
TEST(RemoteSim, HandSlidingOnTheTableFeelsCoulombFriction) {
  TestWorld w;
  w.table = true;
  const std::string dir = TempDir("friction");
  RemoteSim sim(MakeConfig(dir, w));
  const RemoteRobotModel& m = sim.config().robot;
  const double press = 0.002;
  const Vector3d p0 = sim.arm(Side::kLeft).X_WH.translation();
  const Vector3d down(p0.x(), p0.y(), w.table_hi.z() + m.hand_radius - press);
  for (int i = 0; i < 1500; ++i) {
    sim.CommandArm(Side::kLeft, HandCommand(sim, Side::kLeft, p0 + std::min(1.0, i / 1000.0) * (down - p0)));
    sim.Step();
  }
  const double normal = m.hand_contact_stiffness * press;
  EXPECT_NEAR(sim.arm(Side::kLeft).wrench_W[2], -normal, 0.01 * normal);  // pushes down on the table
  double sum_y = 0, sum_z = 0;
  int n = 0;
  for (int i = 0; i < 1500; ++i) {  // slide +y at 0.1 m/s
    const Vector3d p = down + Vector3d(0, 0.1 * i * 1e-3, 0);
    ArmCommand c = HandCommand(sim, Side::kLeft, p);
    sim.CommandArm(Side::kLeft, c);
    sim.Step();
    if (i > 500) {
      sum_y += sim.arm(Side::kLeft).wrench_W[1];
      sum_z += sim.arm(Side::kLeft).wrench_W[2];
      ++n;
    }
  }
  EXPECT_NEAR(sum_z / n, -normal, 0.02 * normal);
  EXPECT_NEAR(sum_y / n, 0.6 * normal, 0.03 * 0.6 * normal);
}

struct Grasped {
  std::unique_ptr<RemoteSim> sim;
  int box = -1;
};

// Closes both hands on the box from its sides (squeezing it by `squeeze`), grips, lifts by `lift`.
Grasped GraspAndLift(const std::string& name, double lift, double squeeze = 0.002) {
  TestWorld w;
  w.table = true;
  w.box = true;
  w.box_xyz = Vector3d(0.6, 0.0, 0.70 + 0.125 + 5e-4);
  Grasped g;
  g.sim = std::make_unique<RemoteSim>(MakeConfig(TempDir(name), w));
  RemoteSim& sim = *g.sim;
  g.box = sim.FindObject("box");
  const double r = sim.config().robot.hand_radius;
  Vector3d start[2], side[2];
  for (Side s : kSides) {
    const double sign = s == Side::kLeft ? -1.0 : 1.0;
    start[Index(s)] = sim.arm(s).X_WH.translation();
    side[Index(s)] = Vector3d(0.6, sign * (w.box_half.y() + r - squeeze), 0.825);
  }
  auto drive = [&](double seconds, auto target, double grip) {
    for (int i = 0, n = static_cast<int>(seconds * 1000); i < n; ++i) {
      const double f = std::min(1.0, (i + 1.0) / (0.7 * n));
      for (Side s : kSides) sim.CommandArm(s, HandCommand(sim, s, target(s, f), grip));
      sim.Step();
    }
  };
  drive(1.5, [&](Side s, double f) -> Vector3d { return start[Index(s)] + f * (side[Index(s)] - start[Index(s)]); }, 0.0);
  drive(0.2, [&](Side s, double) -> Vector3d { return side[Index(s)]; }, 1.0);
  drive(1.5, [&](Side s, double f) -> Vector3d { return side[Index(s)] + Vector3d(0, 0, f * lift); }, 1.0);
  return g;
}

TEST(RemoteSim, BothHandsHoldTheLiftedBoxWithItsWeightSharedEqually) {
  Grasped g = GraspAndLift("hold", 0.10);
  RemoteSim& sim = *g.sim;
  ASSERT_EQ(sim.arm(Side::kLeft).grasped, g.box);
  ASSERT_EQ(sim.arm(Side::kRight).grasped, g.box);
  RunFor(sim, 0.5);
  EXPECT_NEAR(sim.objects()[g.box].X_WO.translation().z(), 0.825 + 0.10, 3e-3);
  const double weight = 3.0 * 9.81;
  const Wrench wl = sim.arm(Side::kLeft).wrench_W, wr = sim.arm(Side::kRight).wrench_W;
  EXPECT_NEAR(wl[2] + wr[2], weight, 0.005 * weight);  // the hands push the box up
  EXPECT_NEAR(wl[2], wr[2], 0.05 * weight);            // symmetric grasp, symmetric load
  EXPECT_NEAR(wl[1] + wr[1], 0.0, 0.5);                // squeeze forces cancel
}

TEST(RemoteSim, BothHandsCarryTheBox3mAt0p3mpsWithoutDroppingIt) {
  Grasped g = GraspAndLift("carry", 0.10);
  RemoteSim& sim = *g.sim;
  ASSERT_EQ(sim.arm(Side::kLeft).grasped, g.box);
  ASSERT_EQ(sim.arm(Side::kRight).grasped, g.box);
  // The hands hold still in the base frame while the base drives 3 m at 0.3 m/s backwards, away
  // from the table (plus its acceleration and braking at the limits).
  Vector3d p_BH[2];
  for (Side s : kSides) p_BH[Index(s)] = testing::BasePose(sim).inverse() * sim.arm(s).X_WH.translation();
  const Vector3d box0 = sim.objects()[g.box].X_WO.translation();
  const double x0 = sim.base().x;
  double lowest = INFINITY;
  for (int i = 0; i < 14000; ++i) {
    const double travelled = x0 - sim.base().x;
    sim.CommandBase(PlanarVelocity{travelled < 3.0 - 0.045 ? -0.3 : 0.0, 0.0, 0.0});  // 0.3^2 / (2 a)
    for (Side s : kSides)
      sim.CommandArm(s, HandCommand(sim, s, testing::BasePose(sim) * p_BH[Index(s)], 1.0));
    sim.Step();
    lowest = std::min(lowest, sim.objects()[g.box].X_WO.translation().z());
  }
  const Vector3d box1 = sim.objects()[g.box].X_WO.translation();
  EXPECT_NEAR(box0.x() - box1.x(), 3.0, 0.05);
  EXPECT_EQ(sim.arm(Side::kLeft).grasped, g.box);
  EXPECT_EQ(sim.arm(Side::kRight).grasped, g.box);
  EXPECT_EQ(sim.slip_events(), 0);
  EXPECT_GT(lowest, box0.z() - 0.02);  // carried level: it never sagged more than 2 cm
}

TEST(RemoteSim, OpeningAndWithdrawingTheHandsDropsTheBoxBackOnTheTable) {
  Grasped g = GraspAndLift("drop", 0.05);
  RemoteSim& sim = *g.sim;
  // Grip open: the grasp ends, but the hands still squeeze the box and friction holds it.
  Vector3d p[2];
  for (Side s : kSides) {
    p[Index(s)] = sim.arm(s).X_WH.translation();
    sim.CommandArm(s, HandCommand(sim, s, p[Index(s)], 0.0));
  }
  RunFor(sim, 0.5);
  EXPECT_EQ(sim.arm(Side::kLeft).grasped, -1);
  EXPECT_EQ(sim.arm(Side::kRight).grasped, -1);
  EXPECT_NEAR(sim.objects()[g.box].X_WO.translation().z(), 0.875, 3e-3);
  // Withdrawing the hands 2 cm lets it fall back onto the table.
  for (Side s : kSides) {
    const double sign = s == Side::kLeft ? -1.0 : 1.0;
    sim.CommandArm(s, HandCommand(sim, s, p[Index(s)] + Vector3d(0, sign * 0.02, 0), 0.0));
  }
  RunFor(sim, 1.0);
  EXPECT_NEAR(sim.objects()[g.box].X_WO.translation().z(), 0.825, 3e-3);
  EXPECT_EQ(sim.slip_events(), 0);
}

TEST(RemoteSim, PullingTheHandsApartMakesTheBoxSlipOut) {
  Grasped g = GraspAndLift("slip", 0.05);
  RemoteSim& sim = *g.sim;
  const Vector3d pl = sim.arm(Side::kLeft).X_WH.translation();
  const Vector3d pr = sim.arm(Side::kRight).X_WH.translation();
  for (int i = 0; i < 1500 && sim.slip_events() == 0; ++i) {
    const double d = 0.05 * std::min(1.0, i / 1000.0);
    sim.CommandArm(Side::kLeft, HandCommand(sim, Side::kLeft, pl - Vector3d(0, d, 0), 1.0));
    sim.CommandArm(Side::kRight, HandCommand(sim, Side::kRight, pr + Vector3d(0, d, 0), 1.0));
    sim.Step();
  }
  EXPECT_GE(sim.slip_events(), 1);
  EXPECT_TRUE(sim.arm(Side::kLeft).grasped < 0 || sim.arm(Side::kRight).grasped < 0);
}

TEST(RemoteSim, BaseFollowsVelocityCommandsWithinItsSpeedAndAccelerationLimits) {
  RemoteSim sim(MakeConfig(TempDir("base"), TestWorld{}));
  const PlanarLimits lim = sim.config().robot.base_limits;
  double v_prev = 0, max_acc = 0;
  for (int i = 0; i < 3000; ++i) {
    sim.CommandBase(PlanarVelocity{3.0, 0.0, 0.0});  // beyond the speed limit
    sim.Step();
    max_acc = std::max(max_acc, (sim.base().vx - v_prev) / 1e-3);
    v_prev = sim.base().vx;
  }
  EXPECT_NEAR(sim.base().vx, lim.max_speed, 1e-6);
  EXPECT_LT(max_acc, lim.max_accel * 1.01);
  // Ramp-up time v/a, then cruise: x = v t - v^2 / (2 a).
  EXPECT_NEAR(sim.base().x, lim.max_speed * 3.0 - lim.max_speed * lim.max_speed / (2 * lim.max_accel), 0.01);
  // The hands ride along: their position in B does not change.
  const Vector3d in_a = HandInA(sim, Side::kRight);
  Vector3d home = sim.config().robot.home_p_AH_left;
  home.y() = -home.y();
  EXPECT_LT((in_a - home).norm(), 1e-6);
  // Yaw rate.
  for (int i = 0; i < 2000; ++i) {
    sim.CommandBase(PlanarVelocity{0.0, 0.0, 0.5});
    sim.Step();
  }
  EXPECT_NEAR(sim.base().psi_dot, 0.5, 1e-6);
}

TEST(RemoteSim, ControlledStopDeceleratesAtTheLimitsAndHolds) {
  RemoteSim sim(MakeConfig(TempDir("stop"), TestWorld{}));
  const RemoteRobotModel& m = sim.config().robot;
  ArmCommand c;
  c.q = sim.arm(Side::kLeft).q_ref;
  c.q[1] -= 1.0;  // a large move of the first SCARA joint
  sim.CommandArm(Side::kLeft, c);
  for (int i = 0; i < 150; ++i) {
    sim.CommandBase(PlanarVelocity{0.8, 0.0, 0.0});
    sim.Step();
  }
  const double v0 = sim.arm(Side::kLeft).qd[1];
  ASSERT_LT(v0, -1.0);
  sim.StopArm(Side::kLeft);
  sim.StopBase();
  const double a = m.JointLimits(Side::kLeft, 1).max_acceleration;
  int steps = 0;
  while (steps < 2000 && sim.arm(Side::kLeft).qd_ref[1] != 0.0) {
    sim.Step();
    ++steps;
    ASSERT_LE(std::abs(sim.arm(Side::kLeft).qd_ref[1]), std::abs(v0) + 1e-9);
  }
  EXPECT_NEAR(steps * 1e-3, std::abs(v0) / a, 2e-3);  // the reference brakes at the limit
  // The joint follows its servo (time constant tau) and comes to rest within a few tau.
  RunFor(sim, 5 * sim.config().motor_time_constant_s);
  EXPECT_LT(std::abs(sim.arm(Side::kLeft).qd[1]), 0.01 * std::abs(v0));
  const double q_stop = sim.arm(Side::kLeft).q[1];
  RunFor(sim, 1.0);
  EXPECT_NEAR(sim.arm(Side::kLeft).q[1], q_stop, 1e-4);  // holds
  EXPECT_NEAR(sim.base().vx, 0.0, 1e-9);                 // the base stopped too
  EXPECT_TRUE(sim.arm(Side::kLeft).stopping);
}

TEST(RemoteSim, FixedSeedRunsAreBitwiseRepeatable) {
  auto run = [](uint64_t seed, const std::string& name) {
    TestWorld w;
    w.table = true;
    w.box = true;
    w.box_xyz = Vector3d(0.6, 0.0, 0.70 + 0.125 + 5e-4);
    w.noise_force = 0.1;
    w.noise_torque = 0.01;
    w.seed = seed;
    RemoteSim sim(MakeConfig(TempDir(name), w));
    std::vector<double> trace;
    const Vector3d p0 = sim.arm(Side::kLeft).X_WH.translation();
    for (int i = 0; i < 1500; ++i) {
      sim.CommandArm(Side::kLeft, HandCommand(sim, Side::kLeft, p0 + Vector3d(0, 0.03 * std::min(1.0, i / 800.0), 0), 1.0));
      sim.CommandBase(PlanarVelocity{0.0, 0.2, 0.1});
      sim.Step();
      for (Side s : kSides) {
        const ArmState& a = sim.arm(s);
        trace.insert(trace.end(), a.q.data(), a.q.data() + 7);
        trace.insert(trace.end(), a.wrench_W.data(), a.wrench_W.data() + 6);
      }
      const Vector3d pb = sim.objects()[0].X_WO.translation();
      trace.insert(trace.end(), {sim.base().x, sim.base().y, pb.x(), pb.y(), pb.z()});
    }
    return trace;
  };
  const std::vector<double> a = run(7, "rep_a"), b = run(7, "rep_b"), c = run(8, "rep_c");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0);  // the seed matters
}

// The two implementations of RemoteRobot agree where they should: from the shipped config, the
// kinematic robot starts with the base and both hands where Bullet's multibody puts them (forward
// kinematics against Bullet's own link transforms), and after the same arm and base commands for
// 1.5 s the hands are within a few millimetres of each other (Bullet's servo lags a little).
TEST(RemoteRobot, TheKinematicRobotMovesLikeTheSimulationWithoutContact) {
  RemoteSimConfig cfg = LoadRemoteSimConfig(testing::SourceRoot() + "/config/remote_sim.yaml");
  cfg.sensor_noise_force_n = cfg.sensor_noise_torque_nm = 0.0;
  RemoteSim sim(cfg);
  KinematicRobotStart start{cfg.initial_x, cfg.initial_y, cfg.initial_psi, {}};
  for (const SceneObject& o : cfg.scene.objects)
    if (o.type == SceneObjectType::kDynamic) start.objects.push_back(ObjectState{o.name, o.X_WO});
  const auto kin = std::make_unique<KinematicRobot>(cfg.robot, cfg.time_step_s, std::move(start));
  ASSERT_EQ(kin->objects().size(), sim.objects().size());
  for (Side s : kSides)
    EXPECT_LT((kin->arm(s).X_WH.translation() - sim.arm(s).X_WH.translation()).norm(), 1e-6);
  for (Side s : kSides) {
    ArmCommand c;
    c.q = cfg.robot.HomeConfiguration(s);
    c.q[0] += 0.05;   // the column up 5 cm
    c.q[3] += 0.3;    // and a wrist joint
    sim.CommandArm(s, c);
    kin->CommandArm(s, c);
  }
  sim.CommandBase(PlanarVelocity{0.1, 0.0, 0.0});
  kin->CommandBase(PlanarVelocity{0.1, 0.0, 0.0});
  for (int i = 0; i < 1500; ++i) {
    sim.Step();
    kin->Step();
  }
  EXPECT_NEAR(kin->base().x, sim.base().x, 2e-3);
  for (Side s : kSides) {
    EXPECT_LT((kin->arm(s).X_WH.translation() - sim.arm(s).X_WH.translation()).norm(), 5e-3) << SideName(s);
    EXPECT_LT((kin->arm(s).q - sim.arm(s).q).cwiseAbs().maxCoeff(), 5e-3) << SideName(s);
  }
  EXPECT_NEAR(kin->time(), sim.time(), 1e-9);
}

// The Bullet backend reads only its own section: a simulation key outside it is not its, and a
// misspelt key inside it is refused naming the file and the key.
TEST(RemoteSimConfig, TheBulletSectionHoldsTheSimulationsKeys) {
  const std::string dir = testing::TempDir("bullet_section");
  TestWorld w;
  w.extra = "grasp: {max_force_n: 123}\nphysics: {solver_iterations: 7}";
  const RemoteSimConfig c = MakeConfig(dir, w);
  EXPECT_EQ(c.grasp_max_force_n, 123.0);
  EXPECT_EQ(c.solver_iterations, 7);
  w.extra = "physics: {solver_iteratons: 7}";
  try {
    MakeConfig(dir, w);
    FAIL() << "accepted bullet.physics.solver_iteratons";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bullet.physics.solver_iteratons"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(dir + "/remote_sim.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tp::remote

