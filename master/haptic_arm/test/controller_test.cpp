// Closed-loop tests of the controller against the ArmSim mechanics (see rig.hpp).
#include "master/haptic_arm/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "master/haptic_arm/test/rig.hpp"

namespace tp {
namespace {

using S = haptic_state_t;
using arm_testing::Rig;

double StepResponse(double m, double d, double f, double t) {
  const double tau = m / d;
  return f / d * (t - tau * (1 - std::exp(-t / tau)));
}

TEST(HapticArmController, TaresTheSensorOffsetThenRunsFromTheMeasuredPose) {
  Rig rig;
  rig.Step();
  EXPECT_EQ(rig.ctl.mode(), ArmMode::kTare);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_HOLDING);
  EXPECT_FALSE(rig.out.command.enable);
  rig.StartRunning();
  const ArmSimConfig sim_defaults;
  EXPECT_LT((rig.ctl.ft_offset_force() - sim_defaults.ft_offset_force_N).norm(), 0.02);
  EXPECT_LT((rig.ctl.ft_offset_torque() - sim_defaults.ft_offset_torque_Nm).norm(), 0.002);
  EXPECT_LT((rig.ctl.admittance().p_W() - rig.p_WE_true()).norm(), 1e-4);
  EXPECT_TRUE(rig.out.command.enable);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::RUNNING});
}

TEST(HapticArmController, ConstantOperatorForceMovesTheHandleAsTheMassDamperModelPredicts) {
  Rig rig;
  rig.StartRunning();
  const Eigen::Vector3d ref0 = rig.ctl.admittance().p_W(), true0 = rig.p_WE_true();
  rig.f_hand_W = Eigen::Vector3d(5.0, 0, 0);  // along W's x; the base N is yawed by 0.5 rad
  const double m = rig.cfg.admittance.mass_horizontal_kg, d = rig.cfg.admittance.damping_horizontal_Ns_m;
  const double f_eff = 5.0 - rig.cfg.sensor.dead_band_N;
  for (int k = 1; k <= 500; ++k) {
    rig.Step();
    if (k % 50 == 0) {
      // The sensor sees the force one cycle after it is applied.
      const double expect = StepResponse(m, d, f_eff, (k - 1) * rig.dt);
      const Eigen::Vector3d ref = rig.ctl.admittance().p_W() - ref0, tru = rig.p_WE_true() - true0;
      EXPECT_NEAR(ref.x(), expect, 2e-4) << k;
      // Across the motion only the tare's residual offset (~3 mN) acts.
      EXPECT_LT(ref.tail<2>().norm(), 5e-4) << k;
      EXPECT_NEAR(tru.x(), expect, 1.5e-3) << k;
      EXPECT_LT(tru.tail<2>().norm(), 1e-3) << k;
    }
  }
  EXPECT_EQ(rig.seen_flags & (int32_t{S::FLAG_HOLDING} | S::FLAG_IK_CLAMPED | S::FLAG_VELOCITY_LIMIT), 0);
}

TEST(HapticArmController, MovingPlatformLeavesTheHandleStillInTheRoom) {
  Rig rig;
  rig.StartRunning();
  const Eigen::Vector3d p0 = rig.p_WE_true();
  const Eigen::Matrix3d R0 = rig.R_WE_true();
  const Vector7d q0 = rig.sim.q();
  rig.platform_v_target = Eigen::Vector3d(-0.1, 0.1, 0.2);
  double worst = 0, worst_angle = 0;
  for (int k = 0; k < 1000; ++k) {
    rig.Step();
    worst = std::max(worst, (rig.p_WE_true() - p0).norm());
    worst_angle = std::max(worst_angle, Eigen::AngleAxisd(R0.transpose() * rig.R_WE_true()).angle());
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst_angle, 0.2 * M_PI / 180);
  // ... because the arm moved under it.
  EXPECT_GT((rig.sim.q() - q0).segment<3>(1).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_EQ(rig.seen_flags & (int32_t{S::FLAG_HOLDING} | S::FLAG_IK_CLAMPED), 0);
}

TEST(HapticArmController, StalePlatformPoseKeepsTheLastPoseAndReacquiringDoesNotJump) {
  Rig rig;
  rig.StartRunning();
  rig.platform_v_target.x() = 0.1;
  rig.platform_accel = 100;
  rig.platform_on = false;
  const Eigen::Vector3d p_N0 = rig.sim.p_NE_N();
  rig.Run(0.2);  // the platform moves 2 cm while its pose is stale
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_PLATFORM_STALE);
  EXPECT_FALSE(rig.out.state.flags & S::FLAG_HOLDING);
  EXPECT_LT((rig.sim.p_NE_N() - p_N0).norm(), 1e-3);  // the handle stays put on the arm
  rig.platform_v_target.x() = 0;
  rig.Step();
  rig.platform_on = true;
  const Eigen::Vector3d p_N1 = rig.sim.p_NE_N();
  rig.Run(0.05);
  EXPECT_FALSE(rig.out.state.flags & S::FLAG_PLATFORM_STALE);
  EXPECT_LT((rig.sim.p_NE_N() - p_N1).norm(), 1e-3);  // re-anchored in N: no 2 cm jump
  EXPECT_LT(rig.max_step.maxCoeff(), 1.0);
}

TEST(HapticArmController, StaleSensorHoldsAndResumesFromTheMeasuredPose) {
  Rig rig;
  rig.StartRunning();
  rig.f_hand_W = Eigen::Vector3d(0, 8, 0);
  rig.Run(0.2);
  rig.sensor_on = false;
  rig.Run(0.025);  // stale after stale.sensor_s = 20 ms
  EXPECT_EQ(rig.ctl.mode(), ArmMode::kHolding);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_SENSOR_STALE);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_HOLDING);
  EXPECT_FALSE(rig.out.command.enable);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::SAFE_STOP});
  rig.Run(0.2);
  const Eigen::Vector3d held = rig.p_WE_true();
  rig.Run(0.1);
  EXPECT_LT((rig.p_WE_true() - held).norm(), 1e-6);  // the device holds although the hand pushes
  rig.sensor_on = true;
  rig.f_hand_W.setZero();
  rig.max_step.setZero();
  rig.Run(0.05);
  EXPECT_EQ(rig.ctl.mode(), ArmMode::kRunning);
  EXPECT_LT((rig.p_WE_true() - held).norm(), 1e-3);
  EXPECT_LT(rig.max_step.maxCoeff(), 1.0);
}

TEST(HapticArmController, EstopHoldsUntilResetThenContinuesWithoutAJump) {
  Rig rig;
  rig.StartRunning();
  rig.f_hand_W = Eigen::Vector3d(0, 0, 10);
  rig.Run(0.1);
  rig.estop = true;
  rig.Run(0.3);
  EXPECT_EQ(rig.ctl.mode(), ArmMode::kEstop);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_ESTOP);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::ESTOPPED});
  const Eigen::Vector3d held = rig.p_WE_true();
  rig.Run(0.3);
  EXPECT_LT((rig.p_WE_true() - held).norm(), 1e-6);
  rig.estop = false;
  rig.f_hand_W.setZero();
  rig.max_step.setZero();
  rig.Step();
  EXPECT_EQ(rig.ctl.mode(), ArmMode::kRunning);
  EXPECT_LT((rig.ctl.admittance().p_W() - held).norm(), 1e-4);
  rig.Run(0.1);
  EXPECT_LT(rig.max_step.maxCoeff(), 1.0);
}

TEST(HapticArmController, RendersTheNegativeOfTheRemoteWrenchAndDropsItWhenStale) {
  Rig rig;
  rig.StartRunning();
  // The operator pushes +y with 10 N; the remote hand pushes the environment with the same
  // (effective) force, so the environment pushes back and the handle stands still.
  rig.f_hand_W = Eigen::Vector3d(0, 10, 0);
  const double f_eff = 10 - rig.cfg.sensor.dead_band_N;
  rig.feedback.force[1] = f_eff;
  rig.feedback.valid = true;
  rig.feedback_on = true;
  rig.Step();
  const Eigen::Vector3d p0 = rig.p_WE_true();
  rig.Run(0.5);
  EXPECT_NEAR(rig.out.state.f_environment_W[1], -f_eff, 1e-12);
  EXPECT_NEAR(rig.out.state.f_operator_W[1], f_eff, 0.2);
  EXPECT_LT((rig.p_WE_true() - p0).norm(), 2e-3);
  EXPECT_FALSE(rig.out.state.flags & S::FLAG_FEEDBACK_STALE);
  // The remote side goes silent: after the timeout the feedback term is dropped.
  rig.feedback_on = false;
  rig.Run(rig.cfg.timeouts.feedback_s - 0.005);
  EXPECT_FALSE(rig.out.state.flags & S::FLAG_FEEDBACK_STALE);
  rig.Run(0.01);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_FEEDBACK_STALE);
  EXPECT_EQ(rig.out.state.f_environment_W[1], 0.0);
  const Eigen::Vector3d p1 = rig.p_WE_true();
  rig.Run(0.5);
  EXPECT_GT(rig.p_WE_true().y() - p1.y(), 0.05);
}

// Passivity (common/tdpa): a remote wrench that would push the free handle gives it energy; the
// handle may take no more than the remote side has put into the channel (energy_in_J).
TEST(HapticArmController, RendersAPushingRemoteWrenchOnlyWithTheRemoteSidesEnergy) {
  for (const double remote_energy_J : {0.0, 100.0}) {
    Rig rig;
    rig.StartRunning();
    rig.feedback.force[1] = 10.0;  // the environment pushes the handle -y, the operator lets go
    rig.feedback.valid = true;
    rig.feedback.seq = 1;
    rig.feedback_on = true;
    rig.Step();  // the first message sets the baseline
    rig.feedback.seq = 2;
    rig.feedback.energy_in_J[1] = remote_energy_J;
    const Eigen::Vector3d p0 = rig.p_WE_true();
    rig.Run(0.5);
    const double moved = p0.y() - rig.p_WE_true().y();
    const haptic_state_t& s = rig.out.state;
    if (remote_energy_J == 0) {
      EXPECT_LT(moved, 0.005);  // a cycle's push at most, then the force is scaled to 0
      EXPECT_NEAR(s.f_environment_W[1], 0.0, 0.5);
      EXPECT_GT(s.energy_dissipated_J[1], 0.0);
      EXPECT_LT(s.energy_out_J[1], 1e-9);
    } else {
      EXPECT_GT(moved, 0.1);  // 10 N on 3 kg with 25 N s/m: 0.4 m/s within 0.2 s
      EXPECT_NEAR(s.f_environment_W[1], -10.0, 1e-12);
      EXPECT_EQ(s.energy_dissipated_J[1], 0.0);
      // The handle got what the force did on it: 10 N over the distance moved.
      EXPECT_NEAR(s.energy_out_J[1], 10.0 * moved, 0.01 * 10.0 * moved);
      EXPECT_FALSE(s.flags & S::FLAG_PASSIVITY);
    }
  }
}

TEST(HapticArmController, LimitsTheRenderedEnvironmentWrenchToTheTable2PeakValues) {
  Rig rig;
  rig.StartRunning();
  rig.feedback.force[0] = 1000;
  rig.feedback.force[2] = -1000;
  rig.feedback.torque[0] = 50;
  rig.feedback.valid = true;
  rig.feedback_on = true;
  rig.Step();
  const Vishard7Model& m = rig.cfg.model;
  EXPECT_NEAR(rig.out.state.f_environment_W[0], -m.force_horizontal_max, 1e-9);
  EXPECT_NEAR(rig.out.state.f_environment_W[2], m.force_vertical_max, 1e-9);
  const Eigen::Vector3d tau_W(rig.out.state.f_environment_W[3], rig.out.state.f_environment_W[4],
                              rig.out.state.f_environment_W[5]);
  EXPECT_LE(tau_W.norm(), std::hypot(m.torque_roll_max, 2 * m.torque_pitch_yaw_max) + 1e-9);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_FORCE_LIMIT);
  // An invalid remote measurement is not rendered.
  rig.feedback.valid = false;
  rig.Step();
  EXPECT_EQ(rig.out.state.f_environment_W[0], 0.0);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_FEEDBACK_STALE);
}

TEST(HapticArmController, VirtualWallHoldsTheHandleAtTheSpringEquilibriumInsideTheWorkspace) {
  Rig rig;
  rig.platform.psi = 0;
  rig.StartRunning();
  rig.f_hand_W = Eigen::Vector3d(20, 0, 0);  // radially outwards (the handle is straight ahead)
  double r_max_seen = 0;
  for (int k = 0; k < 3000; ++k) {
    rig.Step();
    r_max_seen = std::max(r_max_seen, rig.sim.p_NE_N().head<2>().norm());
  }
  const Vishard7Model& m = rig.cfg.model;
  const WallConfig& w = rig.cfg.walls;
  const double f_eff = 20 - rig.cfg.sensor.dead_band_N;
  const double r_eq = m.r_max - w.margin_m + f_eff / w.stiffness_N_m;  // spring equilibrium
  EXPECT_NEAR(rig.sim.p_NE_N().head<2>().norm(), r_eq, 1e-3);
  EXPECT_LT(r_max_seen, m.r_max);
  EXPECT_TRUE(rig.seen_flags & S::FLAG_WORKSPACE_WALL);
  EXPECT_LE(rig.max_step.maxCoeff(), rig.cfg.rate_limit_margin + 1e-9);
}

TEST(HapticArmController, PushingThroughTheBaseAxisAndIntoTheWristSingularityGivesNoNaNAndNoJump) {
  Rig rig;
  rig.platform.psi = 0;
  rig.StartRunning();
  const Vishard7Model& m = rig.cfg.model;
  rig.f_hand_W = Eigen::Vector3d(-60, 0, 0);  // towards x = y = 0 and beyond
  for (int k = 0; k < 2000; ++k) {
    rig.Step();
    const Eigen::Vector3d ref_N = rig.X_WN().inverse() * rig.ctl.admittance().p_W();
    ASSERT_GE(ref_N.head<2>().norm(), m.r_min - 1e-9);  // the reference stops at the inner radius
    ASSERT_GT(rig.sim.q()[2], m.q_min[2]);  // the arm never reaches its mechanical q3 stop
    ASSERT_TRUE(std::isfinite(rig.out.state.manipulability));
  }
  EXPECT_TRUE(rig.seen_flags & S::FLAG_WORKSPACE_WALL);
  EXPECT_TRUE(rig.seen_flags & S::FLAG_IK_CLAMPED);
  rig.f_hand_W.setZero();
  rig.tau_hand_W = Eigen::Vector3d(0, 0, 1.5);  // yaw: beta towards 90 deg (q6 -> 0)
  rig.seen_flags = 0;
  for (int k = 0; k < 2000; ++k) {
    rig.Step();
    ASSERT_GE(rig.sim.q()[5], m.q_min[5] - 1e-9);
  }
  EXPECT_TRUE(rig.all_finite);
  EXPECT_TRUE(rig.seen_flags & S::FLAG_JOINT_LIMIT);
  const double* fields[] = {rig.out.state.p_WE_W, rig.out.state.quat_WE, rig.out.state.v_WE_W,
                            rig.out.state.w_WE_W, rig.out.state.euler_NE, rig.out.state.p_WE_ref_W};
  for (const double* f : fields) {
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(f[i]));
  }
  // Never faster than the rate limit (margin x joint speed limit) per cycle.
  EXPECT_LE(rig.max_step.maxCoeff(), rig.cfg.rate_limit_margin + 1e-9);
}

TEST(HapticArmController, AFaultClearedUnderAnEstopHoldsUntilAnEnable) {
  Rig rig;
  rig.StartRunning();
  rig.sim.SetFault(1);
  rig.Run(0.01);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::FAULT});
  rig.estop = true;
  rig.Run(0.05);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::ESTOPPED}) << "the e-stop shows over the fault";
  rig.sim.SetFault(0);
  rig.estop_released = true;
  rig.Run(0.05);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::HOLD}) << *rig.out.status;
  EXPECT_FALSE(rig.out.command.enable) << "a release alone moves nothing";
  rig.estop = false;
  rig.estop_released = false;
  rig.Run(0.05);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::RUNNING}) << *rig.out.status;
  EXPECT_TRUE(rig.out.command.enable);
}

TEST(HapticArmController, DeviceFaultAndSensorSaturationHold) {
  Rig rig;
  rig.StartRunning();
  rig.sim.SetFault(1);
  rig.Run(0.01);
  EXPECT_EQ(rig.ctl.mode(), ArmMode::kHolding);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_DEVICE_FAULT);
  EXPECT_EQ(rig.out.heartbeat_state, int8_t{heartbeat_t::FAULT});
  EXPECT_FALSE(rig.out.command.enable);
  rig.sim.SetFault(0);
  rig.Run(0.01);
  EXPECT_EQ(rig.ctl.mode(), ArmMode::kRunning);
  rig.f_hand_W = Eigen::Vector3d(0, 0, -1000);  // beyond the sensor's 800 N range
  rig.Run(0.01);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_SENSOR_SATURATED);
  EXPECT_TRUE(rig.out.state.flags & S::FLAG_HOLDING);
}

TEST(HapticArmController, StateCarriesTheMountingTheOptimumTheGripAndConsistentPoses) {
  Rig rig("right");
  rig.sim.SetGrip(0.7);
  rig.StartRunning();
  rig.Run(0.1);
  const haptic_state_t& s = rig.out.state;
  EXPECT_EQ(s.side, int8_t{S::RIGHT});
  EXPECT_NEAR(s.p_PN_P[0], 0.15, 1e-12);
  EXPECT_NEAR(s.p_PN_P[1], 0.25, 1e-12);
  EXPECT_NEAR(s.p_PN_P[2], 0.95, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.p_PE_P[i], s.p_PN_P[i] + s.p_NE_N[i], 1e-12);
  EXPECT_NEAR(s.r_opt, 0.42, 0.005);
  EXPECT_EQ(s.grip, 0.7);
  EXPECT_NEAR(s.manipulability, Manipulability(rig.cfg.model, s.q3), 1e-12);
  EXPECT_NEAR(std::hypot(s.p_NE_N[0], s.p_NE_N[1]), s.r_opt, 1e-3);  // starts on the circle
  const Eigen::Vector3d p_WE(s.p_WE_W[0], s.p_WE_W[1], s.p_WE_W[2]);
  EXPECT_LT((p_WE - rig.p_WE_true()).norm(), 1e-4);
  const Eigen::Quaterniond qWE = FromWxyz(s.quat_WE);
  EXPECT_NEAR(qWE.norm(), 1.0, 1e-12);
  EXPECT_LT(Eigen::AngleAxisd(qWE.toRotationMatrix().transpose() * rig.R_WE_true()).angle(), 1e-3);
  EXPECT_LT(Eigen::Vector3d(s.v_WE_W[0], s.v_WE_W[1], s.v_WE_W[2]).norm(), 1e-3);
}

}  // namespace
}  // namespace tp
