#include "tools/report/fidelity.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tp::report {
namespace {

// The hand of the left arm in W' from the arm's analytic forward kinematics
// (arm_kinematics.hpp: p_AH = (l2 cos q2 + l3 cos(q2 + q3), l2 sin q2 + l3 sin(q2 + q3), q1) with
// q3 = 0; A's axes parallel to B's) on a base at (x, y) facing +x.
Eigen::Vector3d LeftHand(const remote::RemoteRobotModel& m, double x, double y, double q1, double q2) {
  const auto& k = m.kinematics(remote::Side::kLeft);
  const Eigen::Vector3d p_BA = m.X_BA(remote::Side::kLeft).translation();
  return Eigen::Vector3d(x, y, 0) + p_BA +
         Eigen::Vector3d((k.l2 + k.l3) * std::cos(q2), (k.l2 + k.l3) * std::sin(q2), q1);
}

JointVector Joints(double q1, double q2) {
  JointVector q = JointVector::Zero();
  q[0] = q1;
  q[1] = q2;
  return q;
}

TEST(HandErrorBreakdown, SplitsTheErrorIntoDelayCommandAndTracking) {
  const RemoteGeometry g;  // the default robot, W' = W
  const double v = 0.3;    // the handle moves along +x at 0.3 m/s
  const double q1_cmd = 0.05, q1_meas = 0.04, q2 = 0.2;
  // The command at t = 0.995 s was computed from the handle sample of 0.99 s, which it reaches
  // exactly; the robot's sample at 1.02 s shows the arm 1 cm low.
  const Eigen::Vector3d at_src = LeftHand(g.robot, 0, 0, q1_cmd, q2);
  std::vector<HandleSample> handle;
  for (int k = 0; k <= 100; ++k) {
    HandleSample h;
    h.t = 0.5 + 0.01 * k;
    h.p_WE_W = at_src + Eigen::Vector3d(v * (h.t - 0.99), 0, 0);
    handle.push_back(h);
  }
  const std::vector<ArmCommandSample> command{{0.995, Joints(q1_cmd, q2), 1.0, true}};
  RemoteSample r;
  r.t = 1.02;
  r.p_WH[kLeft] = LeftHand(g.robot, 0, 0, q1_meas, q2);
  r.q[kLeft] = Joints(q1_meas, q2);
  const std::vector<PlatformSample> platform{{1.01, 0.0, 0.0, 0.0}};

  const HandErrorBreakdown b = BreakDownHandError({r}, handle, command, platform, g, kLeft, 0.1);
  ASSERT_EQ(b.total.samples, 1u);
  EXPECT_NEAR(b.delay.rms_m, v * 0.03, 1e-9);   // the handle moved for 30 ms since its sample
  EXPECT_NEAR(b.command.rms_m, 0.0, 1e-9);      // the command put the hand on that sample
  EXPECT_NEAR(b.tracking.rms_m, 0.01, 1e-9);    // 1 cm low on the linear axis
  EXPECT_NEAR(b.total.rms_m, std::hypot(v * 0.03, 0.01), 1e-9);  // the parts at right angles
  EXPECT_NEAR(b.delay_mean_s, 0.03, 1e-9);
  EXPECT_NEAR(b.base_lag.rms_m, 0.0, 1e-9);     // the base is where the platform is

  // A command of the other arm's time only (none at or before the sample): nothing to split.
  const std::vector<ArmCommandSample> late{{1.05, Joints(q1_cmd, q2), 1.0, true}};
  EXPECT_EQ(BreakDownHandError({r}, handle, late, platform, g, kLeft, 0.1).total.samples, 0u);
  // An arm never enabled never followed: nothing counts.
  const std::vector<ArmCommandSample> held{{0.995, Joints(q1_cmd, q2), 1.0, false}};
  EXPECT_EQ(BreakDownHandError({r}, handle, held, platform, g, kLeft, 0.1).total.samples, 0u);
}

TEST(HandErrorBreakdown, BaseLagIsTheHandlesPlaceOnTheLaggingBase) {
  const RemoteGeometry g;
  // The platform at the origin facing +x, the remote base turned by 30 degrees about its origin:
  // a handle 0.8 m ahead of P is displaced by the chord 2 r sin(theta / 2).
  const double theta = M_PI / 6, r_m = 0.8;
  std::vector<HandleSample> handle(2);
  handle[0].t = 0.9;
  handle[1].t = 1.1;
  handle[0].p_WE_W = handle[1].p_WE_W = Eigen::Vector3d(r_m, 0, 1.0);
  RemoteSample r;
  r.t = 1.0;
  r.base_psi = theta;
  r.p_WH[kLeft] = handle[0].p_WE_W;
  const std::vector<ArmCommandSample> command{{0.95, Joints(0, 0), 1.0, true}};
  const std::vector<PlatformSample> platform{{0.99, 0.0, 0.0, 0.0}};
  const HandErrorBreakdown b = BreakDownHandError({r}, handle, command, platform, g, kLeft, 0.5);
  EXPECT_NEAR(b.base_lag.rms_m, 2 * r_m * std::sin(theta / 2), 1e-9);
  EXPECT_NEAR(b.total.rms_m, 0.0, 1e-12);
}

TEST(RealTimeFactor, FindsTheSlowSecond) {
  // Samples every 10 ms for 3 s: real time, then half speed from 1 to 2 s, then real time.
  std::vector<RemoteSample> samples;
  double sim = 0;
  for (int k = 0; k <= 300; ++k) {
    RemoteSample r;
    r.t = 0.01 * k;
    if (k > 0) sim += (k > 100 && k <= 200) ? 0.005 : 0.01;
    r.sim_time_s = sim;
    samples.push_back(r);
  }
  const RealTimeFactor f = ComputeRealTimeFactor(samples, 1.0, 0.2);
  ASSERT_EQ(f.windows, 3);
  EXPECT_NEAR(f.worst, 0.5, 1e-9);
  EXPECT_NEAR(f.worst_at_s, 1.0, 1e-9);
  EXPECT_NEAR(f.median, 1.0, 1e-9);
  EXPECT_EQ(f.windows_below_0_95, 1);
  EXPECT_NEAR(f.lag_max_s, 0.5, 1e-9);  // half a second behind, never caught up
  EXPECT_NEAR(f.lost_s, 0.5, 1e-9);
  EXPECT_NEAR(f.worst_without_pauses, f.worst, 1e-12);  // no pauses given: every window counts
}

// A simulation published every 1 ms of wall time for 3 s that stops for stall_s at 1.97 s, then
// catches up two steps per millisecond (or gives the missed steps up), as FixedStepClock does.
std::vector<RemoteSample> StalledSimulation(double stall_s, bool catch_up) {
  std::vector<RemoteSample> v;
  const double dt = 0.001, stall_at = 1.97;
  double sim = 0, given_up = 0;
  for (double t = 0; t <= 3.0 + 1e-9; t += dt) {
    if (t > stall_at && t < stall_at + stall_s) continue;  // stopped: nothing published
    double owed = t - given_up - sim;
    if (!catch_up && owed > 2 * dt) {
      given_up += owed - dt;
      owed = dt;
    }
    sim += std::min(owed, 2 * dt);
    RemoteSample r;
    r.t = t;
    r.sim_time_s = sim;
    v.push_back(r);
  }
  return v;
}

// Another 1 kHz stream of the loop, silent from `from` to `to`.
std::vector<double> StreamSilentBetween(double from, double to) {
  std::vector<double> t;
  for (double x = 0.0005; x <= 3.0; x += 0.001)
    if (x < from || x > to) t.push_back(x);
  return t;
}

TEST(RealTimeFactor, TellsAStoppedMachineFromASlowSimulation) {
  const double stall = 0.030;
  const std::vector<RemoteSample> sim = StalledSimulation(stall, true);
  // The whole machine stopped: the other stream is silent over the same 30 ms.
  const std::vector<MachinePause> pauses =
      FindMachinePauses(sim, {StreamSilentBetween(1.9705, 2.0)}, 0.01, 0.2);
  ASSERT_EQ(pauses.size(), 1u);
  EXPECT_NEAR(pauses[0].end_s - pauses[0].begin_s, stall, 0.002);
  const RealTimeFactor f = ComputeRealTimeFactor(sim, 1.0, 0.2, pauses);
  // The window ending at 2.0 s, 30 ms behind: short by the pause; the simulation caught it up.
  EXPECT_NEAR(f.worst, 1.0 - stall, 0.003);
  EXPECT_EQ(f.windows_with_pauses, 1);
  EXPECT_NEAR(f.worst_without_pauses, 1.0, 1e-6);  // the next second ran ahead, catching up
  EXPECT_NEAR(f.lag_max_s, stall, 0.002);
  EXPECT_NEAR(f.lost_s, 0.0, 1e-6);
  EXPECT_EQ(f.machine_pauses, 1);
  EXPECT_NEAR(f.machine_pause_longest_s, f.machine_pause_total_s, 1e-12);

  // The simulation alone stopped (the other stream went on): no pause, the short second stays.
  const std::vector<MachinePause> none = FindMachinePauses(sim, {StreamSilentBetween(9, 9)}, 0.01, 0.2);
  EXPECT_TRUE(none.empty());
  EXPECT_NEAR(ComputeRealTimeFactor(sim, 1.0, 0.2, none).worst_without_pauses, 1.0 - stall, 0.003);
  // Without another stream nothing is a pause.
  EXPECT_TRUE(FindMachinePauses(sim, {}, 0.01, 0.2).empty());
  EXPECT_TRUE(FindMachinePauses(sim, {{}}, 0.01, 0.2).empty());
}

TEST(RealTimeFactor, CountsTheTimeGivenUp) {
  const RealTimeFactor f = ComputeRealTimeFactor(StalledSimulation(0.050, false), 1.0, 0.2);
  EXPECT_NEAR(f.lost_s, 0.050, 0.002);
  EXPECT_NEAR(f.lag_max_s, 0.050, 0.002);
}

TEST(Grasp, CountsSlipsNotReleasesAndMeasuresTheSqueeze) {
  // The hands 0.4 m apart along y (left at +y); each pushes 80 N towards the other.
  std::vector<RemoteSample> v;
  for (int k = 0; k < 6; ++k) {
    RemoteSample r;
    r.t = 0.1 * k;
    r.p_WH[kLeft] = Eigen::Vector3d(0.5, 0.2, 1.0);
    r.p_WH[kRight] = Eigen::Vector3d(0.5, -0.2, 1.0);
    r.f_W[kLeft] = Eigen::Vector3d(0, -80, -10);   // towards the right hand, and carrying
    r.f_W[kRight] = Eigen::Vector3d(0, 80, -10);
    r.grasp = {k < 3, k < 5};  // left lets go at 0.3 s, right at 0.5 s
    v.push_back(r);
  }
  std::array<std::vector<ArmCommandSample>, 2> cmd;
  cmd[kLeft] = {{0.0, JointVector::Zero(), 1.0, true}};                        // still closed: a slip
  cmd[kRight] = {{0.0, JointVector::Zero(), 1.0, true}, {0.45, JointVector::Zero(), 0.0, true}};  // opened
  const GraspFigures g = EvaluateGrasp(v, cmd, 1.0);
  EXPECT_EQ(g.slips[kLeft], 1);
  EXPECT_NEAR(g.first_slip_s[kLeft], 0.3, 1e-9);
  EXPECT_EQ(g.slips[kRight], 0);
  EXPECT_NEAR(g.squeeze_max_n, 80.0, 1e-9);
  EXPECT_NEAR(g.squeeze_median_n, 80.0, 1e-9);
  EXPECT_NEAR(g.both_grasp_s, 0.2, 1e-9);  // samples 1 and 2 close intervals with both held
}

TEST(Waiting, FindsThePlatformStopWhileTheOperatorWalksAndTheWalksExcess) {
  std::vector<TorsoSample> torso;
  std::vector<PlatformSample> platform;
  std::vector<TruthSample> truth;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    torso.push_back({t, Eigen::Vector3d(0.3 * t, 0, 1.0), 0.0});
    // The platform stands still from 2.0 to 2.5 s (counted) and 5.0 to 5.1 s (too short).
    const bool still = (t >= 2.0 - 1e-9 && t < 2.5 - 1e-9) || (t >= 5.0 - 1e-9 && t < 5.1 - 1e-9);
    PlatformSample p{t, 0.3 * t, 0.0, 0.0, still ? 0.0 : 0.3, 0.0};
    if (still) p.flags = platform_state_t::FLAG_STEERING_WAIT;
    platform.push_back(p);
    const int phase = t < 0.5 ? master_sim_truth_t::SETTLING : t <= 9.5 ? master_sim_truth_t::WALKING
                                                                          : master_sim_truth_t::DONE;
    truth.push_back({t, phase, 8.0, t >= 3.0 && t < 4.0});
  }
  const WaitFigures w = EvaluateWaiting(torso, platform, truth, 0.2);
  EXPECT_NEAR(w.longest_platform_stop_s, 0.5, 1e-6);
  EXPECT_NEAR(w.longest_platform_stop_at_s, 2.0, 1e-6);
  EXPECT_EQ(w.platform_stops_over_0_2_s, 1);
  EXPECT_NEAR(w.steering_wait_s, 0.6, 1e-6);
  EXPECT_NEAR(w.walk_duration_s, 9.0, 1e-6);
  EXPECT_NEAR(w.walk_own_time_s, 8.0, 1e-12);
  EXPECT_NEAR(w.walk_excess_fraction, 9.0 / 8.0 - 1.0, 1e-6);
  EXPECT_NEAR(w.operator_waiting_s, 1.0, 1e-6);
}

TEST(Waiting, APlatformStandingWhileTheOperatorStandsIsNoStop) {
  std::vector<TorsoSample> torso;
  std::vector<PlatformSample> platform;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    torso.push_back({t, Eigen::Vector3d(1.0, 0, 1.0), 0.0});
    platform.push_back({t, 0.0, 0.0, 0.0});
  }
  const WaitFigures w = EvaluateWaiting(torso, platform, {}, 0.2);
  EXPECT_EQ(w.longest_platform_stop_s, 0.0);
  EXPECT_EQ(w.platform_stops_over_0_2_s, 0);
  EXPECT_TRUE(std::isnan(w.walk_excess_fraction));  // no operator model's record
}

}  // namespace
}  // namespace tp::report
