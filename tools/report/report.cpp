#include "tools/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/config/model_config.hpp"
#include "common/geometry/geometry.hpp"
#include "common/runtime/node.hpp"

namespace tp::report {

namespace {

// The file at $TP_ROOT/config/<name> when it exists, else "".
std::string ShippedConfig(const std::string& name) {
  const char* root = std::getenv("TP_ROOT");
  std::error_code ec;
  const std::string path = root ? std::string(root) + "/config/" + name : "";
  return !path.empty() && std::filesystem::is_regular_file(path, ec) ? path : "";
}

// The remote robot and the site offset of a teleop-arm config (its keys `robot_file` and
// `site_offset`; the file belongs to tp-teleop-arm, which checks the others).
RemoteGeometry LoadRemoteGeometry(const std::string& file) {
  RemoteGeometry g;
  if (file.empty()) return g;
  const ConfigNode root = ConfigNode::LoadFile(file);
  if (root.Has("robot_file"))
    g.robot = remote::LoadRemoteRobotModelFile(ResolveConfigPath(root, root.Require<std::string>("robot_file")));
  if (root.Has("site_offset")) {
    const ConfigNode o = root.Child("site_offset");
    g.X_RW = PlanarPose(o.Get<double>("x_m", 0.0, Range{-1e4, 1e4}), o.Get<double>("y_m", 0.0, Range{-1e4, 1e4}),
                        o.Get<double>("yaw_deg", 0.0, Range{-360, 360}) * M_PI / 180.0);
  }
  return g;
}

}  // namespace

ReportConfig LoadReportConfig(const ConfigNode& n) {
  ReportConfig c;
  c.path.window_s = n.Get("path.smoothing_window_s", c.path.window_s, Range{0.0, 10.0});
  c.path.step_m = n.Get("path.step_m", c.path.step_m, Range{1e-4, 1.0});
  c.arm_config = n.Get<std::string>("arm_config", "");
  if (c.arm_config.empty()) c.arm_config = ShippedConfig("haptic_arm.yaml");
  c.remote_config = n.Get<std::string>("remote_config", "");
  if (c.remote_config.empty()) c.remote_config = ShippedConfig("teleop_arm.yaml");
  c.remote = LoadRemoteGeometry(c.remote_config);
  c.rtf_window_s = n.Get("real_time_factor.window_s", c.rtf_window_s, Range{0.05, 60.0});
  c.machine_pause_min_s = n.Get("real_time_factor.machine_pause_min_s", c.machine_pause_min_s, Range{0.002, 1.0});
  // The arm file belongs to tp-haptic-arm (which checks its keys); only its model is read here.
  if (!c.arm_config.empty()) c.arm = LoadVishard7Model(ConfigNode::LoadFile(c.arm_config).Child("model"));
  c.workspace = WorkspaceFromModel(c.arm);
  c.workspace.r_min_m = n.Get("workspace.r_min_m", c.workspace.r_min_m, Range{0.0, 2.0});
  c.workspace.r_max_m = n.Get("workspace.r_max_m", c.workspace.r_max_m, Range{0.01, 3.0});
  c.workspace.z_min_m = n.Get("workspace.z_min_m", c.workspace.z_min_m, Range{-3.0, 3.0});
  c.workspace.z_max_m = n.Get("workspace.z_max_m", c.workspace.z_max_m, Range{-3.0, 3.0});
  c.workspace.x_min_m = n.Get("workspace.x_min_m", c.workspace.x_min_m, Range{-3.0, 3.0});
  c.workspace_margin_m = n.Get("workspace.limit_margin_m", c.workspace_margin_m, Range{0.0, 0.5});
  if (c.workspace.r_min_m >= c.workspace.r_max_m)
    n.Fail("workspace.r_min_m", "must be smaller than workspace.r_max_m");
  if (c.workspace.z_min_m >= c.workspace.z_max_m)
    n.Fail("workspace.z_min_m", "must be smaller than workspace.z_max_m");
  c.max_gap_s = n.Get("max_gap_s", c.max_gap_s, Range{1e-4, 60.0});
  c.hand_max_gap_s = n.Get("hand_error.max_gap_s", c.hand_max_gap_s, Range{1e-4, 10.0});
  c.box.name = n.Get<std::string>("box.name", c.box.name);
  c.box.lift_m = n.Get("box.lift_m", c.box.lift_m, Range{0.001, 2.0});
  c.box.down_m = n.Get("box.down_m", c.box.down_m, Range{0.0, 2.0});
  if (c.box.down_m >= c.box.lift_m) n.Fail("box.down_m", "must be smaller than box.lift_m");
  c.box.goal_radius_m = n.Get("box.goal_radius_m", c.box.goal_radius_m, Range{0.01, 10.0});
  if (n.Has("box.goal_xy")) {
    const auto g = n.GetList("box.goal_xy", {}, 2, Range{-100, 100});
    c.box_goal = Eigen::Vector2d(g[0], g[1]);
  }
  c.room_x_m = n.Get("room.size_x_m", c.room_x_m, Range{0.5, 100.0});
  c.room_y_m = n.Get("room.size_y_m", c.room_y_m, Range{0.5, 100.0});
  c.platform_length_m = n.Get("platform.length_m", c.platform_length_m, Range{0.1, 5.0});
  c.platform_width_m = n.Get("platform.width_m", c.platform_width_m, Range{0.1, 5.0});
  n.CheckAllKeysUsed();
  return c;
}

std::string DetectStrategy(const Session& s) {
  if (s.target.empty()) return s.manifest_strategy.empty() ? "unknown" : s.manifest_strategy;
  size_t workspace = 0;
  for (const auto& t : s.target) workspace += t.strategy == platform_target_t::ARM_WORKSPACE;
  const double share = static_cast<double>(workspace) / static_cast<double>(s.target.size());
  if (share >= 0.95) return "arm_workspace";
  if (share <= 0.05) return "manipulability";
  return "mixed";
}

namespace {

// The part of a session in which the operator drives the system: from the first moment both haptic
// arms follow the operator (no hold flag) on. Before it the stack is starting (estimates jump to
// their first values, arms tare their sensors); those samples would distort every metric.
double ActiveStart(const Session& s) {
  double start = -INFINITY;
  for (int arm : {kLeft, kRight}) {
    double first = INFINITY;
    for (const auto& x : s.handle[arm]) {
      if ((x.flags & haptic_state_t::FLAG_HOLDING) == 0) {
        first = x.t;
        break;
      }
    }
    if (!s.handle[arm].empty()) start = std::max(start, first);
  }
  return std::isfinite(start) ? start : -INFINITY;
}

template <class T>
std::vector<T> From(const std::vector<T>& v, double t0) {
  std::vector<T> out;
  for (const T& x : v)
    if (x.t >= t0) out.push_back(x);
  return out;
}

}  // namespace

Session ActivePart(const Session& session) {
  const double t0 = ActiveStart(session);
  Session s = session;
  s.torso = From(session.torso, t0);
  s.platform = From(FromFirstFix(session.platform), t0);
  s.remote = From(session.remote, t0);
  for (int arm : {kLeft, kRight}) {
    s.handle[arm].clear();
    for (const auto& x : session.handle[arm])  // held arms are not under the operator's control
      if (x.t >= t0 && (x.flags & haptic_state_t::FLAG_HOLDING) == 0) s.handle[arm].push_back(x);
  }
  s.target = From(session.target, t0);
  return s;
}

namespace {

// The stages of ComputeRun, each over the active part of the session; each names what it misses.

// The filtered path of a track (samples with a time t) through the horizontal positions xy(sample).
template <class Sample, class XY>
PathResult TrackPath(const std::vector<Sample>& track, XY xy, const PathFilter& filter) {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> p;
  for (const auto& x : track) {
    t.push_back(x.t);
    p.push_back(xy(x));
  }
  return FilteredPathLength(t, p, filter);
}

// Operator path (distance, duration, speed): the torso track in the horizontal plane.
void OperatorPath(const Session& s, const ReportConfig& c, RunMetrics* r) {
  if (s.torso.empty()) {
    r->missing.push_back(channels::kTrackingOperator);
    return;
  }
  r->operator_path =
      TrackPath(s.torso, [](const auto& x) { return Eigen::Vector2d(x.p_WT.x(), x.p_WT.y()); }, c.path);
  r->distance_m = r->operator_path.length_m;
  r->duration_s = std::isnan(r->operator_path.t_start) ? 0.0
                                                       : r->operator_path.t_end - r->operator_path.t_start;
  r->avg_speed_mps = r->duration_s > 0 ? r->distance_m / r->duration_s : NAN;
}

// Arms: manipulability, workspace limit, wall flag.
void ArmFigures(const Session& s, const ReportConfig& c, RunMetrics* r) {
  std::array<std::vector<double>, 2> times;
  std::array<std::vector<bool>, 2> near;
  for (int arm : {kLeft, kRight}) {
    const auto& h = s.handle[arm];
    if (h.empty()) {
      r->missing.push_back(channels::HapticState(arm == kLeft ? "LEFT" : "RIGHT"));
      continue;
    }
    std::vector<double> m;
    std::vector<bool> wall;
    for (const auto& x : h) {
      times[arm].push_back(x.t);
      m.push_back(x.manipulability);
      near[arm].push_back(DistanceToWorkspaceBoundary(c.workspace, x.p_NE_N) < c.workspace_margin_m);
      wall.push_back((x.flags & haptic_state_t::FLAG_WORKSPACE_WALL) != 0);
    }
    r->manipulability[arm] = TimeWeightedStats(times[arm], m, c.max_gap_s);
    r->workspace_limit_fraction_by_arm[arm] = TimeFraction(times[arm], near[arm], c.max_gap_s);
    r->workspace_wall_flag_fraction[arm] = TimeFraction(times[arm], wall, c.max_gap_s);
  }
  r->workspace_limit_fraction =
      EitherTimeFraction(times[kLeft], near[kLeft], times[kRight], near[kRight], c.max_gap_s);
}

// Platform: top speed and distance.
void PlatformFigures(const Session& s, const ReportConfig& c, RunMetrics* r) {
  if (s.platform.empty()) {
    r->missing.push_back(channels::kPlatformState);
    return;
  }
  r->platform_speed_max_mps = 0;
  for (const auto& x : s.platform)
    r->platform_speed_max_mps = std::max(r->platform_speed_max_mps, std::hypot(x.vx, x.vy));
  r->platform_distance_m =
      TrackPath(s.platform, [](const auto& x) { return Eigen::Vector2d(x.x, x.y); }, c.path).length_m;
}

// Remote side: base path, hands vs handles, the box (goal from the config, else the scenario).
void RemoteFigures(const Session& s, const ReportConfig& c, const ScenarioPath* scenario, RunMetrics* r) {
  if (s.remote.empty()) {
    r->missing.push_back(channels::kRemoteState);
    return;
  }
  r->remote_base_distance_m =
      TrackPath(s.remote, [](const auto& x) { return Eigen::Vector2d(x.base_x, x.base_y); }, c.path).length_m;
  for (int arm : {kLeft, kRight})
    r->hand_error[arm] = HandError(s.remote, s.handle[arm], s.arm_command[arm], arm, c.hand_max_gap_s);
  std::optional<Eigen::Vector2d> goal = c.box_goal;
  if (!goal && scenario) goal = scenario->goal;
  r->box = EvaluateBox(s.remote, c.box, goal);
  for (int arm : {kLeft, kRight}) {
    r->hand_error_parts[arm] = BreakDownHandError(s.remote, s.handle[arm], s.arm_command[arm], s.platform,
                                                  c.remote, arm, c.hand_max_gap_s);
  }
  const std::vector<MachinePause> pauses =
      FindMachinePauses(s.remote, LoopStreamTimes(s), c.machine_pause_min_s, c.max_gap_s);
  r->real_time = ComputeRealTimeFactor(s.remote, c.rtf_window_s, c.max_gap_s, pauses);
  r->grasp = EvaluateGrasp(s.remote, s.arm_command, c.max_gap_s);
  if (!r->box.found) r->missing.push_back(std::string(channels::kRemoteState) + " object '" + c.box.name + "'");
}

// The last heartbeat of each process.
void ProcessFigures(const Session& s, RunMetrics* r) {
  if (s.last_heartbeat.empty()) r->missing.push_back(channels::kHeartbeat);
  for (const auto& [name, hb] : s.last_heartbeat) {
    ProcessStats p;
    p.process = name;
    p.state = hb.state;
    p.status = hb.status;
    p.period_target_s = hb.period_target_s;
    p.period_p50_s = hb.period_p50_s;
    p.period_p99_s = hb.period_p99_s;
    p.period_max_s = hb.period_max_s;
    p.cycles = hb.cycles;
    p.overruns = hb.overruns;
    p.rx_rejected = hb.rx_rejected;
    p.rx_lost = hb.rx_lost;
    r->processes.push_back(p);
  }
}

}  // namespace

RunMetrics ComputeRun(const Session& session, const ReportConfig& c, const ScenarioPath* scenario) {
  const Session s = ActivePart(session);  // everything below looks at the active part only
  RunMetrics r;
  r.strategy = DetectStrategy(s);
  r.scenario = scenario ? scenario->name : s.manifest_scenario;
  r.source = s.log_path;
  r.log_duration_s = s.log_duration_s;
  r.log_truncated = s.truncated;
  r.inputs = s.channels;
  OperatorPath(s, c, &r);
  ArmFigures(s, c, &r);
  PlatformFigures(s, c, &r);
  RemoteFigures(s, c, scenario, &r);
  r.waiting = EvaluateWaiting(s.torso, s.platform, s.truth, c.max_gap_s);
  // Passivity of each arm's channel: both ledgers are whole in the active part.
  for (int arm : {kLeft, kRight}) {
    r.passivity[arm] = ComputePassivity(s.operator_energy[arm], s.remote_energy[arm], c.max_gap_s);
    if (s.remote_energy[arm].empty()) r.missing.push_back(channels::RemoteWrench(arm == kLeft ? "LEFT" : "RIGHT"));
  }
  ProcessFigures(s, &r);
  return r;
}

namespace {

// report.json's `passivity` key: each figure per arm.
Json PassivityJson(const std::array<PassivityFigures, 2>& p) {
  using F = double PassivityFigures::*;
  const std::pair<const char*, F> keys[] = {
      {"dissipated_operator_J", &PassivityFigures::dissipated_operator_J},
      {"dissipated_remote_J", &PassivityFigures::dissipated_remote_J},
      {"lowest_channel_energy_J", &PassivityFigures::lowest_channel_energy_J},
      {"active_fraction_operator", &PassivityFigures::active_fraction_operator},
      {"active_fraction_remote", &PassivityFigures::active_fraction_remote},
      {"drift_max_m", &PassivityFigures::drift_max_m},
  };
  Json j = Json::object();
  for (const auto& [key, field] : keys) j[key] = PerArm(p[kLeft].*field, p[kRight].*field);
  return j;
}

const char* StateName(int state) {
  switch (state) {
    case heartbeat_t::STARTING: return "STARTING";
    case heartbeat_t::RUNNING: return "RUNNING";
    case heartbeat_t::SAFE_STOP: return "SAFE_STOP";
    case heartbeat_t::ESTOPPED: return "ESTOPPED";
    case heartbeat_t::FAULT: return "FAULT";
    case heartbeat_t::HOLD: return "HOLD";
    default: return "UNKNOWN";
  }
}

// report.json's `box`: what happened to the box.
Json BoxJson(const BoxResult& b) {
  Json box = Json::object();
  box["found"] = b.found;
  box["lifted"] = b.lifted;
  box["drops"] = b.drops;
  box["first_drop_time_s"] = NumberOrNull(b.first_drop_time_s);
  box["reason"] = b.reason;
  box["rest_height_m"] = NumberOrNull(b.rest_height_m);
  box["final_height_m"] = NumberOrNull(b.final_height_m);
  box["final_goal_distance_m"] = NumberOrNull(b.final_goal_distance_m);
  return box;
}

// report.json's `processes`: the last heartbeat of each, by name.
Json ProcessesJson(const std::vector<ProcessStats>& processes) {
  Json procs = Json::object();
  for (const auto& p : processes) {
    Json q = Json::object();
    q["state"] = StateName(p.state);
    q["status"] = p.status;
    q["period_target_s"] = NumberOrNull(p.period_target_s);
    q["period_p50_s"] = NumberOrNull(p.period_p50_s);
    q["period_p99_s"] = NumberOrNull(p.period_p99_s);
    q["period_max_s"] = NumberOrNull(p.period_max_s);
    q["cycles"] = p.cycles;
    q["overruns"] = p.overruns;
    q["rx_rejected"] = p.rx_rejected;
    q["rx_lost"] = p.rx_lost;
    procs[p.process] = q;
  }
  return procs;
}

}  // namespace

Json ToJson(const RunMetrics& r) {
  Json j = Json::object();
  j["strategy"] = r.strategy;
  j["scenario"] = r.scenario;
  j["source"] = r.source;
  j["distance_m"] = NumberOrNull(r.distance_m);
  j["duration_s"] = NumberOrNull(r.duration_s);
  j["avg_speed_mps"] = NumberOrNull(r.avg_speed_mps);
  j["manipulability_min"] = PerArm(r.manipulability[kLeft].min, r.manipulability[kRight].min);
  j["manipulability_mean"] = PerArm(r.manipulability[kLeft].mean, r.manipulability[kRight].mean);
  j["workspace_limit_fraction"] = NumberOrNull(r.workspace_limit_fraction);
  j["workspace_limit_fraction_by_arm"] =
      PerArm(r.workspace_limit_fraction_by_arm[kLeft], r.workspace_limit_fraction_by_arm[kRight]);
  j["workspace_wall_flag_fraction"] =
      PerArm(r.workspace_wall_flag_fraction[kLeft], r.workspace_wall_flag_fraction[kRight]);
  j["platform_speed_max_mps"] = NumberOrNull(r.platform_speed_max_mps);
  j["platform_distance_m"] = NumberOrNull(r.platform_distance_m);
  j["remote_base_distance_m"] = NumberOrNull(r.remote_base_distance_m);
  j["remote_hand_error_rms_m"] = PerArm(r.hand_error[kLeft].rms_m, r.hand_error[kRight].rms_m);
  j["remote_hand_error_max_m"] = PerArm(r.hand_error[kLeft].max_m, r.hand_error[kRight].max_m);
  j["box_dropped"] = r.box.found ? Json(r.box.dropped) : Json();
  j["box"] = BoxJson(r.box);
  j["hand_error_breakdown"] = ToJson(r.hand_error_parts);
  j["real_time_factor"] = ToJson(r.real_time);
  j["grasp"] = ToJson(r.grasp);
  j["waiting"] = ToJson(r.waiting);
  j["passivity"] = PassivityJson(r.passivity);

  j["processes"] = ProcessesJson(r.processes);

  Json inputs = Json::object();
  for (const auto& [channel, count] : r.inputs) {
    Json q = Json::object();
    q["accepted"] = count.accepted;
    q["rejected"] = count.rejected;
    if (!count.last_reject_reason.empty()) q["last_reject_reason"] = count.last_reject_reason;
    inputs[channel] = q;
  }
  j["inputs"] = inputs;
  Json missing = Json::array();
  for (const auto& m : r.missing) missing.push_back(m);
  j["missing"] = missing;
  j["log_duration_s"] = r.log_duration_s;
  j["log_truncated"] = r.log_truncated;
  return j;
}

Json MakeReport(const std::vector<Json>& runs) {
  Json report = Json::object();
  report["runs"] = runs;
  return report;
}

Json MergeReports(const std::vector<Json>& reports) {
  std::vector<Json> runs;
  for (const Json& r : reports) {
    const Json* list = Find(r, "runs");
    if (!list || !list->is_array()) throw JsonError("not a tp-report report (no 'runs' list)");
    for (const Json& run : (*list)) runs.push_back(run);
  }
  return MakeReport(runs);
}

namespace {

std::string Num(const Json* v, int decimals) {
  if (!v || v->is_null()) return "-";
  if (v->is_boolean()) return v->get<bool>() ? "true" : "false";
  if (v->is_string()) return v->get<std::string>();
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v->get<double>());
  return buf;
}

// A key of the run, or of an object in it with "outer.inner".
const Json* FindKey(const Json& run, const std::string& key) {
  const size_t dot = key.find('.');
  if (dot == std::string::npos) return Find(run, key);
  const Json* outer = Find(run, key.substr(0, dot));
  return outer && outer->is_object() ? Find(*outer, key.substr(dot + 1)) : nullptr;
}

// "left / right" of a per-arm key: {"left": x, "right": y} at `key`, or, for "outer.inner",
// also {"left": {"inner": x}, "right": {"inner": y}} at `outer`.
std::string ArmPair(const Json& run, const std::string& key, int decimals) {
  if (const Json* v = FindKey(run, key); v && v->is_object())
    return Num(Find(*v, "left"), decimals) + " / " + Num(Find(*v, "right"), decimals);
  const size_t dot = key.find('.');
  if (dot == std::string::npos) return "-";
  const std::string inner = key.substr(dot + 1);
  const Json* outer = Find(run, key.substr(0, dot));
  if (!outer || !outer->is_object()) return "-";
  auto side = [&](const char* name) {
    const Json* s = Find(*outer, name);
    return s && s->is_object() ? Find(*s, inner) : nullptr;
  };
  return Num(side("left"), decimals) + " / " + Num(side("right"), decimals);
}

std::string Table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width;
  for (const auto& row : rows) {
    if (width.size() < row.size()) width.resize(row.size(), 0);
    for (size_t k = 0; k < row.size(); ++k) width[k] = std::max(width[k], row[k].size());
  }
  std::ostringstream os;
  for (const auto& row : rows) {
    std::string line;
    for (size_t k = 0; k < row.size(); ++k) {
      line += row[k];
      if (k + 1 < row.size()) line += std::string(width[k] - row[k].size() + 3, ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    os << line << "\n";
  }
  return os.str();
}

std::string Ms(const Json& proc, const char* key) {
  const Json* v = Find(proc, key);
  if (!v || !v->is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v->get<double>() * 1e3);
  return buf;
}

}  // namespace

namespace {

// One row of the runs table: a key of report.json, with the paper's figure beside it.
struct Row {
  const char* label;
  const char* key;
  int decimals;
  bool per_arm;
  const char* paper;
};
const Row kRunRows[] = {
    {"scenario", "scenario", 0, false, ""},
    {"distance_m", "distance_m", 2, false, "21.2 / 16.0"},
    {"duration_s", "duration_s", 1, false, "74 / 81"},
    {"avg_speed_mps", "avg_speed_mps", 3, false, "0.29 / 0.20 (0.2-0.29)"},
    {"manipulability_min_mps (L / R)", "manipulability_min", 3, true, ""},
    {"manipulability_mean_mps (L / R)", "manipulability_mean", 3, true, ""},
    {"workspace_limit_fraction", "workspace_limit_fraction", 3, false, ""},
    {"workspace_wall_flag_fraction (L / R)", "workspace_wall_flag_fraction", 3, true, ""},
    {"platform_speed_max_mps", "platform_speed_max_mps", 3, false, ""},
    {"platform_distance_m", "platform_distance_m", 2, false, ""},
    {"remote_hand_error_rms_m (L / R)", "remote_hand_error_rms_m", 4, true, ""},
    {"remote_hand_error_max_m (L / R)", "remote_hand_error_max_m", 4, true, ""},
    {"  of it, delay rms [m] (L / R)", "hand_error_breakdown.delay_rms_m", 4, true, ""},
    {"  of it, command rms [m] (L / R)", "hand_error_breakdown.command_rms_m", 4, true, ""},
    {"  of it, arm tracking rms [m] (L / R)", "hand_error_breakdown.tracking_rms_m", 4, true, ""},
    {"  remote base lag at the hand rms [m] (L / R)", "hand_error_breakdown.base_lag_rms_m", 4, true, ""},
    {"box_dropped", "box_dropped", 0, false, "false (not dropped)"},
    {"grasp slips (L / R)", "grasp.slips", 0, true, ""},
    {"squeeze max [N]", "grasp.squeeze_max_n", 0, false, ""},
    {"simulation real-time factor, worst 1 s", "real_time_factor.worst", 3, false, ""},
    {"  ... of the seconds without a machine pause", "real_time_factor.worst_without_pauses", 3, false, ""},
    {"  machine pauses (all streams silent), count", "real_time_factor.machine_pauses", 0, false, ""},
    {"  machine pauses, longest [s]", "real_time_factor.machine_pause_longest_s", 3, false, ""},
    {"longest platform stop while walking [s]", "waiting.longest_platform_stop_s", 2, false, ""},
    {"walk time over the operator's own", "waiting.walk_excess_fraction", 3, false, ""},
    {"passivity: dissipated operator side [J] (L / R)", "passivity.dissipated_operator_J", 3, true, ""},
    {"passivity: dissipated remote side [J] (L / R)", "passivity.dissipated_remote_J", 3, true, ""},
    {"passivity: lowest channel energy [J] (L / R)", "passivity.lowest_channel_energy_J", 3, true, ""},
};

// The runs table: a column per run (headed by its strategy) and the paper's figures.
std::vector<std::vector<std::string>> RunRows(const Json& runs) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> head{"key"};
  for (const Json& run : runs) head.push_back(Num(Find(run, "strategy"), 0));
  head.push_back("paper (unexperienced / experienced)");
  rows.push_back(head);
  for (const Row& row : kRunRows) {
    std::vector<std::string> line{row.label};
    for (const Json& run : runs)
      line.push_back(row.per_arm ? ArmPair(run, row.key, row.decimals) : Num(FindKey(run, row.key), row.decimals));
    line.push_back(row.paper);
    rows.push_back(line);
  }
  return rows;
}

// The processes table: a row per process of each run; empty when no run has one.
std::vector<std::vector<std::string>> ProcessRows(const Json& runs) {
  std::vector<std::vector<std::string>> procs{
      {"run", "process", "state", "period p50 [ms]", "p99 [ms]", "max [ms]", "overruns", "rejected", "lost"}};
  for (const Json& run : runs) {
    const Json* ps = Find(run, "processes");
    if (!ps || !ps->is_object()) continue;
    for (const auto& [name, p] : ps->items()) {
      procs.push_back({Num(Find(run, "strategy"), 0), name, Num(Find(p, "state"), 0), Ms(p, "period_p50_s"),
                       Ms(p, "period_p99_s"), Ms(p, "period_max_s"), Num(Find(p, "overruns"), 0),
                       Num(Find(p, "rx_rejected"), 0), Num(Find(p, "rx_lost"), 0)});
    }
  }
  if (procs.size() > 1) return procs;
  return {};
}

}  // namespace

SummaryTables MakeSummaryTables(const Json& report) {
  SummaryTables t;
  const auto& runs = report.at("runs");
  t.runs = RunRows(runs);
  t.processes = ProcessRows(runs);
  std::vector<std::string>& notes = t.notes;
  for (const Json& run : runs) {
    const Json* missing = Find(run, "missing");
    if (!missing || !missing->is_array() || (*missing).empty()) continue;
    std::string line = Num(Find(run, "strategy"), 0) + ": not in the log:";
    for (const Json& m : (*missing)) line += " " + m.get<std::string>();
    notes.push_back(line);
  }
  return t;
}

std::string FormatSummary(const Json& report) {
  const SummaryTables t = MakeSummaryTables(report);
  std::string out = Table(t.runs);
  if (!t.processes.empty()) out += "\n" + Table(t.processes);
  if (!t.notes.empty()) {
    out += "\n";
    for (const auto& n : t.notes) out += n + "\n";
  }
  return out;
}

}  // namespace tp::report
