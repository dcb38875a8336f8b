#pragma once
// tp-report: a recorded session -> the numbers of the paper's section 5 experiment and more
// (report.json, summary table). Definitions of every key are in tools/report/README.md.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "tools/report/fidelity.hpp"
#include "tools/report/json.hpp"
#include "tools/report/metrics.hpp"
#include "tools/report/passivity.hpp"
#include "tools/report/scenario.hpp"
#include "tools/report/session.hpp"

namespace tp::report {

struct ReportConfig {
  PathFilter path;                 // operator path length
  Vishard7Model arm;               // the arm model (config/haptic_arm.yaml `model:`): map, r_opt
  std::string arm_config;          // the file it came from ("" for the built-in defaults)
  ArmWorkspace workspace = WorkspaceFromModel(Vishard7Model{});  // workspace-limit metric
  double workspace_margin_m = 0.02;  // "within 2 cm of its workspace boundary"
  double max_gap_s = 0.2;          // longer gaps in a stream count as no data
  double hand_max_gap_s = 0.1;     // largest handle-sample gap to interpolate across for the hand error
  BoxConfig box;
  std::string remote_config;       // the teleop-arm config giving the remote robot and site offset
  RemoteGeometry remote;           // hand error breakdown: from remote_config
  double rtf_window_s = 1.0;       // real-time factor window [s]
  double machine_pause_min_s = 0.01;  // all loop streams silent this long: a machine pause [s]
  std::optional<Eigen::Vector2d> box_goal;  // overrides the scenario's goal
  double room_x_m = 5.0, room_y_m = 5.0;    // the room, centred on W's origin (drawing)
  double platform_length_m = 0.9, platform_width_m = 0.7;  // footprint along x_P, y_P (drawing)
};

// Reads a report config section (every key optional, range-checked; unknown keys are errors).
// The arm model comes from `arm_config` (a haptic-arm config file, its `model:` section), by default
// $TP_ROOT/config/haptic_arm.yaml when that exists, else the model's built-in defaults; the
// workspace follows from the model unless `workspace.*` keys override it.
ReportConfig LoadReportConfig(const ConfigNode& node);

struct ProcessStats {
  std::string process;
  int state = 0;                   // heartbeat_t::STARTING .. FAULT
  std::string status;
  double period_target_s = NAN, period_p50_s = NAN, period_p99_s = NAN, period_max_s = NAN;
  int64_t cycles = 0, overruns = 0, rx_rejected = 0, rx_lost = 0;
};

struct RunMetrics {
  std::string strategy;            // manipulability | arm_workspace | mixed | unknown
  std::string scenario;
  std::string source;              // the log read
  double distance_m = NAN, duration_s = NAN, avg_speed_mps = NAN;
  std::array<SignalStats, 2> manipulability;   // [left, right]
  double workspace_limit_fraction = NAN;       // either handle within the margin of its boundary
  std::array<double, 2> workspace_limit_fraction_by_arm{NAN, NAN};
  std::array<double, 2> workspace_wall_flag_fraction{NAN, NAN};  // FLAG_WORKSPACE_WALL set
  double platform_speed_max_mps = NAN;
  double platform_distance_m = NAN;
  double remote_base_distance_m = NAN;
  std::array<ErrorStats, 2> hand_error;
  BoxResult box;
  std::array<HandErrorBreakdown, 2> hand_error_parts;
  RealTimeFactor real_time;
  GraspFigures grasp;
  WaitFigures waiting;
  std::array<PassivityFigures, 2> passivity;   // per arm, of the whole log (tools/report/passivity.hpp)
  std::vector<ProcessStats> processes;
  std::map<std::string, ChannelCount> inputs;
  std::vector<std::string> missing;            // inputs the log did not have (their keys are null)
  double log_duration_s = 0;
  bool log_truncated = false;
  PathResult operator_path;                    // decimated torso track (for the pictures)
};

// The strategy the session ran: the PLATFORM_TARGET strategy held for >= 95 % of its samples, else
// "mixed"; without targets the manifest's `strategy`, else "unknown".
std::string DetectStrategy(const Session& s);

// Evaluates one session. `scenario` may be null (no goal unless config.box_goal is set).
// The part of a session in which the operator drives the system: from the first moment both haptic
// arms follow the operator on; handle samples while an arm holds and platform samples before its
// estimate's first tracked pose (FromFirstFix) are left out. Metrics and pictures
// use it, so start-up (estimates jumping to their first values, sensor taring) distorts neither.
Session ActivePart(const Session& s);

// Metrics of one run (of its ActivePart).
RunMetrics ComputeRun(const Session& s, const ReportConfig& config, const ScenarioPath* scenario);

Json ToJson(const RunMetrics& run);
// {"runs": [...]}.
Json MakeReport(const std::vector<Json>& runs);
// Concatenates the runs of several reports (as written by tp-report). Throws JsonError when one is
// not a report.
Json MergeReports(const std::vector<Json>& reports);

// The summary as tables of cells (first row: the header): every run side by side with the paper's
// reference values; the loop statistics of each process (empty when no run has any); notes.
struct SummaryTables {
  std::vector<std::vector<std::string>> runs;
  std::vector<std::vector<std::string>> processes;
  std::vector<std::string> notes;
};
SummaryTables MakeSummaryTables(const Json& report);

// The summary tables as text, columns aligned.
std::string FormatSummary(const Json& report);

}  // namespace tp::report
