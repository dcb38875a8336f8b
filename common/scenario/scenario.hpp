#pragma once
// Scenarios of the simulated operator: a path through the room W made of segments, where the torso
// faces, and when the operator grips. See config/scenarios/*.yaml and master/master_sim/README.md.
//
//   name: short_turn
//   start: {xy: [-1.0, -1.0], heading_deg: 90}      # S
//   points: {E: [0.5, 0.5]}                           # named points
//   segments:
//     - {type: line, length_m: 1.0}
//     - {type: arc, radius_m: 0.8, angle_deg: -90}    # + turns left (counter-clockwise)
//     - {type: zigzag, legs: 4, leg_length_m: 0.5, angle_deg: 40}
//     - {type: circle, radius_m: 1.0, angle_deg: 360, face: E}   # centre to the left for angle > 0
//     - {type: line_to, point: E}
//     - {type: stand, duration_s: 2.0}
//   timing: {settle_s: 2.0, grip_at_s: 1.0, grip_ramp_s: 0.3, end_hold_s: 2.0, release_at_end: true}
//   style: unexperienced
//
// Any segment may carry `face: NAME | [x, y]`: on it the torso (and the carried object) stays turned
// towards that point instead of the walking direction (the operator walks sideways). A circle faces
// its centre unless told otherwise.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/config/config.hpp"

namespace tp {

struct ScenarioSegment {
  enum class Type { kLine, kArc, kZigzag, kCircle, kLineTo, kStand };
  Type type = Type::kLine;
  double length_m = 0;       // line
  double radius_m = 0;       // arc, circle
  double angle_rad = 0;      // arc, circle: signed turn (+ left); zigzag: deviation of each leg
  int legs = 0;              // zigzag
  double leg_length_m = 0;   // zigzag
  bool zigzag_left_first = true;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // line_to
  double duration_s = 0;     // stand
  bool face = false;         // torso faces face_point on this segment
  bool face_centre = false;  // circle: face its centre (resolved when sampling)
  Eigen::Vector2d face_point = Eigen::Vector2d::Zero();
};

struct ScenarioTiming {
  double settle_s = 2.0;       // stand still at S before walking (arms and platform settle)
  double grip_at_s = 1.0;      // the grip trigger closes at this time
  double grip_ramp_s = 0.3;    // ... over this long
  double lift_m = 0.0;         // once the grip is closed the hands rise this much (lift the object)
  double lift_s = 0.5;         // ... over this long
  double end_hold_s = 2.0;     // stand still at the end
  bool release_at_end = true;  // open the grip during the end hold
};

struct Scenario {
  std::string name;
  std::string description;
  std::string file;                          // where it came from
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // S in W [m]
  double start_heading = 0;                  // [rad], 0 = facing +x_W (east)
  std::map<std::string, Eigen::Vector2d> points;
  std::vector<ScenarioSegment> segments;
  ScenarioTiming timing;
  std::string style = "unexperienced";       // default walking style (a preset name)
  double room_half_size_m = 2.5;             // room is [-h, h]^2 around the W origin (5 m x 5 m)
  double room_margin_m = 0.3;                // the path keeps this far from the walls
};

// Reads a scenario; every key range-checked, unknown keys are errors (CheckAllKeysUsed is called),
// the path must stay inside the room minus the margin. Throws ConfigError naming file and key.
Scenario LoadScenario(const ConfigNode& root);
Scenario LoadScenarioFile(const std::string& path);

// One sample of the nominal path.
struct PathSample {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  // position in W [m]
  double s = 0;                 // arc length from S [m]
  double heading = 0;           // walking direction [rad]
  double pause_s = 0;           // stand this long here before going on
  int segment = -1;             // index into Scenario::segments (-1: the start point)
  bool face = false;            // torso turned towards face_point
  Eigen::Vector2d face_point = Eigen::Vector2d::Zero();
  bool on_circle = false;       // belongs to a circle segment (style may scale its radius)
  Eigen::Vector2d circle_centre = Eigen::Vector2d::Zero();
};

// Samples the nominal path every `spacing_m` (and at every segment end; a zig-zag corner appears
// twice, once per leg direction). The first sample is S.
std::vector<PathSample> SamplePath(const Scenario& scenario, double spacing_m = 0.01);

// Just the positions: a polyline for drawing (top-down pictures, demo report).
std::vector<Eigen::Vector2d> ScenarioPolyline(const Scenario& scenario, double spacing_m = 0.02);

// Length of the nominal path [m].
double PathLength(const std::vector<PathSample>& samples);

}  // namespace tp
