#include "common/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

std::string ConfigDir() { return std::string(std::getenv("TP_ROOT")) + "/config/scenarios/"; }

Scenario FromString(const std::string& yaml) {
  return LoadScenario(ConfigNode::LoadString(yaml, "test.yaml"));
}

TEST(Scenario, EveryShippedScenarioLoadsAndStaysInTheRoom) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(ConfigDir())) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const Scenario sc = LoadScenarioFile(entry.path().string());
    const auto poly = ScenarioPolyline(sc);
    ASSERT_GE(poly.size(), 1u);
    for (const Eigen::Vector2d& p : poly) {
      EXPECT_LE(std::abs(p.x()), 2.5);
      EXPECT_LE(std::abs(p.y()), 2.5);
    }
    ++n;
  }
  EXPECT_GE(n, 4);  // paper_path, short_straight, short_turn, stand_still
}

TEST(Scenario, LineEndsItsLengthAheadOfTheStart) {
  const Scenario sc = LoadScenarioFile(ConfigDir() + "short_straight.yaml");
  const auto samples = SamplePath(sc, 0.01);
  EXPECT_NEAR(PathLength(samples), 1.2, 1e-9);
  const Eigen::Vector2d ahead(std::cos(sc.start_heading), std::sin(sc.start_heading));
  EXPECT_LT((samples.back().p - (sc.start + 1.2 * ahead)).norm(), 1e-12);
}

TEST(Scenario, ArcsEndWhereCircleGeometryPutsThem) {
  // Unit radius, 90 degrees: left ends at (1, 1) facing +y, right at (1, -1) facing -y.
  for (double sign : {1.0, -1.0}) {
    const Scenario sc = FromString("name: a\nsegments: [{type: arc, radius_m: 1.0, angle_deg: " +
                                   std::to_string(90 * sign) + "}]");
    const auto s = SamplePath(sc, 0.01);
    EXPECT_NEAR(s.back().p.x(), 1.0, 1e-9);
    EXPECT_NEAR(s.back().p.y(), sign, 1e-9);
    EXPECT_NEAR(s.back().heading, sign * M_PI / 2, 1e-9);
    EXPECT_NEAR(PathLength(s), M_PI / 2, 1e-3);  // chord polyline of a quarter circle
    for (const PathSample& x : s) EXPECT_NEAR((x.p - Eigen::Vector2d(0, sign)).norm(), 1.0, 1e-9);
  }
}

TEST(Scenario, CircleReturnsToItsStartAndFacesItsCentre) {
  const Scenario sc = FromString(
      "name: c\nstart: {xy: [0.5, 0.0], heading_deg: 90}\n"
      "segments: [{type: circle, radius_m: 0.5}]");
  const auto s = SamplePath(sc, 0.01);
  EXPECT_TRUE(s.back().p.isApprox(s.front().p, 1e-9));
  int on_circle = 0;
  for (const PathSample& x : s) {
    if (!x.on_circle) continue;
    ++on_circle;
    // Centre left of the start heading: (0.5, 0) + 0.5 * (-1, 0) = the origin. (isApprox against a
    // zero vector is always false in Eigen, so compare norms.)
    EXPECT_LT(x.circle_centre.norm(), 1e-12);
    EXPECT_TRUE(x.face);
    EXPECT_LT(x.face_point.norm(), 1e-12);
    EXPECT_NEAR(x.p.norm(), 0.5, 1e-9);
  }
  EXPECT_GT(on_circle, 300);
}

TEST(Scenario, ZigzagAlternatesWithAbruptTurns) {
  const Scenario sc = FromString(
      "name: z\nsegments: [{type: zigzag, legs: 4, leg_length_m: 0.5, angle_deg: 40}]");
  const auto s = SamplePath(sc, 0.01);
  const double a = 40 * M_PI / 180;
  EXPECT_NEAR(s.back().p.x(), 4 * 0.5 * std::cos(a), 1e-9);
  EXPECT_NEAR(s.back().p.y(), 0.0, 1e-9);
  EXPECT_NEAR(s.back().heading, 0.0, 1e-12);  // back to the mean direction
  // Abrupt changes: a heading change of 2a (or a at the ends) on the spot.
  std::vector<double> turns;
  for (size_t i = 1; i < s.size(); ++i) {
    if ((s[i].p - s[i - 1].p).norm() < 1e-12) turns.push_back(WrapAngle(s[i].heading - s[i - 1].heading));
  }
  ASSERT_EQ(turns.size(), 5u);
  EXPECT_NEAR(turns[0], a, 1e-9);
  EXPECT_NEAR(turns[1], -2 * a, 1e-9);
  EXPECT_NEAR(turns[2], 2 * a, 1e-9);
  EXPECT_NEAR(turns[3], -2 * a, 1e-9);
  EXPECT_NEAR(turns[4], a, 1e-9);
}

TEST(Scenario, LineToAndStandAndNamedPoints) {
  const Scenario sc = FromString(
      "name: p\npoints: {E: [1.0, 1.0]}\n"
      "segments: [{type: line_to, point: E}, {type: stand, duration_s: 3}, {type: line_to, point: [0, 1]}]");
  const auto s = SamplePath(sc, 0.01);
  EXPECT_TRUE(s.back().p.isApprox(Eigen::Vector2d(0, 1), 1e-12));
  EXPECT_NEAR(PathLength(s), std::sqrt(2.0) + 1.0, 1e-9);
  double pause = 0;
  for (const PathSample& x : s) {
    if (x.pause_s > 0) {
      EXPECT_TRUE(x.p.isApprox(Eigen::Vector2d(1, 1), 1e-12));
      pause += x.pause_s;
    }
  }
  EXPECT_DOUBLE_EQ(pause, 3.0);
}

TEST(Scenario, PaperPathHasEveryFeatureOfSection5) {
  const Scenario sc = LoadScenarioFile(ConfigDir() + "paper_path.yaml");
  std::set<double> arc_radii;
  bool line = false, zigzag = false, circle_facing_e = false;
  ASSERT_TRUE(sc.points.count("E"));
  const Eigen::Vector2d E = sc.points.at("E");
  for (const ScenarioSegment& g : sc.segments) {
    line |= g.type == ScenarioSegment::Type::kLine;
    zigzag |= g.type == ScenarioSegment::Type::kZigzag;
    if (g.type == ScenarioSegment::Type::kArc) arc_radii.insert(g.radius_m);
    if (g.type == ScenarioSegment::Type::kCircle && g.face && !g.face_centre &&
        std::abs(g.angle_rad) >= 2 * M_PI - 1e-9 && g.face_point.isApprox(E)) {
      circle_facing_e = true;
    }
  }
  EXPECT_TRUE(line);
  EXPECT_TRUE(zigzag);
  EXPECT_GE(arc_radii.size(), 2u);  // arcs of different curvature
  EXPECT_TRUE(circle_facing_e);
  const auto s = SamplePath(sc, 0.01);
  EXPECT_TRUE(s.back().p.isApprox(E, 1e-9));  // the path ends at E
  // E is the circle's centre, so facing E on the circle means walking sideways.
  for (const PathSample& x : s) {
    if (x.on_circle) {
      EXPECT_TRUE(x.circle_centre.isApprox(E, 1e-3)) << x.circle_centre.transpose();
      EXPECT_NEAR(std::abs(WrapAngle(std::atan2(E.y() - x.p.y(), E.x() - x.p.x()) - x.heading)),
                  M_PI / 2, 1e-3);
    }
  }
  EXPECT_GT(PathLength(s), 15.0);
  EXPECT_LT(PathLength(s), 18.0);
}

TEST(Scenario, ErrorsNameTheFileAndTheProblem) {
  try {
    FromString("name: x\nsegments: [{type: line, length_m: 4.0}]");
    FAIL() << "a 4 m line from the centre leaves the room";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("leaves the room"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FromString("name: x\nsegments: [{type: line, lenght_m: 1.0}]"), ConfigError);
  EXPECT_THROW(FromString("name: x\nsegments: [{type: spiral}]"), ConfigError);
  EXPECT_THROW(FromString("name: x\nsegments: [{type: line_to, point: Q}]"), ConfigError);
  EXPECT_THROW(FromString("name: x\nsegments: [{type: arc, radius_m: 1, angle_deg: 0}]"), ConfigError);
  EXPECT_THROW(FromString("segments: []"), ConfigError);  // name is required
  EXPECT_THROW(FromString("name: x\nstyle: sloppy"), ConfigError);
}

}  // namespace
}  // namespace tp
