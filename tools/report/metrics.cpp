#include "tools/report/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace tp::report {

std::vector<Eigen::Vector2d> CentredMovingAverage(const std::vector<double>& t,
                                                  const std::vector<Eigen::Vector2d>& p,
                                                  double window_s) {
  const size_t n = std::min(t.size(), p.size());
  std::vector<Eigen::Vector2d> out(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(n));
  if (window_s <= 0 || n < 2) return out;
  // Samples j with |t_j - t_i| <= h_i, where h_i = window/2 shrunk near the ends of the track so the
  // window stays symmetric (a truncated one-sided window would pull the ends inwards). Both window
  // bounds are non-decreasing in i, so a running sum over two pointers does it in O(n).
  constexpr double kEps = 1e-9;  // sample times on the window's edge count in on both sides
  const double half = 0.5 * window_s;
  size_t lo = 0, hi = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double h = std::min({half, t[i] - t[0], t[n - 1] - t[i]});
    while (hi < n && t[hi] <= t[i] + h + kEps) sum += p[hi++];
    while (lo < i && t[lo] < t[i] - h - kEps) sum -= p[lo++];
    out[i] = sum / static_cast<double>(hi - lo);
  }
  return out;
}

PathResult FilteredPathLength(const std::vector<double>& t, const std::vector<Eigen::Vector2d>& p,
                              const PathFilter& filter) {
  PathResult r;
  const std::vector<Eigen::Vector2d> s = CentredMovingAverage(t, p, filter.window_s);
  if (s.empty()) return r;
  Eigen::Vector2d anchor = s.front();
  r.points.push_back(anchor);
  for (size_t i = 1; i < s.size(); ++i) {
    const double d = (s[i] - anchor).norm();
    if (d < filter.step_m) continue;
    r.length_m += d;
    anchor = s[i];
    r.points.push_back(anchor);
    if (std::isnan(r.t_start)) r.t_start = t[i];
    r.t_end = t[i];
  }
  // The rest of the way from the last step to the end (shorter than one step).
  r.length_m += (s.back() - anchor).norm();
  if (s.back() != anchor) r.points.push_back(s.back());
  return r;
}

double DistanceToWorkspaceBoundary(const ArmWorkspace& ws, const Eigen::Vector3d& p_NE_N) {
  const double r = std::hypot(p_NE_N.x(), p_NE_N.y());
  return std::min({r - ws.r_min_m, ws.r_max_m - r, p_NE_N.z() - ws.z_min_m, ws.z_max_m - p_NE_N.z(),
                   p_NE_N.x() - ws.x_min_m});
}

ArmWorkspace WorkspaceFromModel(const Vishard7Model& m) {
  ArmWorkspace ws;
  ws.r_min_m = std::max(m.r_min, RadiusFromQ3(m, m.q_min[2]));  // q3 < 0: q_min is the most folded
  ws.r_max_m = std::min(m.r_max, RadiusFromQ3(m, m.q_max[2]));
  ws.z_min_m = m.q_min[0] * m.MetresPerRadian();
  ws.z_max_m = m.q_max[0] * m.MetresPerRadian();
  ws.x_min_m = m.x_min;
  return ws;
}

SignalStats TimeWeightedStats(const std::vector<double>& t, const std::vector<double>& v,
                              double max_gap_s) {
  SignalStats s;
  const size_t n = std::min(t.size(), v.size());
  s.samples = n;
  if (n == 0) return s;
  double integral = 0, plain_sum = 0;
  s.min = s.max = v[0];
  for (size_t i = 0; i < n; ++i) {
    s.min = std::min(s.min, v[i]);
    s.max = std::max(s.max, v[i]);
    plain_sum += v[i];
    if (i + 1 < n) {
      const double dt = t[i + 1] - t[i];
      if (dt > 0 && dt <= max_gap_s) {
        integral += 0.5 * (v[i] + v[i + 1]) * dt;
        s.covered_s += dt;
      }
    }
  }
  // With no usable interval (one sample, or only gaps) the plain sample mean is the best answer.
  s.mean = s.covered_s > 0 ? integral / s.covered_s : plain_sum / static_cast<double>(n);
  return s;
}

namespace {

struct Held {
  double begin, end;
  bool on;
};

// Sample-and-hold intervals [t_i, t_i+1) of length <= max_gap_s.
std::vector<Held> HoldIntervals(const std::vector<double>& t, const std::vector<bool>& on,
                                double max_gap_s) {
  std::vector<Held> out;
  const size_t n = std::min(t.size(), on.size());
  for (size_t i = 0; i + 1 < n; ++i) {
    const double dt = t[i + 1] - t[i];
    if (dt > 0 && dt <= max_gap_s) out.push_back(Held{t[i], t[i + 1], on[i]});
  }
  return out;
}

// The interval of `held` that contains time x (begin <= x < end), or nullptr. held is sorted, disjoint.
const Held* Containing(const std::vector<Held>& held, double x) {
  auto it = std::upper_bound(held.begin(), held.end(), x,
                             [](double v, const Held& h) { return v < h.begin; });
  if (it == held.begin()) return nullptr;
  --it;
  return x < it->end ? &*it : nullptr;
}

}  // namespace

double TimeFraction(const std::vector<double>& t, const std::vector<bool>& on, double max_gap_s) {
  double total = 0, true_time = 0;
  for (const Held& h : HoldIntervals(t, on, max_gap_s)) {
    total += h.end - h.begin;
    if (h.on) true_time += h.end - h.begin;
  }
  return total > 0 ? true_time / total : NAN;
}

double EitherTimeFraction(const std::vector<double>& ta, const std::vector<bool>& a,
                          const std::vector<double>& tb, const std::vector<bool>& b, double max_gap_s) {
  const std::vector<Held> ha = HoldIntervals(ta, a, max_gap_s), hb = HoldIntervals(tb, b, max_gap_s);
  std::vector<double> edges;
  edges.reserve(2 * (ha.size() + hb.size()));
  for (const auto* h : {&ha, &hb}) {
    for (const Held& x : *h) {
      edges.push_back(x.begin);
      edges.push_back(x.end);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  double total = 0, true_time = 0;
  for (size_t k = 0; k + 1 < edges.size(); ++k) {
    const double mid = 0.5 * (edges[k] + edges[k + 1]), dt = edges[k + 1] - edges[k];
    const Held* pa = Containing(ha, mid);
    const Held* pb = Containing(hb, mid);
    if (!pa && !pb) continue;
    total += dt;
    if ((pa && pa->on) || (pb && pb->on)) true_time += dt;
  }
  return total > 0 ? true_time / total : NAN;
}

std::vector<PlatformSample> FromFirstFix(const std::vector<PlatformSample>& platform) {
  const auto first = std::find_if(platform.begin(), platform.end(), [](const PlatformSample& p) { return p.fused; });
  if (first == platform.end()) return platform;
  return std::vector<PlatformSample>(first, platform.end());
}

std::optional<Eigen::Vector3d> HandleAt(const std::vector<HandleSample>& handle, double t,
                                        double max_gap_s) {
  auto it = std::lower_bound(handle.begin(), handle.end(), t,
                             [](const HandleSample& s, double v) { return s.t < v; });
  if (it == handle.end()) return std::nullopt;
  if (it->t == t) return it->p_WE_W;
  if (it == handle.begin()) return std::nullopt;
  const HandleSample& b = *it;
  const HandleSample& a = *(it - 1);
  if (b.t - a.t > max_gap_s) return std::nullopt;
  const double w = (t - a.t) / (b.t - a.t);
  return ((1 - w) * a.p_WE_W + w * b.p_WE_W).eval();
}

void ErrorSum::Add(double d) {
  sum_sq_ += d * d;
  max_ = std::max(max_, d);
  ++n_;
}

ErrorStats ErrorSum::Stats() const {
  ErrorStats e;
  e.samples = n_;
  if (n_ > 0) {
    e.rms_m = std::sqrt(sum_sq_ / static_cast<double>(n_));
    e.max_m = max_;
  }
  return e;
}

double FirstFollowTime(const std::vector<ArmCommandSample>& command) {
  if (command.empty()) return -INFINITY;
  for (const ArmCommandSample& c : command)
    if (c.enable) return c.t;
  return INFINITY;
}

ErrorStats HandError(const std::vector<RemoteSample>& remote, const std::vector<HandleSample>& handle,
                     const std::vector<ArmCommandSample>& command, int arm, double max_gap_s) {
  const double from = FirstFollowTime(command);
  ErrorSum e;
  for (const RemoteSample& r : remote) {
    if (r.t < from) continue;
    if (const auto p = HandleAt(handle, r.t, max_gap_s)) e.Add((r.p_WH[arm] - *p).norm());
  }
  return e.Stats();
}

const ObjectPose* FindObject(const RemoteSample& s, const std::string& name) {
  for (const ObjectPose& o : s.objects)
    if (o.name == name) return &o;
  return nullptr;
}

BoxResult EvaluateBox(const std::vector<RemoteSample>& remote, const BoxConfig& config,
                      const std::optional<Eigen::Vector2d>& goal_xy) {
  BoxResult r;
  bool carried = false;
  auto at_goal = [&](const Eigen::Vector3d& p) {
    return goal_xy && (p.head<2>() - *goal_xy).norm() <= config.goal_radius_m;
  };
  bool fell = false;  // this descent already counted as a fall
  double z_prev = NAN, t_prev = NAN;
  auto drop = [&](double t, const char* reason) {
    ++r.drops;
    if (!r.dropped) {
      r.dropped = true;
      r.first_drop_time_s = t;
      r.reason = reason;
    }
  };
  for (const RemoteSample& s : remote) {
    const ObjectPose* box = FindObject(s, config.name);
    if (!box) continue;
    if (!r.found) {
      r.found = true;
      r.rest_height_m = box->p.z();
    }
    const double above = box->p.z() - r.rest_height_m;
    const double vz = s.t > t_prev ? (box->p.z() - z_prev) / (s.t - t_prev) : 0.0;
    z_prev = box->p.z();
    t_prev = s.t;
    if (!carried && above > config.lift_m) {
      carried = true;
      fell = false;
      r.lifted = true;
    } else if (carried && !fell && vz < -config.fall_speed_mps) {
      fell = true;
      drop(s.t, "fell (came down faster than a set-down)");
    }
    if (carried && above < config.down_m) {
      carried = false;
      const bool held = s.grasp[kLeft] || s.grasp[kRight];
      if (!fell && !held && !at_goal(box->p)) drop(s.t, "came down with no hand grasping it, away from the goal");
    }
    r.final_height_m = box->p.z();
    r.final_xy = box->p.head<2>();
  }
  if (r.found && goal_xy) {
    r.final_goal_distance_m = (r.final_xy - *goal_xy).norm();
    const bool down = r.final_height_m - r.rest_height_m < config.down_m;
    if (r.lifted && down && r.final_goal_distance_m > config.goal_radius_m && !r.dropped) {
      r.dropped = true;
      r.reason = "ended on the floor away from the goal";
    }
  }
  return r;
}

}  // namespace tp::report
