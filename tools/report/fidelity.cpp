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

namespace {

// The lateness figures of RealTimeFactor over remote[begin, end), a stretch without gaps. The
// simulation never runs ahead of the wall clock, so its lowest lateness is its pace on time; a
// late last sample is not time lost, so the end counts as the lowest lateness of the last 0.1 s.
void AddLag(const std::vector<RemoteSample>& remote, size_t begin, size_t end, RealTimeFactor* f) {
  if (end <= begin) return;
  auto lag = [&](size_t k) { return (remote[k].t - remote[begin].t) - (remote[k].sim_time_s - remote[begin].sim_time_s); };
  double lowest = 0;
  for (size_t k = begin; k < end; ++k) {
    lowest = std::min(lowest, lag(k));
    f->lag_max_s = std::max(f->lag_max_s, lag(k) - lowest);
  }
  double at_end = lag(end - 1);
  for (size_t k = end - 1; k > begin && remote[end - 1].t - remote[k].t < 0.1; --k) at_end = std::min(at_end, lag(k));
  f->lost_s += std::max(0.0, at_end - lowest);
}

}  // namespace

std::vector<MachinePause> FindMachinePauses(const std::vector<RemoteSample>& remote,
                                            const std::vector<std::vector<double>>& others,
                                            double min_gap_s, double max_gap_s) {
  std::vector<double> merged;
  for (const std::vector<double>& o : others) merged.insert(merged.end(), o.begin(), o.end());
  std::sort(merged.begin(), merged.end());
  std::vector<MachinePause> pauses;
  if (merged.empty()) return pauses;
  // The others published within max_gap_s before `from` and after `to`: they were running.
  auto live_around = [&](double from, double to) {
    auto first_after = std::lower_bound(merged.begin(), merged.end(), to);
    auto last_before = std::upper_bound(merged.begin(), merged.end(), from);
    return first_after != merged.end() && *first_after - to <= max_gap_s &&
           last_before != merged.begin() && from - *(last_before - 1) <= max_gap_s;
  };
  for (size_t k = 1; k < remote.size(); ++k) {
    const double a = remote[k - 1].t, b = remote[k].t;
    if (b - a <= min_gap_s) continue;
    // The remote gap split at the others' samples in it: each part longer than min_gap_s is a time
    // in which nothing was published.
    double left = a;
    auto it = std::upper_bound(merged.begin(), merged.end(), a);
    for (;; ++it) {
      const double right = (it == merged.end() || *it >= b) ? b : *it;
      if (right - left > min_gap_s && live_around(left, right)) pauses.push_back({left, right});
      if (right >= b) break;
      left = right;
    }
  }
  return pauses;
}

std::vector<std::vector<double>> LoopStreamTimes(const Session& s) {
  std::vector<std::vector<double>> times;
  auto add = [&](const auto& samples) {
    times.emplace_back();
    for (const auto& x : samples) times.back().push_back(x.t);
  };
  for (int arm : {kLeft, kRight}) {
    add(s.handle[arm]);
    add(s.arm_command[arm]);
  }
  return times;
}

RealTimeFactor ComputeRealTimeFactor(const std::vector<RemoteSample>& remote, double window_s,
                                     double max_gap_s, const std::vector<MachinePause>& pauses) {
  RealTimeFactor f;
  for (const MachinePause& p : pauses) {
    f.machine_pause_longest_s = std::max(f.machine_pause_longest_s, p.end_s - p.begin_s);
    f.machine_pause_total_s += p.end_s - p.begin_s;
  }
  f.machine_pauses = static_cast<int>(pauses.size());
  auto overlaps_pause = [&](double from, double to) {
    return std::any_of(pauses.begin(), pauses.end(),
                       [&](const MachinePause& p) { return p.begin_s < to && p.end_s > from; });
  };
  std::vector<double> factors;
  size_t first = 0, stretch = 0;
  if (!remote.empty()) f.lag_max_s = f.lost_s = 0;
  for (size_t k = 1; k <= remote.size(); ++k) {
    if (k == remote.size() || remote[k].t - remote[k - 1].t > max_gap_s) {  // a gap: a new stretch
      AddLag(remote, stretch, k, &f);
      first = stretch = k;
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
    if (overlaps_pause(remote[first].t, remote[k].t)) {
      ++f.windows_with_pauses;
    } else if (!(factor >= f.worst_without_pauses)) {
      f.worst_without_pauses = factor;
      f.worst_without_pauses_at_s = remote[first].t;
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
  j["worst_without_pauses"] = NumberOrNull(f.worst_without_pauses);
  j["worst_without_pauses_at_s"] = NumberOrNull(f.worst_without_pauses_at_s);
  j["windows_with_pauses"] = f.windows_with_pauses;
  j["machine_pauses"] = f.machine_pauses;
  j["machine_pause_longest_s"] = f.machine_pause_longest_s;
  j["machine_pause_total_s"] = f.machine_pause_total_s;
  j["lag_max_s"] = NumberOrNull(f.lag_max_s);
  j["lost_s"] = NumberOrNull(f.lost_s);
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
