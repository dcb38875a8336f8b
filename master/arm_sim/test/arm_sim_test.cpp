#include "master/arm_sim/arm_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tp {
namespace {

haptic_command_t Command(const Vector7d& q, const Vector7d& qd = Vector7d::Zero(), bool enable = true) {
  haptic_command_t c{};
  for (int i = 0; i < 7; ++i) {
    c.q_ref[i] = q[i];
    c.qd_ref[i] = qd[i];
  }
  c.enable = enable;
  return c;
}

ArmSimConfig Quiet() {
  ArmSimConfig c;
  c.ft_noise_force_N = 0;
  c.ft_noise_torque_Nm = 0;
  return c;
}

TEST(ArmSim, StartsAtTheHomeConfigurationAndHoldsWithoutCommands) {
  const Vishard7Model m;
  ArmSim sim(Quiet(), m, 1);
  EXPECT_TRUE(sim.holding());
  const Vector7d q0 = sim.q();
  EXPECT_LT((q0 - HomeConfiguration(m)).norm(), 1e-12);
  for (int i = 0; i < 500; ++i) sim.Step(0.001, Eigen::Vector3d(50, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_LT((sim.q() - q0).norm(), 1e-12);  // the operator's push alone does not move it
}

TEST(ArmSim, JointsFollowTheReferenceWithinTheirSpeedAndAccelerationLimits) {
  const Vishard7Model m;
  ArmSim sim(Quiet(), m, 1);
  Vector7d target = sim.q();
  target[0] += 20.0;   // 32 mm of linear axis
  target[1] += 0.3;
  target[5] += 0.2;
  Vector7d prev_qd = sim.qd();
  for (int i = 0; i < 1500; ++i) {
    ASSERT_TRUE(sim.ApplyCommand(Command(target)));
    sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    for (int j = 0; j < 7; ++j) {
      ASSERT_LE(std::abs(sim.qd()[j]), m.qd_max[j] + 1e-9);
      ASSERT_LE(std::abs(sim.qd()[j] - prev_qd[j]), m.qdd_max[j] * 0.001 + 1e-9);
    }
    prev_qd = sim.qd();
  }
  EXPECT_LT((sim.q() - target).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(ArmSim, TracksARampWithVelocityFeedForwardWithoutLag) {
  const Vishard7Model m;
  ArmSim sim(Quiet(), m, 1);
  const Vector7d q0 = sim.q();
  Vector7d qd = Vector7d::Zero();
  qd[1] = 0.5;
  for (int i = 1; i <= 1000; ++i) {
    sim.ApplyCommand(Command(q0 + qd * (i * 0.001), qd));
    sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  EXPECT_NEAR(sim.q()[1], q0[1] + 0.5, 2e-3);  // 2nd-order loop + feed-forward: no ramp lag
}

TEST(ArmSim, EncodersQuantiseToCountsPerRevolutionTimesGearRatio) {
  const Vishard7Model m;
  ArmSimConfig c = Quiet();
  ArmSim sim(c, m, 1);
  Vector7d target = sim.q();
  target[0] += 1.2345;
  target[2] += 0.012345;
  for (int i = 0; i < 1000; ++i) {
    sim.ApplyCommand(Command(target));
    sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  haptic_sensor_t s{};
  sim.FillSensor(&s);
  for (int i = 0; i < 7; ++i) {
    const double per_rad = c.encoder_counts_per_rev[i] * c.gear_ratio[i] / (2 * M_PI);
    EXPECT_EQ(s.encoder[i], std::lround(sim.q()[i] * per_rad)) << i;
    EXPECT_DOUBLE_EQ(s.q[i], s.encoder[i] / per_rad);
    EXPECT_LE(std::abs(s.q[i] - sim.q()[i]), 0.5 / per_rad + 1e-15);
  }
  // Linear axis: 30000 counts per 10 mm revolution, 0.33 um per count.
  EXPECT_NEAR(2 * M_PI / 30000 * m.MetresPerRadian(), 0.01 / 30000, 1e-18);
}

TEST(ArmSim, ForceSensorMeasuresTheHandWrenchInEPlusHandleWeightAndOffset) {
  const Vishard7Model m;
  ArmSimConfig c = Quiet();
  c.handle_com_E_m = Eigen::Vector3d(0.02, 0, 0.01);
  Vector7d q = HomeConfiguration(m);
  q[4] = 0.7;  // tilt the handle so gravity has components in all of E
  q[5] = 1.2;
  q[6] = -0.4;
  c.initial_q = q;
  ArmSim sim(c, m, 1);
  const Eigen::Vector3d f_N(3, -4, 12), tau_N(0.1, 0.2, -0.3);
  sim.Step(0.001, f_N, tau_N);
  haptic_sensor_t s{};
  sim.FillSensor(&s);
  const Eigen::Matrix3d R = ForwardKinematics(m, q).linear();
  const Eigen::Vector3d g_E = R.transpose() * Eigen::Vector3d(0, 0, -9.81 * c.handle_mass_kg);
  const Eigen::Vector3d f_expect = R.transpose() * f_N + g_E + c.ft_offset_force_N;
  const Eigen::Vector3d t_expect = R.transpose() * tau_N + c.handle_com_E_m.cross(g_E) + c.ft_offset_torque_Nm;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.ft_force[i], f_expect[i], 1e-9);
    EXPECT_NEAR(s.ft_torque[i], t_expect[i], 1e-9);
  }
  EXPECT_FALSE(s.ft_saturated);
  sim.Step(0.001, Eigen::Vector3d(0, 0, -2000), Eigen::Vector3d::Zero());
  sim.FillSensor(&s);
  EXPECT_TRUE(s.ft_saturated);
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(s.ft_force[i]), c.ft_range_force_N[i]);
}

TEST(ArmSim, ForceSensorNoiseHasTheConfiguredSpreadAndIsReproducible) {
  const Vishard7Model m;
  ArmSimConfig c;
  c.ft_noise_force_N = 0.2;
  ArmSim a(c, m, 42), b(c, m, 42), other(c, m, 43);
  double sum = 0, sum2 = 0;
  const int n = 20000;
  haptic_sensor_t sa{}, sb{}, so{};
  bool differs = false;
  for (int i = 0; i < n; ++i) {
    a.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    b.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    other.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    a.FillSensor(&sa);
    b.FillSensor(&sb);
    other.FillSensor(&so);
    ASSERT_EQ(sa.ft_force[0], sb.ft_force[0]);
    differs |= sa.ft_force[0] != so.ft_force[0];
    sum += sa.ft_force[0];
    sum2 += sa.ft_force[0] * sa.ft_force[0];
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd, 0.2, 0.01);
  EXPECT_TRUE(differs);
}

TEST(ArmSim, RejectsNonFiniteAndOutOfLimitCommands) {
  const Vishard7Model m;
  ArmSim sim(Quiet(), m, 1);
  Vector7d q = sim.q();
  haptic_command_t bad = Command(q);
  bad.q_ref[3] = NAN;
  EXPECT_FALSE(sim.ApplyCommand(bad));
  bad = Command(q);
  bad.q_ref[2] = 0.5;  // beyond the q3 limit
  EXPECT_FALSE(sim.ApplyCommand(bad));
  bad = Command(q);
  bad.qd_ref[1] = 100;
  EXPECT_FALSE(sim.ApplyCommand(bad));
  EXPECT_EQ(sim.rejected_commands(), 3);
  EXPECT_TRUE(sim.holding());
  for (int i = 0; i < 100; ++i) sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((sim.q() - q).norm(), 1e-12);
}

TEST(ArmSim, HoldsWhenDisabledOrWhenCommandsStop) {
  const Vishard7Model m;
  ArmSimConfig c = Quiet();
  c.command_timeout_s = 0.05;
  ArmSim sim(c, m, 1);
  Vector7d q = sim.q();
  Vector7d qd = Vector7d::Zero();
  qd[1] = 0.5;
  for (int i = 1; i <= 200; ++i) {
    sim.ApplyCommand(Command(q + qd * (i * 0.001), qd));
    sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  EXPECT_FALSE(sim.holding());
  for (int i = 0; i < 45; ++i) sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(sim.holding());
  for (int i = 0; i < 10; ++i) sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(sim.holding());  // watchdog
  for (int i = 0; i < 500; ++i) sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT(std::abs(sim.qd()[1]), 1e-6);
  const Vector7d held = sim.q();
  sim.ApplyCommand(Command(HomeConfiguration(m), Vector7d::Zero(), false));
  for (int i = 0; i < 100; ++i) {
    sim.ApplyCommand(Command(HomeConfiguration(m), Vector7d::Zero(), false));
    sim.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  EXPECT_LT((sim.q() - held).norm(), 1e-9);  // enable = false ignores q_ref
}

TEST(ArmSim, GripAndFaultAppearInTheSensorMessage) {
  const Vishard7Model m;
  ArmSim sim(Quiet(), m, 1);
  sim.SetGrip(1.7);
  sim.SetFault(4);
  haptic_sensor_t s{};
  sim.FillSensor(&s);
  EXPECT_EQ(s.grip, 1.0);
  EXPECT_EQ(s.fault, 4);
}

TEST(ArmSimConfig, KeysOverrideDefaultsAndBadValuesNameTheKey) {
  const ConfigNode n = ConfigNode::LoadString(R"(
joint_bandwidth_hz: 40
gear_ratio: [1, 160, 160, 100, 100, 100, 50]
ft_offset_force_N: [0, 0, 1]
initial_q_rad: [0, 0.9, -1.8, 0.9, 0, 1.5708, 0]
)", "sim.yaml");
  const ArmSimConfig c = LoadArmSimConfig(n);
  n.CheckAllKeysUsed();
  EXPECT_EQ(c.joint_bandwidth_hz, 40);
  EXPECT_EQ(c.gear_ratio[1], 160);
  EXPECT_EQ(c.ft_offset_force_N.z(), 1);
  ASSERT_TRUE(c.initial_q.has_value());
  EXPECT_EQ((*c.initial_q)[2], -1.8);
  EXPECT_THROW(LoadArmSimConfig(ConfigNode::LoadString("gear_ratio: [1, 2]")), ConfigError);
  EXPECT_THROW(LoadArmSimConfig(ConfigNode::LoadString("joint_bandwidth_hz: -3")), ConfigError);
  ArmSimConfig outside;
  outside.initial_q = Vector7d::Zero();  // q3 = 0 is beyond the q3 limit
  EXPECT_THROW(ArmSim(outside, Vishard7Model{}, 1), ConfigError);
}

}  // namespace
}  // namespace tp
