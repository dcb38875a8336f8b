#include "master/master_sim/walk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

std::string ScenarioFile(const std::string& name) {
  return std::string(std::getenv("TP_ROOT")) + "/config/scenarios/" + name + ".yaml";
}

struct Walked {
  double distance = 0, time = 0;
};

// Walks the plan at full speed (never waiting) and measures like the paper: path length and time.
Walked Walk(const WalkPlan& plan) {
  Walker w(plan);
  Walked r;
  while (!w.done() && r.time < 1000) {
    w.Step(0.001, 1.0);
    r.time += 0.001;
  }
  r.distance = w.distance();
  return r;
}

TEST(WalkPresets, PaperPathGivesThePapersDistancesAndTimes) {
  // Sec. 5.2: unexperienced 21.2 m in 74 s, experienced 16.0 m in 81 s.
  const Scenario sc = LoadScenarioFile(ScenarioFile("paper_path"));
  const Walked u = Walk(WalkPlan(sc, WalkStylePreset("unexperienced"), 1));
  const Walked e = Walk(WalkPlan(sc, WalkStylePreset("experienced"), 1));
  const Walked n = Walk(WalkPlan(sc, WalkStylePreset("nominal"), 1));
  std::cout << "[ measured ] unexperienced " << u.distance << " m in " << u.time << " s, experienced "
            << e.distance << " m in " << e.time << " s, nominal " << n.distance << " m in " << n.time
            << " s\n";
  EXPECT_NEAR(WalkPlan(sc, WalkStylePreset("unexperienced"), 1).OwnTime(), u.time, 1e-6);
  EXPECT_NEAR(u.distance, 21.2, 0.05 * 21.2);
  EXPECT_NEAR(u.time, 74.0, 0.05 * 74.0);
  EXPECT_NEAR(e.distance, 16.0, 0.05 * 16.0);
  EXPECT_NEAR(e.time, 81.0, 0.05 * 81.0);
  // Average speeds in the paper's band 0.2 - 0.29 m/s (within the tolerances above).
  EXPECT_GT(e.distance / e.time, 0.19);
  EXPECT_LT(u.distance / u.time, 0.30);
  EXPECT_LT(e.distance / e.time, u.distance / u.time);  // experienced: slower and more precise
  // Other seeds change the deviations, not the character.
  for (uint32_t seed : {2u, 3u}) {
    const Walked u2 = Walk(WalkPlan(sc, WalkStylePreset("unexperienced"), seed));
    EXPECT_NEAR(u2.distance, 21.2, 0.08 * 21.2);
  }
}

TEST(WalkPresets, ExperiencedWalksTheSmallerCircleAndDeviatesLess) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("paper_path"));
  const Eigen::Vector2d E = sc.points.at("E");
  const WalkPlan nominal(sc, WalkStylePreset("nominal"), 1);
  auto max_radius_about_E = [&](const WalkPlan& plan) {
    double r = 0;
    for (const WalkPoint& p : plan.points())
      if (p.face) r = std::max(r, (p.p - E).norm());
    return r;
  };
  const WalkPlan u(sc, WalkStylePreset("unexperienced"), 1);
  const WalkPlan e(sc, WalkStylePreset("experienced"), 1);
  EXPECT_LT(max_radius_about_E(e), max_radius_about_E(u));
  EXPECT_LT(max_radius_about_E(e), max_radius_about_E(nominal) + 0.06);
  // Deviation from the nominal path: distance of each walked point to the nominal polyline.
  auto max_deviation = [&](const WalkPlan& plan) {
    double worst = 0;
    for (const WalkPoint& p : plan.points()) {
      if (p.face) continue;  // the circle is scaled on purpose
      double best = 1e9;
      for (const WalkPoint& q : nominal.points()) best = std::min(best, (p.p - q.p).norm());
      worst = std::max(worst, best);
    }
    return worst;
  };
  EXPECT_LT(max_deviation(e), 0.1);
  EXPECT_GT(max_deviation(u), 0.15);
}

TEST(WalkPlan, NominalStyleFollowsThePath) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("short_straight"));
  const WalkPlan plan(sc, WalkStylePreset("nominal"), 1);
  EXPECT_NEAR(plan.length(), 1.2, 1e-6);
  const Eigen::Vector2d ahead(std::cos(sc.start_heading), std::sin(sc.start_heading));
  EXPECT_LT((plan.points().back().p - (sc.start + 1.2 * ahead)).norm(), 1e-9);
  const Walked w = Walk(plan);
  EXPECT_NEAR(w.distance, 1.2, 1e-6);
  // Accelerate to 0.3 m/s at 0.4 m/s^2 and back: 1.2 / 0.3 + 0.3 / 0.4 = 4.75 s.
  EXPECT_NEAR(w.time, 4.75, 0.1);
}

TEST(WalkPlan, SpeedProfileRespectsSpeedCurvatureAndAcceleration) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("paper_path"));
  for (const char* name : {"nominal", "unexperienced", "experienced"}) {
    SCOPED_TRACE(name);
    const WalkStyle st = WalkStylePreset(name);
    const WalkPlan plan(sc, st, 1);
    const auto& p = plan.points();
    for (size_t i = 1; i + 1 < p.size(); ++i) {
      ASSERT_LE(p[i].v_max, st.speed_mps + 1e-12);
      const double ds = p[i + 1].s - p[i - 1].s;
      if (ds < 1e-6) continue;
      const double curvature = std::abs(WrapAngle(p[i + 1].heading - p[i - 1].heading)) / ds;
      ASSERT_LE(p[i].v_max * p[i].v_max * curvature, st.lateral_accel_max * 1.0001 + 1e-9);
      const double dv2 = p[i + 1].v_max * p[i + 1].v_max - p[i].v_max * p[i].v_max;
      ASSERT_LE(std::abs(dv2), 2 * st.accel_max * (p[i + 1].s - p[i].s) * 1.0001 + 1e-12);
    }
    EXPECT_EQ(p.front().v_max, 0.0);
    EXPECT_EQ(p.back().v_max, 0.0);
  }
}

TEST(Walker, TurnsTheTorsoTowardsTheFacePointAndWalksSideways) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("short_turn"));
  const WalkPlan plan(sc, WalkStylePreset("nominal"), 1);
  Walker w(plan);
  int sideways = 0, checked = 0;
  while (!w.done()) {
    w.Step(0.001, 1.0);
    const WalkPlan::State st = plan.At(w.s());
    if (!st.face || w.v().norm() < 0.05) continue;
    const Eigen::Vector2d to = st.face_point - w.p();
    const double yaw_to_point = std::atan2(to.y(), to.x());
    if (std::abs(WrapAngle(yaw_to_point - w.yaw())) > 0.1) continue;  // still turning
    ++checked;
    const double walk_dir = std::atan2(w.v().y(), w.v().x());
    if (std::abs(std::abs(WrapAngle(walk_dir - w.yaw())) - M_PI / 2) < 0.1) ++sideways;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(sideways, 0.95 * checked);
}

// Where the circle facing E begins, the torso has to turn round by about 170 deg (it faced south
// along the zig-zag): the averaged facing turns through it over facing_window_m, at most the turn
// over one window (up to a turn and a half: the arc before it too) per window length, never in a
// jump. (Averaging unit vectors jumped there: the
// mean of opposite directions passes through zero.)
TEST(WalkPlan, TheTorsoTurnsRoundOverTheFacingWindowWithoutAJump) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("paper_path"));
  for (const char* preset : {"unexperienced", "experienced"}) {
    const WalkStyle st = WalkStylePreset(preset);
    const WalkPlan plan(sc, st, 1);
    const double ds = 0.005;
    double prev = plan.At(0).facing, worst = 0, worst_s = 0;
    for (double s = ds; s < plan.length(); s += ds) {
      const double f = plan.At(s).facing;
      const double rate = std::abs(WrapAngle(f - prev)) / ds;
      if (rate > worst) {
        worst = rate;
        worst_s = s;
      }
      prev = f;
    }
    std::printf("[ measured ] %s: fastest torso turn %.2f rad/m at s = %.2f m (window %.1f m)\n", preset,
                worst, worst_s, st.facing_window_m);
    EXPECT_LT(worst, 2 * M_PI / st.facing_window_m) << preset;  // a jump: ~pi / ds
  }
}

TEST(Walker, TorsoTurnRateIsLimited) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("paper_path"));
  const WalkStyle st = WalkStylePreset("unexperienced");
  const WalkPlan plan(sc, st, 1);
  Walker w(plan);
  double prev = w.yaw();
  while (!w.done()) {
    w.Step(0.001, 1.0);
    ASSERT_LE(std::abs(WrapAngle(w.yaw() - prev)), st.turn_rate_max_radps * 0.001 + 1e-12);
    prev = w.yaw();
  }
}

// The unexperienced operator weaves off the first straight (2.6 m north from S) and side-steps
// through the zig-zag, but the torso keeps facing along the path: its heading stays near north on
// the straight while the walking direction swings by tens of degrees, and through the zig-zag
// (legs at +-45 deg to the main direction) it stays well inside the legs' directions.
TEST(Walker, TorsoFacesAlongThePathNotAlongEachDeviation) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("paper_path"));
  const WalkPlan plan(sc, WalkStylePreset("unexperienced"), 1);
  Walker w(plan);
  double walk_dev_max = 0, torso_dev_max = 0;
  while (!w.done() && w.s() < 2.2) {
    w.Step(0.001, 1.0);
    const WalkPlan::State st = plan.At(w.s());
    if (w.s() < 1.2) continue;  // past the ramp-in of the deviations
    walk_dev_max = std::max(walk_dev_max, std::abs(WrapAngle(st.heading - M_PI / 2)));
    torso_dev_max = std::max(torso_dev_max, std::abs(WrapAngle(w.yaw() - M_PI / 2)));
  }
  EXPECT_GT(walk_dev_max, 20.0 * M_PI / 180);   // the deviations are there ...
  EXPECT_LT(torso_dev_max, 6.0 * M_PI / 180);   // ... the body does not turn with them
  // The zig-zag: the walking direction alternates by 90 deg; the torso swings far less.
  const WalkPlan nominal(sc, WalkStylePreset("nominal"), 1);
  Walker z(nominal);
  double lo = 1e9, hi = -1e9, walk_lo = 1e9, walk_hi = -1e9;
  const double zig_start = 2.6 + 0.9 * M_PI / 2 + 0.6 + 0.45 * M_PI / 2;  // segments before it
  while (!z.done() && z.s() < zig_start + 2.5) {
    z.Step(0.001, 1.0);
    if (z.s() < zig_start + 0.5) continue;
    const WalkPlan::State st = nominal.At(z.s());
    lo = std::min(lo, z.yaw());
    hi = std::max(hi, z.yaw());
    walk_lo = std::min(walk_lo, st.heading);
    walk_hi = std::max(walk_hi, st.heading);
  }
  EXPECT_GT(walk_hi - walk_lo, 80.0 * M_PI / 180);
  EXPECT_LT(hi - lo, 40.0 * M_PI / 180);
}

TEST(Walker, WaitsWhenToldAndStandsWhenFrozen) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("short_straight"));
  const WalkPlan plan(sc, WalkStylePreset("nominal"), 1);
  Walker w(plan);
  for (int i = 0; i < 1000; ++i) w.Step(0.001, 1.0);
  const double s = w.s();
  EXPECT_GT(s, 0.1);
  for (int i = 0; i < 3000; ++i) w.Step(0.001, 0.0);  // slows down at accel_max, then waits
  const double s_wait = w.s();
  EXPECT_LT(s_wait - s, 0.3 * 0.3 / (2 * 0.4) + 0.01);  // braking distance from 0.3 m/s
  for (int i = 0; i < 1000; ++i) w.Step(0.001, 0.0);
  EXPECT_DOUBLE_EQ(w.s(), s_wait);
  for (int i = 0; i < 1000; ++i) w.Step(0.001, 1.0, /*frozen=*/true);
  EXPECT_DOUBLE_EQ(w.s(), s_wait);
  EXPECT_FALSE(w.done());
}

TEST(Walker, StandsForThePausesOfTheScenario) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("stand_still"));
  const WalkPlan plan(sc, WalkStylePreset("nominal"), 1);
  Walker w(plan);
  double t = 0;
  while (!w.done() && t < 100) {
    w.Step(0.001, 1.0);
    t += 0.001;
    ASSERT_TRUE(w.p().isApprox(sc.start));
  }
  EXPECT_NEAR(t, 5.0, 0.01);
}

TEST(WalkPlan, SameSeedSamePathOtherSeedOtherDeviations) {
  const Scenario sc = LoadScenarioFile(ScenarioFile("paper_path"));
  const WalkPlan a(sc, WalkStylePreset("unexperienced"), 5);
  const WalkPlan b(sc, WalkStylePreset("unexperienced"), 5);
  const WalkPlan c(sc, WalkStylePreset("unexperienced"), 6);
  ASSERT_EQ(a.points().size(), b.points().size());
  double diff_ab = 0, diff_ac = 0;
  for (size_t i = 0; i < a.points().size(); ++i) {
    diff_ab = std::max(diff_ab, (a.points()[i].p - b.points()[i].p).norm());
    diff_ac = std::max(diff_ac, (a.points()[i].p - c.points()[i].p).norm());
  }
  EXPECT_EQ(diff_ab, 0.0);
  EXPECT_GT(diff_ac, 0.05);
  // S and E stay where the scenario puts them.
  EXPECT_TRUE(c.points().front().p.isApprox(sc.start, 1e-9));
  EXPECT_TRUE(c.points().back().p.isApprox(sc.points.at("E"), 1e-6));
}

TEST(WalkStyle, OverridesAndRejectsUnknownPresets) {
  const ConfigNode n = ConfigNode::LoadString("speed_mps: 0.5\ncircle_radius_scale: 0.8");
  const WalkStyle s = LoadWalkStyle(n, WalkStylePreset("experienced"));
  EXPECT_DOUBLE_EQ(s.speed_mps, 0.5);
  EXPECT_DOUBLE_EQ(s.circle_radius_scale, 0.8);
  EXPECT_DOUBLE_EQ(s.corner_cut_m, WalkStylePreset("experienced").corner_cut_m);
  n.CheckAllKeysUsed();
  EXPECT_THROW(WalkStylePreset("sloppy"), ConfigError);
  EXPECT_THROW(LoadWalkStyle(ConfigNode::LoadString("speed_mps: 5"), WalkStyle{}), ConfigError);
}

}  // namespace
}  // namespace tp
