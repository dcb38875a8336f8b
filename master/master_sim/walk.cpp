#include "master/master_sim/walk.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

constexpr double kCreepSpeed = 0.02;   // the walker never stalls on a zero of the profile [m/s]
constexpr double kYawGain = 4.0;       // torso heading follows its target with this gain [1/s]
constexpr double kRampLength = 1.0;    // deviations fade in/out over this distance at S and E [m]

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Sets (points[i].*angle) to the path's direction at each point (central difference); where the
// points coincide, the previous point's (or `first` at the start).
void SetDirections(std::vector<WalkPoint>& points, double WalkPoint::*angle, double first) {
  const int n = static_cast<int>(points.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d d = points[std::min(i + 1, n - 1)].p - points[std::max(i - 1, 0)].p;
    points[i].*angle = d.norm() > 1e-12 ? std::atan2(d.y(), d.x()) : (i > 0 ? points[i - 1].*angle : first);
  }
}


// 1. The nominal path, circles scaled about their centres.
std::vector<PathSample> ScaledNominalPath(const Scenario& scenario, const WalkStyle& style, double h) {
  std::vector<PathSample> nominal = SamplePath(scenario, h);
  for (PathSample& x : nominal) {
    if (x.on_circle) x.p = x.circle_centre + style.circle_radius_scale * (x.p - x.circle_centre);
  }
  return nominal;
}

// 2. Uniform resampling by arc length; attributes from the nearer source sample, every pause
//    kept on the resampled point nearest to it.
std::vector<WalkPoint> ResampleUniformly(const std::vector<PathSample>& nominal, double h) {
  std::vector<double> src_s(nominal.size(), 0.0);
  for (size_t i = 1; i < nominal.size(); ++i) {
    src_s[i] = src_s[i - 1] + (nominal[i].p - nominal[i - 1].p).norm();
  }
  const double total = src_s.back();
  const int n = std::max(2, static_cast<int>(std::ceil(total / h)) + 1);
  std::vector<WalkPoint> points(n);
  size_t j = 0;
  for (int i = 0; i < n; ++i) {
    const double s = total * i / (n - 1);
    while (j + 1 < nominal.size() - 1 && src_s[j + 1] <= s) ++j;
    const size_t k = std::min(j + 1, nominal.size() - 1);
    const double len = src_s[k] - src_s[j];
    const double f = len > 1e-12 ? std::clamp((s - src_s[j]) / len, 0.0, 1.0) : 1.0;
    WalkPoint& w = points[i];
    w.p = nominal[j].p + f * (nominal[k].p - nominal[j].p);
    const PathSample& a = f < 0.5 ? nominal[j] : nominal[k];
    w.face = a.face;
    w.face_point = a.face_point;
  }
  for (size_t i = 0; i < nominal.size(); ++i) {
    if (nominal[i].pause_s <= 0) continue;
    const int at = total > 0 ? static_cast<int>(std::lround(src_s[i] / total * (n - 1))) : 0;
    points[std::clamp(at, 0, n - 1)].pause_s += nominal[i].pause_s;
  }
  return points;
}

// 3. Corner cutting: moving average over the window, shrunk symmetrically at S and E so both
//    stay where they are.
void CutCorners(const WalkStyle& style, double h, std::vector<WalkPoint>& points) {
  if (!(style.corner_cut_m > h)) return;
  const int n = static_cast<int>(points.size());
  const int half = static_cast<int>(std::lround(style.corner_cut_m / (2 * h)));
  std::vector<Eigen::Vector2d> sm(n);
  for (int i = 0; i < n; ++i) {
    const int k = std::min({half, i, n - 1 - i});
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int m = i - k; m <= i + k; ++m) sum += points[m].p;
    sm[i] = sum / (2 * k + 1);
  }
  for (int i = 0; i < n; ++i) points[i].p = sm[i];
}

// 4. Lateral deviations: a sine along the normal with a seeded phase, faded in and out.
void Weave(const WalkStyle& style, uint32_t seed, std::vector<WalkPoint>& points) {
  if (!(style.weave_amplitude_m > 0)) return;
  const int n = static_cast<int>(points.size());
  std::mt19937 rng(seed);
  const double phase = std::uniform_real_distribution<double>(0.0, 2 * M_PI)(rng);
  std::vector<Eigen::Vector2d> off(n);
  // The fade-out runs on the arc length of the path being weaved, i.e. after the circles were
  // scaled and the corners cut (the length before corner cutting would leave the last point a
  // deviation, and the walk would not end at E).
  double length = 0;
  for (int i = 1; i < n; ++i) length += (points[i].p - points[i - 1].p).norm();
  double s = 0;
  for (int i = 0; i < n; ++i) {
    if (i > 0) s += (points[i].p - points[i - 1].p).norm();
    const Eigen::Vector2d d = points[std::min(i + 1, n - 1)].p - points[std::max(i - 1, 0)].p;
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();
    if (d.norm() > 1e-12) normal = Eigen::Vector2d(-d.y(), d.x()) / d.norm();
    const double ramp = SmoothStep(s / kRampLength) * SmoothStep((length - s) / kRampLength);
    off[i] = normal * (style.weave_amplitude_m * ramp *
                       std::sin(2 * M_PI * s / style.weave_wavelength_m + phase));
  }
  for (int i = 0; i < n; ++i) points[i].p += off[i];
}

// Where the torso faces: along the path without the deviations (`facing` on entry), or towards
// the face point; that averaged over facing_window_m, so the body neither turns with each zig-zag
// leg nor snaps round where a face point begins or ends. The average is of the unwrapped angle:
// an average of unit vectors passes through zero where the torso has to turn round (paper_path:
// from facing south after the zig-zag to facing E north of it, 170 deg, where the circle begins)
// and jumped there.
void AverageFacing(const WalkStyle& style, double h, std::vector<WalkPoint>& points) {
  const int n = static_cast<int>(points.size());
  std::vector<double> yaw(n);
  for (int i = 0; i < n; ++i) {
    const WalkPoint& w = points[i];
    const Eigen::Vector2d to = w.face_point - w.p;
    const double raw = w.face && to.norm() > 0.05 ? std::atan2(to.y(), to.x()) : w.facing;
    yaw[i] = i == 0 ? raw : yaw[i - 1] + WrapAngle(raw - yaw[i - 1]);
  }
  const int half = static_cast<int>(std::lround(style.facing_window_m / (2 * h)));
  std::vector<double> sum(n + 1, 0.0);  // prefix sums
  for (int i = 0; i < n; ++i) sum[i + 1] = sum[i] + yaw[i];
  for (int i = 0; i < n; ++i) {
    const int a = std::max(i - half, 0), b = std::min(i + half, n - 1);
    points[i].facing = WrapAngle((sum[b + 1] - sum[a]) / (b - a + 1));
  }
}

// The speed each point allows: the preferred speed, slower sideways, in curves and where the
// torso turns; 0 at pauses.
void LimitSpeedByShape(const WalkStyle& style, std::vector<WalkPoint>& points) {
  const int n = static_cast<int>(points.size());
  for (int i = 0; i < n; ++i) {
    const int a = std::max(i - 1, 0), b = std::min(i + 1, n - 1);
    const double ds = std::max(points[b].s - points[a].s, 1e-6);
    const double curvature = std::abs(WrapAngle(points[b].heading - points[a].heading)) / ds;
    const double turn = std::abs(WrapAngle(points[b].facing - points[a].facing)) / ds;  // per metre
    // Walking sideways (or backwards) relative to where the torso faces is slower.
    const double alpha = WrapAngle(points[i].facing - points[i].heading);
    double side = 1.0 - (1.0 - style.sideways_speed_factor) * std::abs(std::sin(alpha));
    if (std::cos(alpha) < 0) side = std::min(side, style.sideways_speed_factor);
    double v = style.speed_mps * side;
    if (curvature > 1e-9) v = std::min(v, std::sqrt(style.lateral_accel_max / curvature));
    if (turn > 1e-9) v = std::min(v, style.turn_rate_max_radps / turn);
    points[i].v_max = points[i].pause_s > 0 ? 0.0 : v;
  }
}

// The speed profile from rest at S to rest at E within accel_max, forwards and backwards.
void LimitAcceleration(const WalkStyle& style, std::vector<WalkPoint>& points) {
  const int n = static_cast<int>(points.size());
  points[0].v_max = 0;
  points[n - 1].v_max = 0;
  for (int i = 1; i < n; ++i) {
    const double ds = points[i].s - points[i - 1].s;
    points[i].v_max = std::min(points[i].v_max,
                               std::sqrt(points[i - 1].v_max * points[i - 1].v_max + 2 * style.accel_max * ds));
  }
  for (int i = n - 2; i >= 0; --i) {
    const double ds = points[i + 1].s - points[i].s;
    points[i].v_max = std::min(points[i].v_max,
                               std::sqrt(points[i + 1].v_max * points[i + 1].v_max + 2 * style.accel_max * ds));
  }
}

}  // namespace

WalkStyle WalkStylePreset(const std::string& name) {
  if (name == "nominal") return WalkStyle{};
  // Faster, less precise: large lateral deviations, a wider circle, sharp corners.
  if (name == "unexperienced") {
    return WalkStyle{.name = name, .speed_mps = 0.37, .sideways_speed_factor = 0.8,
                     .lateral_accel_max = 0.6, .accel_max = 0.5, .corner_cut_m = 0.08,
                     .circle_radius_scale = 1.2, .weave_amplitude_m = 0.22,
                     .weave_wavelength_m = 1.8, .turn_rate_max_radps = 1.8};
  }
  // Slower and more precise (Sec. 5.2): small deviations, corners cut, a smaller circle.
  if (name == "experienced") {
    return WalkStyle{.name = name, .speed_mps = 0.25, .sideways_speed_factor = 0.75,
                     .lateral_accel_max = 0.2, .accel_max = 0.3, .corner_cut_m = 0.2,
                     .circle_radius_scale = 0.97, .weave_amplitude_m = 0.05,
                     .weave_wavelength_m = 2.5, .turn_rate_max_radps = 1.2};
  }
  throw ConfigError("walking style '" + name +
                    "' is not a preset; use nominal, unexperienced or experienced");
}

WalkStyle LoadWalkStyle(const ConfigNode& n, const WalkStyle& b) {
  WalkStyle s = b;
  s.speed_mps = n.Get("speed_mps", s.speed_mps, Range{0.01, 2.0});
  s.sideways_speed_factor = n.Get("sideways_speed_factor", s.sideways_speed_factor, Range{0.1, 1});
  s.lateral_accel_max = n.Get("lateral_accel_max", s.lateral_accel_max, Range{0.01, 5});
  s.accel_max = n.Get("accel_max", s.accel_max, Range{0.01, 5});
  s.corner_cut_m = n.Get("corner_cut_m", s.corner_cut_m, Range{0.0, 2});
  s.circle_radius_scale = n.Get("circle_radius_scale", s.circle_radius_scale, Range{0.3, 3});
  s.weave_amplitude_m = n.Get("weave_amplitude_m", s.weave_amplitude_m, Range{0, 1});
  s.weave_wavelength_m = n.Get("weave_wavelength_m", s.weave_wavelength_m, Range{0.2, 20});
  s.turn_rate_max_radps = n.Get("turn_rate_max_radps", s.turn_rate_max_radps, Range{0.1, 10});
  s.facing_window_m = n.Get("facing_window_m", s.facing_window_m, Range{0.0, 5});
  return s;
}

WalkPlan::WalkPlan(const Scenario& scenario, const WalkStyle& style, uint32_t seed, double h)
    : style_(style) {
  points_ = ResampleUniformly(ScaledNominalPath(scenario, style, h), h);
  CutCorners(style, h, points_);
  // The torso keeps facing along the path without the lateral deviations (`facing`).
  SetDirections(points_, &WalkPoint::facing, scenario.start_heading);
  Weave(style, seed, points_);
  // 5. Arc length, walking direction, where the torso faces, and the speed profile.
  for (size_t i = 1; i < points_.size(); ++i) {
    points_[i].s = points_[i - 1].s + (points_[i].p - points_[i - 1].p).norm();
  }
  SetDirections(points_, &WalkPoint::heading, scenario.start_heading);
  AverageFacing(style, h, points_);
  LimitSpeedByShape(style, points_);
  LimitAcceleration(style, points_);
}

double WalkPlan::NominalDuration() const {
  double t = points_[0].pause_s;
  for (size_t i = 1; i < points_.size(); ++i) {
    const double ds = points_[i].s - points_[i - 1].s;
    const double v = std::max(0.5 * (points_[i].v_max + points_[i - 1].v_max), kCreepSpeed);
    t += ds / v + points_[i].pause_s;
  }
  return t;
}

WalkPlan::State WalkPlan::At(double s, size_t hint) const {
  const size_t n = points_.size();
  s = std::clamp(s, 0.0, points_.back().s);
  size_t i = std::min(hint, n - 2);
  while (i > 0 && points_[i].s > s) --i;
  while (i + 2 < n && points_[i + 1].s <= s) ++i;
  const WalkPoint& a = points_[i];
  const WalkPoint& b = points_[i + 1];
  const double len = b.s - a.s;
  const double f = len > 1e-12 ? std::clamp((s - a.s) / len, 0.0, 1.0) : 0.0;
  State st;
  st.index = i;
  st.p = a.p + f * (b.p - a.p);
  st.heading = a.heading + f * WrapAngle(b.heading - a.heading);
  st.facing = a.facing + f * WrapAngle(b.facing - a.facing);
  st.v_max = a.v_max + f * (b.v_max - a.v_max);
  const WalkPoint& near = f < 0.5 ? a : b;
  st.face = near.face;
  st.face_point = near.face_point;
  return st;
}

Walker::Walker(const WalkPlan& plan) : plan_(&plan) {
  const WalkPlan::State st = plan.At(0.0);
  p_ = st.p;
  yaw_ = DesiredYaw(st);
  next_pause_ = plan.points().size();
  for (size_t i = 0; i < plan.points().size(); ++i) {
    if (plan.points()[i].pause_s > 0) {
      next_pause_ = i;
      break;
    }
  }
}

double Walker::DesiredYaw(const WalkPlan::State& st) const { return st.facing; }

double WalkPlan::OwnTime() const {
  constexpr double kStep_s = 0.001, kGiveUp_s = 3600.0;
  Walker w(*this);
  double t = 0;
  while (!w.done() && t < kGiveUp_s) {
    w.Step(kStep_s, 1.0);
    t += kStep_s;
  }
  return t;
}

void Walker::Step(double dt, double speed_scale, bool frozen) {
  if (!(dt > 0)) return;
  const std::vector<WalkPoint>& pts = plan_->points();
  const WalkPlan::State st = plan_->At(s_, index_);
  index_ = st.index;
  // The torso turns towards its target heading at a limited rate.
  const double err = WrapAngle(DesiredYaw(st) - yaw_);
  const double rate_max = frozen ? 0.0 : plan_->style().turn_rate_max_radps;
  yaw_rate_ = std::clamp(kYawGain * err, -rate_max, rate_max);
  yaw_ = WrapAngle(yaw_ + yaw_rate_ * dt);

  double v_cmd = 0;
  if (!frozen && !done_ && pause_left_ <= 0) {
    const double turning = std::max(0.15, 1.0 - std::abs(err) / (M_PI / 2));  // turn, then go
    // The creep speed is a floor on the commanded speed, not on the profile: otherwise a speed
    // scale that falls towards zero as the handles lag (OperatorModel) only lets the walker
    // approach the stop asymptotically and it never really waits. Only speed_scale = 0 stops.
    const double scale = std::clamp(speed_scale, 0.0, 1.0);
    if (scale > 0) v_cmd = std::max(st.v_max * scale * turning, kCreepSpeed);
  }
  if (!frozen && pause_left_ > 0) pause_left_ -= dt;
  const double a = plan_->style().accel_max * dt;
  speed_ = std::clamp(v_cmd, speed_ - a, speed_ + a);
  if (speed_ < 0) speed_ = 0;

  double s = s_ + speed_ * dt;
  if (next_pause_ < pts.size() && s >= pts[next_pause_].s) {
    s = pts[next_pause_].s;
    pause_left_ = pts[next_pause_].pause_s;
    speed_ = 0;
    size_t k = next_pause_ + 1;
    while (k < pts.size() && pts[k].pause_s <= 0) ++k;
    next_pause_ = k;
  }
  if (s >= plan_->length()) {
    s = plan_->length();
    if (pause_left_ <= 0) done_ = true;
    speed_ = 0;
  }
  s_ = s;
  const WalkPlan::State next = plan_->At(s_, index_);
  index_ = next.index;
  v_W_ = (next.p - p_) / dt;
  distance_ += (next.p - p_).norm();
  p_ = next.p;
}

}  // namespace tp
