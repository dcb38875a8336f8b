#include "tools/report/pictures.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

namespace tp::report {

RoomView MakeRoomView(const ReportConfig& c) {
  RoomView v;
  v.size_x_m = c.room_x_m;
  v.size_y_m = c.room_y_m;
  v.px_per_m = std::max(40.0, 750.0 / std::max(c.room_x_m, c.room_y_m));
  return v;
}

SceneStyle MakeSceneStyle(const ReportConfig& c, const Session* s) {
  SceneStyle style;
  style.workspace = c.workspace;
  style.platform_length_m = c.platform_length_m;
  style.platform_width_m = c.platform_width_m;
  style.box_name = c.box.name;
  style.r_opt_m = ComputeManipulabilityOptimum(c.arm).r_opt;
  // The arm reports the r_opt it computed from its own limits; prefer that when present.
  if (s) {
    for (const auto& h : s->handle)
      if (!h.empty() && h.back().r_opt > 0) style.r_opt_m = h.back().r_opt;
  }
  return style;
}

namespace {

// Positions decimated to >= 1 cm steps (no smoothing): a light polyline of a smooth estimate.
template <class T, class F>
std::vector<Eigen::Vector2d> Trail(const std::vector<T>& samples, F xy) {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> p;
  for (const auto& s : samples) {
    t.push_back(s.t);
    p.push_back(xy(s));
  }
  return FilteredPathLength(t, p, PathFilter{0.0, 0.01}).points;
}

}  // namespace

SceneState FinalScene(const RunInput& run) {
  SceneState s;
  const Session& x = *run.session;
  if (run.scenario) s.path = run.scenario->path;
  if (!x.torso.empty()) s.torso = x.torso.back();
  if (!x.platform.empty()) s.platform = x.platform.back();
  if (!x.target.empty()) s.target = x.target.back();
  for (int arm : {kLeft, kRight})
    if (!x.handle[arm].empty()) s.handle[arm] = x.handle[arm].back();
  if (!x.remote.empty()) s.remote = x.remote.back();
  s.operator_trail = run.metrics->operator_path.points;
  s.platform_trail = Trail(x.platform, [](const PlatformSample& p) { return Eigen::Vector2d(p.x, p.y); });
  s.remote_trail = Trail(x.remote, [](const RemoteSample& r) { return Eigen::Vector2d(r.base_x, r.base_y); });
  return s;
}

cv::Mat TrajectoryPicture(const std::vector<RunInput>& runs, const ReportConfig& config) {
  const RoomView view = MakeRoomView(config);
  std::vector<TrajectoryPanel> panels;
  SceneStyle style = MakeSceneStyle(config, runs.empty() ? nullptr : runs.front().session);
  style.pose_opacity = 0.55;  // the final poses under the path and the trails, which stay readable
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunMetrics& m = *runs[i].metrics;
    char title[200];
    std::snprintf(title, sizeof title, "%s%s: %s, %.2f m in %.1f s (%.3f m/s)",
                  runs.size() > 1 ? (std::string(1, static_cast<char>('a' + i)) + ") ").c_str() : "",
                  m.strategy.c_str(), m.scenario.empty() ? "no scenario" : m.scenario.c_str(), m.distance_m,
                  m.duration_s, m.avg_speed_mps);
    TrajectoryPanel panel{title, FinalScene(runs[i])};
    if (!runs[i].scenario || runs[i].scenario->path.empty())
      style.footer = runs[i].scenario ? runs[i].scenario->note : "no --scenario given: no path drawn";
    panels.push_back(std::move(panel));
  }
  return RenderTrajectory(panels, view, style);
}

cv::Mat ManipulabilityPicture(const std::vector<RunInput>& runs) {
  std::vector<cv::Mat> plots;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Session& s = *runs[i].session;
    PlotSpec spec;
    spec.title = "Manipulability of both arms (eq. 16): " + runs[i].metrics->strategy +
                 (runs[i].metrics->scenario.empty() ? "" : ", " + runs[i].metrics->scenario);
    spec.x_label = "time [s]";
    spec.y_label = "sigma_m [m/s]";
    for (int arm : {kLeft, kRight}) {
      PlotSeries series;
      series.label = std::string(ArmName(arm)) + " arm";
      series.colour = arm == kLeft ? color::kLeft : color::kRight;
      for (const auto& h : s.handle[arm]) {
        series.x.push_back(h.t);
        series.y.push_back(h.manipulability);
      }
      spec.series.push_back(std::move(series));
    }
    plots.push_back(RenderPlot(spec));
  }
  if (plots.empty()) {
    PlotSpec empty;
    empty.title = "no runs";
    plots.push_back(RenderPlot(empty));
  }
  return StackVertically(plots);
}

cv::Mat ManipulabilityMapPicture(const ReportConfig& config) {
  return RenderManipulabilityMap(config.arm, config.workspace);
}

namespace {

PlotSeries Series(const std::string& label, const cv::Scalar& colour, const std::vector<double>& x,
                  const std::vector<double>& y, bool dashed = false) {
  return PlotSeries{label, x, y, colour, dashed};
}

// The two plots of one arm of one run, side by side.
cv::Mat PassivityRow(const RunInput& run, int arm) {
  const Session& s = *run.session;
  const PassivitySeries e = MakePassivitySeries(s.operator_energy[arm], s.remote_energy[arm]);
  std::string what = run.metrics->strategy + ", " + ArmName(arm) + " arm";
  if (s.remote_energy[arm].empty()) what += " (no REMOTE_*_WRENCH)";
  if (s.operator_energy[arm].empty()) what += " (no HAPTIC_*_STATE)";
  PlotSpec observed;
  observed.size = cv::Size(760, 330);
  observed.title = "Channel energy observed: " + what;
  observed.x_label = "time [s]";
  observed.y_label = "E [J]";
  observed.series = {Series("operator side: in_remote - out_operator", color::kOperator, e.t_operator,
                            e.operator_observed_J),
                     Series("remote side: in_operator - out_remote", color::kRemoteBase, e.t_remote,
                            e.remote_observed_J),
                     Series("channel: in - out of both", color::kText, e.t_operator, e.channel_J, true)};
  PlotSpec dissipated = observed;
  dissipated.title = "Dissipated by the passivity controllers: " + what;
  dissipated.series = {
      Series("operator side (impedance)", color::kOperator, e.t_operator, e.operator_dissipated_J),
      Series("remote side (admittance)", color::kRemoteBase, e.t_remote, e.remote_dissipated_J)};
  cv::Mat row;
  cv::hconcat(RenderPlot(observed), RenderPlot(dissipated), row);
  return row;
}

}  // namespace

cv::Mat PassivityPicture(const std::vector<RunInput>& runs) {
  std::vector<cv::Mat> rows;
  for (const RunInput& run : runs)
    for (int arm : {kLeft, kRight}) rows.push_back(PassivityRow(run, arm));
  if (rows.empty()) {
    PlotSpec empty;
    empty.title = "no runs";
    rows.push_back(RenderPlot(empty));
  }
  return StackVertically(rows);
}

std::vector<std::string> WritePictures(const std::vector<RunInput>& runs, const ReportConfig& config,
                                       const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  const std::pair<const char*, cv::Mat> pictures[] = {
      {"trajectory.png", TrajectoryPicture(runs, config)},
      {"manipulability.png", ManipulabilityPicture(runs)},
      {"manipulability_map.png", ManipulabilityMapPicture(config)},
      {"passivity.png", PassivityPicture(runs)},
  };
  std::vector<std::string> written;
  for (const auto& [name, img] : pictures) {
    const std::string path = (std::filesystem::path(out_dir) / name).string();
    if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
    written.push_back(path);
  }
  return written;
}

}  // namespace tp::report
