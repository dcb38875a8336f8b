#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tools/report/metrics.hpp"

namespace tp::report {
namespace {

struct Track {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> p;
};

// Straight line from (0, 0) along +x at `speed` for `length`, sampled at rate_hz, with noise.
Track Line(double length, double speed, double rate_hz, double noise_m, uint32_t seed) {
  Track k;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, noise_m);
  const int samples = static_cast<int>(std::round(length / speed * rate_hz));
  for (int i = 0; i <= samples; ++i) {
    const double t = i / rate_hz;
    k.t.push_back(t);
    k.p.emplace_back(speed * t + (noise_m > 0 ? n(rng) : 0), noise_m > 0 ? n(rng) : 0);
  }
  return k;
}

TEST(FilteredPathLength, MeasuresANoisyStraightLineWithinOneStep) {
  const Track k = Line(2.0, 0.25, 60, 0.001, 3);
  const PathResult r = FilteredPathLength(k.t, k.p, PathFilter{});
  EXPECT_NEAR(r.length_m, 2.0, 0.004);  // the filtered noise adds < 0.2 %
  EXPECT_NEAR(r.t_end - r.t_start, 8.0, 0.1);  // first and last step are within one step of the ends
}

TEST(FilteredPathLength, WithoutSmoothingTrackingNoiseInflatesThePath) {
  // The reason for the filter: summing raw 1 mm-noise samples at 60 Hz overestimates a lot.
  const Track k = Line(2.0, 0.25, 60, 0.001, 3);
  double raw = 0;
  for (size_t i = 1; i < k.p.size(); ++i) raw += (k.p[i] - k.p[i - 1]).norm();
  EXPECT_GT(raw, 2.08);
  EXPECT_LT(FilteredPathLength(k.t, k.p, PathFilter{}).length_m, 2.004);
}

TEST(FilteredPathLength, MeasuresACircleOfKnownCircumference) {
  for (double radius : {0.3, 0.5, 1.0}) {
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0, 0.001);
    const double speed = 0.25, period = 2 * M_PI * radius / speed;
    std::vector<double> t;
    std::vector<Eigen::Vector2d> p;
    for (double s = 0; s <= period; s += 1.0 / 60) {
      t.push_back(s);
      const double a = 2 * M_PI * s / period;
      p.emplace_back(radius * std::cos(a) + n(rng), radius * std::sin(a) + n(rng));
    }
    const double expected = 2 * M_PI * radius;
    EXPECT_NEAR(FilteredPathLength(t, p, PathFilter{}).length_m, expected, 0.003 * expected)
        << "radius " << radius;
  }
}

TEST(FilteredPathLength, StandingStillWithNoiseWalksNowhere) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 0.001);
  std::vector<double> t;
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 600; ++i) {
    t.push_back(i / 60.0);
    p.emplace_back(1.0 + n(rng), -2.0 + n(rng));
  }
  const PathResult r = FilteredPathLength(t, p, PathFilter{});
  EXPECT_LT(r.length_m, 0.005);  // only the sub-step remainder: end-point noise (unsmoothed there)
  EXPECT_TRUE(std::isnan(r.t_start));
}

TEST(CentredMovingAverage, IsExactOnAStraightLineUpToTheEnds) {
  const Track k = Line(1.0, 0.5, 100, 0.0, 0);
  const auto s = CentredMovingAverage(k.t, k.p, 0.2);
  for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR((s[i] - k.p[i]).norm(), 0.0, 1e-12) << i;
}

TEST(WorkspaceBoundary, IsTheDistanceToTheNearestFace) {
  const ArmWorkspace ws{0.2, 0.7, 0.0, 0.6, -0.1};
  EXPECT_NEAR(DistanceToWorkspaceBoundary(ws, {0.42, 0.0, 0.3}), 0.22, 1e-12);   // r_min face
  EXPECT_NEAR(DistanceToWorkspaceBoundary(ws, {0.0, 0.69, 0.3}), 0.01, 1e-12);   // r_max face
  EXPECT_NEAR(DistanceToWorkspaceBoundary(ws, {0.3, 0.3, 0.59}), 0.01, 1e-12);   // z_max face
  EXPECT_NEAR(DistanceToWorkspaceBoundary(ws, {0.5, 0.0, 0.005}), 0.005, 1e-12); // z_min face
  EXPECT_NEAR(DistanceToWorkspaceBoundary(ws, {-0.09, 0.5, 0.3}), 0.01, 1e-12);  // x_min face
  EXPECT_LT(DistanceToWorkspaceBoundary(ws, {0.8, 0.0, 0.3}), 0.0);              // outside
  EXPECT_LT(DistanceToWorkspaceBoundary(ws, {0.1, 0.0, 0.3}), 0.0);
  EXPECT_LT(DistanceToWorkspaceBoundary(ws, {-0.2, 0.4, 0.3}), 0.0);
}

TEST(TimeWeightedStats, GivesTheExactMeanOfARamp) {
  std::vector<double> t, v;
  for (int i = 0; i <= 50; ++i) {
    t.push_back(i * 0.2);
    v.push_back(0.1 + 0.02 * t.back());
  }
  const SignalStats s = TimeWeightedStats(t, v, 0.5);
  EXPECT_NEAR(s.mean, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(s.min, 0.1);
  EXPECT_NEAR(s.max, 0.3, 1e-12);
  EXPECT_NEAR(s.covered_s, 10.0, 1e-9);
}

TEST(TimeWeightedStats, WeightsByTimeNotBySampleCount) {
  // 0.5 for 1 s sampled densely, then 1.0 for 1 s sampled sparsely: mean 0.75 by time.
  std::vector<double> t, v;
  for (int i = 0; i <= 100; ++i) t.push_back(i * 0.01), v.push_back(0.5);
  for (int i = 1; i <= 10; ++i) t.push_back(1.0 + i * 0.1), v.push_back(1.0);
  v[100] = 1.0;  // the step happens at t = 1
  const SignalStats s = TimeWeightedStats(t, v, 0.2);
  EXPECT_NEAR(s.mean, 0.75, 0.01 * 0.25 + 1e-12);
}

TEST(TimeWeightedStats, IgnoresGapsLongerThanTheLimit) {
  const SignalStats s = TimeWeightedStats({0, 1, 2, 10, 11}, {1, 1, 1, 5, 5}, 1.5);
  EXPECT_NEAR(s.mean, (1 * 2 + 5 * 1) / 3.0, 1e-12);
  EXPECT_NEAR(s.covered_s, 3.0, 1e-12);
}

TEST(TimeFraction, HoldsEachSampleUntilTheNext) {
  std::vector<double> t;
  std::vector<bool> on;
  for (int i = 0; i <= 1000; ++i) {
    t.push_back(i * 0.01);
    on.push_back(t.back() >= 2.0 && t.back() < 4.5);
  }
  EXPECT_NEAR(TimeFraction(t, on, 0.1), 0.25, 1e-9);
  EXPECT_TRUE(std::isnan(TimeFraction({}, {}, 0.1)));
}

TEST(EitherTimeFraction, IsTheUnionOfBothSignals) {
  std::vector<double> ta, tb;
  std::vector<bool> a, b;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 0.01;
    ta.push_back(t);
    a.push_back(t >= 2.0 && t < 4.5);
  }
  for (int i = 0; i <= 400; ++i) {  // other rate and phase
    const double t = 0.003 + i * 0.025;
    tb.push_back(t);
    b.push_back(t >= 4.0 && t < 6.0);
  }
  EXPECT_NEAR(EitherTimeFraction(ta, a, tb, b, 0.1), 0.4, 0.005);
  EXPECT_NEAR(EitherTimeFraction(ta, a, {}, {}, 0.1), 0.25, 1e-9);
}

TEST(HandleAt, InterpolatesAndRefusesAcrossGaps) {
  std::vector<HandleSample> h(3);
  h[0].t = 0.0, h[0].p_WE_W = {0, 0, 0};
  h[1].t = 1.0, h[1].p_WE_W = {1, 2, 3};
  h[2].t = 5.0, h[2].p_WE_W = {5, 5, 5};
  EXPECT_TRUE(HandleAt(h, 0.25, 2.0)->isApprox(Eigen::Vector3d(0.25, 0.5, 0.75)));
  EXPECT_TRUE(HandleAt(h, 1.0, 2.0)->isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(HandleAt(h, 3.0, 2.0));   // the samples around are 4 s apart
  EXPECT_FALSE(HandleAt(h, -0.1, 2.0));  // before the first sample
  EXPECT_FALSE(HandleAt(h, 5.1, 2.0));
}

TEST(HandError, IsTheRmsDistanceAtTheRemoteSampleTimes) {
  std::vector<HandleSample> h;
  for (int i = 0; i <= 100; ++i) {
    HandleSample s;
    s.t = i * 0.01;
    s.p_WE_W = {0.2 * s.t, 0, 1};
    h.push_back(s);
  }
  std::vector<RemoteSample> r;
  for (int i = 0; i < 40; ++i) {
    RemoteSample s;
    s.t = 0.005 + i * 0.02;
    s.p_WH[kLeft] = Eigen::Vector3d(0.2 * s.t, 0, 1) + Eigen::Vector3d(0, (i % 2) ? 0.03 : 0.04, 0);
    s.p_WH[kRight] = Eigen::Vector3d::Zero();
    r.push_back(s);
  }
  const ErrorStats e = HandError(r, h, {}, kLeft, 0.05);  // no arm commands in the log: every sample
  EXPECT_EQ(e.samples, 40u);
  EXPECT_NEAR(e.rms_m, std::sqrt((0.03 * 0.03 + 0.04 * 0.04) / 2), 1e-9);
  EXPECT_NEAR(e.max_m, 0.04, 1e-9);
}

// The remote arm waits where the robot started until its first enabled command; only from then
// on does it follow, and only from then on does the error count.
TEST(HandError, CountsFromTheArmsFirstEnabledCommand) {
  std::vector<HandleSample> h(101);
  for (int i = 0; i <= 100; ++i) {
    h[i].t = 0.01 * i;
    h[i].p_WE_W = Eigen::Vector3d(0, 0, 1);
  }
  std::vector<RemoteSample> r(10);
  for (int i = 0; i < 10; ++i) {
    r[i].t = 0.05 + 0.1 * i;
    r[i].p_WH[kLeft] = Eigen::Vector3d(0, i < 4 ? 0.03 : 0.001, 1);  // on the handle from 0.4 s
  }
  const std::vector<ArmCommandSample> command{{0.2, {}, 0.0, false}, {0.4, {}, 0.0, true}};
  const ErrorStats e = HandError(r, h, command, kLeft, 0.05);
  EXPECT_EQ(e.samples, 6u);
  EXPECT_NEAR(e.max_m, 0.001, 1e-12);
  EXPECT_EQ(HandError(r, h, {{0.2, {}, 0.0, false}}, kLeft, 0.05).samples, 0u) << "never enabled";
}

// A remote sample holding only the box.
RemoteSample Box(double t, double x, double y, double z, bool grasp) {
  RemoteSample s;
  s.t = t;
  s.p_WH = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  s.grasp = {grasp, grasp};
  s.objects.push_back(ObjectPose{"box", Eigen::Vector3d(x, y, z), 0.0});
  return s;
}

TEST(EvaluateBox, ABoxThatFallsWhenReleasedIsDropped) {
  std::vector<RemoteSample> r;
  for (int i = 0; i <= 500; ++i) {
    const double t = i * 0.02;
    double z = std::min(0.8, 0.1 + 0.7 * std::max(0.0, t - 1.0));
    if (t >= 7) z = std::max(0.1, 0.8 - 0.5 * 9.81 * (t - 7) * (t - 7));
    r.push_back(Box(t, 0, 1, z, t >= 0.9 && t < 7));
  }
  const BoxResult b = EvaluateBox(r, BoxConfig{}, std::nullopt);
  EXPECT_TRUE(b.found);
  EXPECT_TRUE(b.lifted);
  EXPECT_TRUE(b.dropped);
  EXPECT_EQ(b.drops, 1);
  // It counts from when its fall passed fall_speed_mps (samples every 20 ms, speeds over 20 ms).
  EXPECT_NEAR(b.first_drop_time_s, 7 + BoxConfig{}.fall_speed_mps / 9.81, 0.03);
}

TEST(EvaluateBox, ABoxSetDownAtTheGoalWhileHeldIsNotDropped) {
  std::vector<RemoteSample> r;
  for (int i = 0; i <= 500; ++i) {
    const double t = i * 0.02;
    const double z = t < 1 ? 0.1 : t < 2 ? 0.1 + 0.7 * (t - 1) : t < 8 ? 0.8 : std::max(0.1, 0.8 - 0.7 * (t - 8));
    const double x = std::clamp(0.4 * (t - 2), 0.0, 2.0);
    r.push_back(Box(t, x, 0, z, t >= 0.9 && t < 9.5));
  }
  const BoxResult b = EvaluateBox(r, BoxConfig{}, Eigen::Vector2d(2.0, 0.0));
  EXPECT_TRUE(b.lifted);
  EXPECT_FALSE(b.dropped) << b.reason;
  EXPECT_NEAR(b.final_goal_distance_m, 0.0, 1e-9);
}

TEST(EvaluateBox, ABoxSetDownAwayFromTheGoalCountsAsDropped) {
  std::vector<RemoteSample> r;
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.02;
    const double z = t < 1 ? 0.1 : t < 2 ? 0.1 + 0.7 * (t - 1) : t < 4 ? 0.8 : std::max(0.1, 0.8 - 0.7 * (t - 4));
    r.push_back(Box(t, 0, 0, z, true));
  }
  const BoxResult held_down = EvaluateBox(r, BoxConfig{}, Eigen::Vector2d(2.0, 0.0));
  EXPECT_TRUE(held_down.dropped);
  EXPECT_EQ(held_down.drops, 0);  // no fall, but it ended on the floor 2 m from the goal
  EXPECT_EQ(held_down.reason, "ended on the floor away from the goal");
  // Without a goal, a careful set-down is no drop.
  EXPECT_FALSE(EvaluateBox(r, BoxConfig{}, std::nullopt).dropped);
}

// A box that slips out at the goal and falls to the floor, one hand flagged as grasping during the
// fall (a re-grasp for a step, as the simulation does when a slipping hand still touches it): a
// drop. (The CI run of 2026-12-17 reported this one as carried.)
TEST(EvaluateBox, ABoxFallingAtTheGoalIsDroppedWhateverTheGraspFlags) {
  std::vector<RemoteSample> r;
  for (int i = 0; i <= 500; ++i) {
    const double t = i * 0.005;
    double z = t < 0.5 ? 0.9 : std::min(0.985, 0.9 + 0.2 * (t - 0.5));
    if (t >= 1.5) z = std::max(0.15, 0.985 - 0.5 * 9.81 * (t - 1.5) * (t - 1.5));
    r.push_back(Box(t, 2.0, 0, z, t >= 0.4 && t < 1.5));
    if (t >= 1.55 && t < 1.6) r.back().grasp = {true, false};
  }
  const BoxResult b = EvaluateBox(r, BoxConfig{}, Eigen::Vector2d(2.0, 0.0));
  EXPECT_TRUE(b.lifted);
  EXPECT_TRUE(b.dropped);
  EXPECT_EQ(b.drops, 1);
  EXPECT_EQ(b.reason, "fell (came down faster than a set-down)");
  EXPECT_NEAR(b.first_drop_time_s, 1.5 + 0.9 / 9.81, 0.01);  // when it passed 0.9 m/s
}

TEST(EvaluateBox, ABoxNeverLiftedIsNeitherCarriedNorDropped) {
  std::vector<RemoteSample> r;
  for (int i = 0; i <= 100; ++i) r.push_back(Box(i * 0.1, 0, 0, 0.1 + 0.001 * (i % 3), false));
  const BoxResult b = EvaluateBox(r, BoxConfig{}, Eigen::Vector2d(2.0, 0.0));
  EXPECT_TRUE(b.found);
  EXPECT_FALSE(b.lifted);
  EXPECT_FALSE(b.dropped);
  EXPECT_FALSE(EvaluateBox(r, BoxConfig{"crate"}, std::nullopt).found);
}

}  // namespace
}  // namespace tp::report
