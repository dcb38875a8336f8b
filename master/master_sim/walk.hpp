#pragma once
// How the simulated operator walks a scenario path: a walking style turns the nominal path into the
// path actually walked (corners cut, the circle walked smaller or larger, lateral deviations) with a
// speed profile (preferred speed, slower in curves and sideways, limited acceleration); the Walker
// moves the torso along it at run time, slowed down when the handles lag behind the hands.
//
// Paper, Sec. 5.2: the unexperienced subject walked 21.2 m in 74 s, the experienced one 16.0 m in
// 81 s ("smaller path deviations and the smaller circle radius for the experienced user"); average
// speeds 0.2-0.29 m/s. The presets reproduce these figures on paper_path.yaml (see the tests).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/config/config.hpp"
#include "common/scenario/scenario.hpp"

namespace tp {

struct WalkStyle {
  std::string name = "nominal";
  double speed_mps = 0.3;              // preferred speed on straight stretches
  double sideways_speed_factor = 0.75; // speed factor when walking fully sideways (or backwards)
  double lateral_accel_max = 0.3;      // curves no faster than sqrt(a / curvature) [m/s^2]
  double accel_max = 0.4;              // speeding up and slowing down [m/s^2]
  double corner_cut_m = 0.05;          // smoothing window: corners are rounded over this length
  double circle_radius_scale = 1.0;    // circles are walked at this times their radius
  double weave_amplitude_m = 0.0;      // lateral deviation from the path (sinusoidal)
  double weave_wavelength_m = 1.5;
  double turn_rate_max_radps = 1.5;    // how fast the torso turns
  double facing_window_m = 1.0;        // the torso's heading is averaged over this length of path
                                       // (see WalkPoint::facing) [m]
};

// "nominal" (follows the path), "unexperienced", "experienced". Throws ConfigError otherwise.
WalkStyle WalkStylePreset(const std::string& name);
// Overrides the preset `base` with the keys present in `node` (same names as the members).
WalkStyle LoadWalkStyle(const ConfigNode& node, const WalkStyle& base);

// The path as walked, sampled uniformly, with the speed profile.
struct WalkPoint {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double s = 0;          // arc length of the walked path [m]
  double heading = 0;    // walking direction [rad]
  double facing = 0;     // where the torso faces [rad]: along the path without the lateral
                         // deviations, or towards the face point, averaged over facing_window_m
                         // (an operator drifts and side-steps; the body does not turn with every
                         // deviation or zig-zag leg, nor snap round where a face point begins)
  double v_max = 0;      // speed profile [m/s]
  double pause_s = 0;    // stand here this long
  bool face = false;
  Eigen::Vector2d face_point = Eigen::Vector2d::Zero();
};

class WalkPlan {
 public:
  // Builds the walked path of `scenario` in `style`; `seed` sets the phase of the deviations.
  WalkPlan(const Scenario& scenario, const WalkStyle& style, uint32_t seed, double spacing_m = 0.01);

  const std::vector<WalkPoint>& points() const { return points_; }
  double length() const { return points_.back().s; }
  // Walking time of the speed profile, pauses included, when the operator never has to wait [s].
  double NominalDuration() const;
  // Time a Walker stepped at 1 ms takes on this plan at full speed, never waiting for the handles:
  // the operator model's own time for the path [s].
  double OwnTime() const;
  const WalkStyle& style() const { return style_; }

  // The path at arc length s (clamped to [0, length]); `hint` is the index found last time
  // (searching starts there, so a walker moving forward costs O(1)). No allocation.
  struct State {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    double heading = 0;
    double facing = 0;
    double v_max = 0;
    bool face = false;
    Eigen::Vector2d face_point = Eigen::Vector2d::Zero();
    size_t index = 0;  // points()[index].s <= s < points()[index + 1].s
  };
  State At(double s, size_t hint = 0) const;

 private:
  WalkStyle style_;
  std::vector<WalkPoint> points_;
};

// Moves the torso along a WalkPlan in real time.
class Walker {
 public:
  explicit Walker(const WalkPlan& plan);

  // Advances by dt [s]. speed_scale in [0, 1] scales the speed profile (the operator waits for the
  // handles); frozen = true stands still (e-stop, settling) without losing the place.
  void Step(double dt, double speed_scale, bool frozen = false);

  const Eigen::Vector2d& p() const { return p_; }   // torso position in W [m]
  double yaw() const { return yaw_; }                // torso heading [rad]
  const Eigen::Vector2d& v() const { return v_W_; }  // torso velocity in W [m/s]
  double yaw_rate() const { return yaw_rate_; }
  double s() const { return s_; }
  double speed() const { return speed_; }
  bool done() const { return done_; }
  double distance() const { return distance_; }      // distance the torso moved [m]

 private:
  double DesiredYaw(const WalkPlan::State& st) const;

  const WalkPlan* plan_;
  double s_ = 0, speed_ = 0;
  size_t index_ = 0;
  size_t next_pause_ = 0;   // index of the next point with a pause
  double pause_left_ = 0;
  Eigen::Vector2d p_ = Eigen::Vector2d::Zero(), v_W_ = Eigen::Vector2d::Zero();
  double yaw_ = 0, yaw_rate_ = 0;
  double distance_ = 0;
  bool done_ = false;
};

}  // namespace tp
