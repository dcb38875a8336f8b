#include "tools/report/fidelity.hpp"

#include <algorithm>
#include <cmath>

#include "common/geometry/geometry.hpp"
#include "common/runtime/loop.hpp"
#include "teleoperator/remote_model/arm_kinematics.hpp"

namespace tp::report {
namespace {

// The last sample at or before t, or nullptr (v sorted by time).
template <class T>
const T* LatestAt(const std::vector<T>& v, double t) {
  auto it = std::upper_bound(v.begin(), v.end(), t, [](double x, const T& s) { return x < s.t; });
  return it == v.begin() ? nullptr : &*(it - 1);
}

// The median by the percentile rule of every figure (common/runtime/loop.hpp); NaN when empty.
double Median(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  std::vector<double> scratch(v.size());
  return Percentile(v.data(), v.size(), 0.5, scratch.data());
}

Eigen::Isometry3d BasePose(const RemoteSample& r) { return PlanarPose(r.base_x, r.base_y, r.base_psi); }

}  // namespace

HandErrorBreakdown BreakDownHandError(const std::vector<RemoteSample>& remote,
                                      const std::vector<HandleSample>& handle,
                                      const std::vector<ArmCommandSample>& command,
                                      const std::vector<PlatformSample>& platform,
                                      const RemoteGeometry& g, int arm, double max_gap_s) {
  const remote::Side side = arm == kLeft ? remote::Side::kLeft : remote::Side::kRight;
  ErrorSum total, delay, cmd_part, tracking, base_lag;
  double delay_s = 0;
  const double from = FirstFollowTime(command);
  for (const RemoteSample& r : remote) {
    if (r.t < from) continue;
    const auto now = HandleAt(handle, r.t, max_gap_s);
    const ArmCommandSample* c = LatestAt(command, r.t);
    if (!now || !c || r.t - c->t > max_gap_s) continue;
    const HandleSample* src = LatestAt(handle, c->t);
    if (!src || c->t - src->t > max_gap_s) continue;
    const Eigen::Isometry3d X_RB = BasePose(r);
    const Eigen::Vector3d hand_cmd =
        (X_RB * g.robot.X_BA(side) * remote::ArmForwardKinematics(g.robot.kinematics(side), c->q)).translation();
    const Eigen::Vector3d handle_now = g.X_RW * *now, handle_src = g.X_RW * src->p_WE_W;
    const Eigen::Vector3d& hand = r.p_WH[arm];
    total.Add((hand - handle_now).norm());
    delay.Add((handle_src - handle_now).norm());
    cmd_part.Add((hand_cmd - handle_src).norm());
    tracking.Add((hand - hand_cmd).norm());
    delay_s += r.t - src->t;
    if (const PlatformSample* p = LatestAt(platform, r.t); p && r.t - p->t <= max_gap_s) {
      const Eigen::Vector3d p_PE = PlanarPose(p->x, p->y, p->psi).inverse() * *now;
      base_lag.Add((X_RB * p_PE - handle_now).norm());
    }
  }
  HandErrorBreakdown b{total.Stats(), delay.Stats(), cmd_part.Stats(), tracking.Stats(), base_lag.Stats()};
  if (b.total.samples > 0) b.delay_mean_s = delay_s / static_cast<double>(b.total.samples);
  return b;
}

RealTimeFactor ComputeRealTimeFactor(const std::vector<RemoteSample>& remote, double window_s,
                                     double max_gap_s) {
  RealTimeFactor f;
  std::vector<double> factors;
  size_t first = 0;
  for (size_t k = 1; k < remote.size(); ++k) {
    if (remote[k].t - remote[k - 1].t > max_gap_s) {  // a gap: start a new window after it
      first = k;
      continue;
    }
    const double wall = remote[k].t - remote[first].t;
    if (wall < window_s) continue;
    const double factor = (remote[k].sim_time_s - remote[first].sim_time_s) / wall;
    factors.push_back(factor);
    f.windows_below_0_95 += factor < 0.95;
    if (!(factor >= f.worst)) {
      f.worst = factor;
      f.worst_at_s = remote[first].t;
    }
    first = k;
  }
  f.windows = static_cast<int>(factors.size());
  f.median = Median(factors);
  return f;
}

GraspFigures EvaluateGrasp(const std::vector<RemoteSample>& remote,
                           const std::array<std::vector<ArmCommandSample>, 2>& command,
                           double max_gap_s) {
  GraspFigures g;
  std::vector<double> squeeze;
  for (size_t k = 1; k < remote.size(); ++k) {
    const RemoteSample& r = remote[k];
    for (int arm : {kLeft, kRight}) {
      if (!remote[k - 1].grasp[arm] || r.grasp[arm]) continue;
      const ArmCommandSample* c = LatestAt(command[arm], r.t);
      if (!c || r.t - c->t > max_gap_s || !c->enable || c->grip < 0.5) continue;  // a release
      if (g.slips[arm]++ == 0) g.first_slip_s[arm] = r.t;
    }
    if (!(r.grasp[kLeft] && r.grasp[kRight])) continue;
    const Eigen::Vector3d d = r.p_WH[kRight] - r.p_WH[kLeft];
    if (d.norm() < 1e-6) continue;
    const Eigen::Vector3d u = d.normalized();
    squeeze.push_back(0.5 * (r.f_W[kLeft] - r.f_W[kRight]).dot(u));
    const double dt = r.t - remote[k - 1].t;
    if (dt <= max_gap_s) g.both_grasp_s += dt;
  }
  if (!squeeze.empty()) {
    g.squeeze_max_n = *std::max_element(squeeze.begin(), squeeze.end());
    g.squeeze_median_n = Median(squeeze);
  }
  return g;
}

namespace {

// Torso speed at each sample over +-half_window_s (the tracking's noise averaged out) [m/s].
std::vector<double> TorsoSpeed(const std::vector<TorsoSample>& torso, double half_window_s) {
  std::vector<double> v(torso.size(), 0.0);
  size_t lo = 0, hi = 0;
  for (size_t k = 0; k < torso.size(); ++k) {
    while (torso[k].t - torso[lo].t > half_window_s) ++lo;
    while (hi + 1 < torso.size() && torso[hi + 1].t - torso[k].t <= half_window_s) ++hi;
    const double dt = torso[hi].t - torso[lo].t;
    if (dt > 0) v[k] = (torso[hi].p_WT - torso[lo].p_WT).head<2>().norm() / dt;
  }
  return v;
}

// Time in which `on` holds between consecutive samples no more than max_gap_s apart.
template <class T, class F>
double TimeWhere(const std::vector<T>& v, double max_gap_s, F on) {
  double s = 0;
  for (size_t k = 1; k < v.size(); ++k) {
    const double dt = v[k].t - v[k - 1].t;
    if (dt <= max_gap_s && on(v[k - 1])) s += dt;
  }
  return s;
}

void EvaluatePlatformStops(const std::vector<TorsoSample>& torso, const std::vector<PlatformSample>& platform,
                           double max_gap_s, WaitFigures* w) {
  constexpr double kStill_mps = 0.01, kStill_radps = 0.02, kWalking_mps = 0.05, kCounted_s = 0.2;
  const std::vector<double> speed = TorsoSpeed(torso, 0.1);
  auto operator_walks = [&](double t) {
    const TorsoSample* at = LatestAt(torso, t);
    return at && t - at->t <= max_gap_s && speed[static_cast<size_t>(at - torso.data())] > kWalking_mps;
  };
  w->longest_platform_stop_s = 0;
  double start = NAN;
  auto close = [&](double end) {
    if (std::isnan(start)) return;
    const double d = end - start;
    if (d > w->longest_platform_stop_s) {
      w->longest_platform_stop_s = d;
      w->longest_platform_stop_at_s = start;
    }
    w->platform_stops_over_0_2_s += d > kCounted_s;
    start = NAN;
  };
  for (size_t k = 0; k < platform.size(); ++k) {
    const PlatformSample& p = platform[k];
    const bool gap = k > 0 && p.t - platform[k - 1].t > max_gap_s;
    if (gap) close(platform[k - 1].t);
    const bool stopped = std::hypot(p.vx, p.vy) < kStill_mps && std::fabs(p.psi_dot) < kStill_radps;
    if (stopped && operator_walks(p.t)) {
      if (std::isnan(start)) start = p.t;
    } else {
      close(p.t);
    }
  }
  if (!platform.empty()) close(platform.back().t);
  w->steering_wait_s = TimeWhere(platform, max_gap_s, [](const PlatformSample& p) {
    return (p.flags & platform_state_t::FLAG_STEERING_WAIT) != 0;
  });
}

}  // namespace

WaitFigures EvaluateWaiting(const std::vector<TorsoSample>& torso, const std::vector<PlatformSample>& platform,
                            const std::vector<TruthSample>& truth, double max_gap_s) {
  WaitFigures w;
  if (!torso.empty() && !platform.empty()) EvaluatePlatformStops(torso, platform, max_gap_s, &w);
  if (truth.empty()) return w;
  double first = NAN, last = NAN;
  for (const TruthSample& s : truth) {
    if (s.phase != master_sim_truth_t::WALKING) continue;
    if (std::isnan(first)) first = s.t;
    last = s.t;
  }
  if (std::isnan(first)) return w;
  w.walk_duration_s = last - first;
  w.walk_own_time_s = truth.back().walk_own_time_s;
  if (w.walk_own_time_s > 0) w.walk_excess_fraction = w.walk_duration_s / w.walk_own_time_s - 1.0;
  w.operator_waiting_s = TimeWhere(truth, max_gap_s, [](const TruthSample& s) {
    return s.waiting && s.phase == master_sim_truth_t::WALKING;
  });
  return w;
}

namespace {

Json BreakdownJson(const HandErrorBreakdown& b) {
  Json j = Json::object();
  const std::pair<const char*, const ErrorStats*> parts[] = {
      {"total", &b.total}, {"delay", &b.delay}, {"command", &b.command}, {"tracking", &b.tracking},
      {"base_lag", &b.base_lag}};
  for (const auto& [name, e] : parts) {
    j[std::string(name) + "_rms_m"] = NumberOrNull(e->rms_m);
    j[std::string(name) + "_max_m"] = NumberOrNull(e->max_m);
  }
  j["delay_mean_s"] = NumberOrNull(b.delay_mean_s);
  j["samples"] = static_cast<int64_t>(b.total.samples);
  return j;
}

}  // namespace

Json ToJson(const std::array<HandErrorBreakdown, 2>& b) {
  Json j = Json::object();
  j["left"] = BreakdownJson(b[kLeft]);
  j["right"] = BreakdownJson(b[kRight]);
  return j;
}

Json ToJson(const RealTimeFactor& f) {
  Json j = Json::object();
  j["worst"] = NumberOrNull(f.worst);
  j["worst_at_s"] = NumberOrNull(f.worst_at_s);
  j["median"] = NumberOrNull(f.median);
  j["windows"] = f.windows;
  j["windows_below_0_95"] = f.windows_below_0_95;
  return j;
}

Json ToJson(const GraspFigures& g) {
  Json j = Json::object();
  j["slips"] = PerArm(g.slips[kLeft], g.slips[kRight]);
  j["first_slip_s"] = PerArm(g.first_slip_s[kLeft], g.first_slip_s[kRight]);
  j["squeeze_median_n"] = NumberOrNull(g.squeeze_median_n);
  j["squeeze_max_n"] = NumberOrNull(g.squeeze_max_n);
  j["both_grasp_s"] = g.both_grasp_s;
  return j;
}

Json ToJson(const WaitFigures& w) {
  Json j = Json::object();
  j["longest_platform_stop_s"] = NumberOrNull(w.longest_platform_stop_s);
  j["longest_platform_stop_at_s"] = NumberOrNull(w.longest_platform_stop_at_s);
  j["platform_stops_over_0_2_s"] = w.platform_stops_over_0_2_s;
  j["steering_wait_s"] = NumberOrNull(w.steering_wait_s);
  j["walk_duration_s"] = NumberOrNull(w.walk_duration_s);
  j["walk_own_time_s"] = NumberOrNull(w.walk_own_time_s);
  j["walk_excess_fraction"] = NumberOrNull(w.walk_excess_fraction);
  j["operator_waiting_s"] = NumberOrNull(w.operator_waiting_s);
  return j;
}

}  // namespace tp::report
