// tp-report: evaluates recorded sessions (report.json, summary table, PNG pictures), merges reports,
// or shows the running system live (--live). See tools/report/README.md.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/config/config.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "tools/hmd_view/session_video.hpp"
#include "tools/report/html.hpp"
#include "tools/report/live.hpp"
#include "tools/report/pictures.hpp"
#include "tools/report/report.hpp"

namespace fs = std::filesystem;
using namespace tp::report;

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

// The scenario named in a session's manifest (a path, or a name in config/scenarios/), if it exists.
std::optional<std::string> ScenarioFileFor(const std::string& name) {
  if (name.empty()) return std::nullopt;
  try {
    return tp::ResolveNamedFile(name, "scenarios");
  } catch (const tp::ConfigError&) {
    return std::nullopt;
  }
}

struct Options {
  std::vector<std::string> inputs, strategies;
  std::string out_dir, scenario_file, config_file;
  bool json_only = false, merge = false, live = false, video = false;
  double live_rate_hz = 20.0, live_seconds = 0.0;
};

void AddOptions(CLI::App& app, Options* o) {
  app.add_option("inputs", o->inputs,
                 "session folders or .lcm logs, one run each (with --merge: report.json files)");
  app.add_option("--out", o->out_dir, "output folder (default: the session folder, or the log's folder)");
  app.add_option("--scenario", o->scenario_file,
                 "scenario (a name in config/scenarios/ or a file) whose path is drawn and whose end "
                 "is the box goal");
  app.add_option("--config", o->config_file, "report configuration YAML (see tools/report/report.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--strategy", o->strategies, "label of each run (default: from PLATFORM_TARGET or the manifest)");
  app.add_flag("--json-only", o->json_only, "write only report.json (no pictures) and print it instead of the table");
  app.add_flag("--merge", o->merge, "merge the runs of several report.json files into --out/report.json");
  app.add_flag("--video", o->video,
               "also render what the operator saw (tp-hmd-view, config/hmd_view.yaml) into --out/head_view.mp4, "
               "its middle frame head_view.png among the pictures");
  app.add_flag("--live", o->live, "live top-down view of the running system (needs a display)");
  app.add_option("--live-rate", o->live_rate_hz, "live view refresh rate [Hz]")->check(CLI::Range(1.0, 100.0));
  app.add_option("--live-seconds", o->live_seconds, "close the live view after this long [s] (0: never)")
      ->check(CLI::Range(0.0, 1e6));
}

// tp-report --live: the top-down view of the running system until closed or --live-seconds.
int RunLive(const Options& o, const tp::CommonOptions& common, const ReportConfig& config,
            const std::optional<ScenarioPath>& scenario) {
  std::string why;
  if (!tp::report::DisplayAvailable(&why)) throw std::runtime_error("tp-report --live: " + why);
  auto bus = tp::MakeLcmBus(common.lcm_url);
  LiveView view(*bus, config, scenario.value_or(ScenarioPath{}));
  tp::BusThread thread(*bus);
  RunLiveWindow(view, o.live_rate_hz, o.live_seconds);
  return 0;
}

// tp-report --merge: the runs of several report.json files into one report.json and a page that
// embeds the pictures and shows the manifest found beside each merged report.
int Merge(const Options& o) {
  std::vector<Json> reports;
  for (const auto& in : o.inputs) {
    try {
      reports.push_back(ParseJson(ReadFile(in)));
    } catch (const JsonError& e) {
      throw std::runtime_error(in + ": " + e.what());
    }
  }
  const Json merged = MergeReports(reports);
  const std::string dir = o.out_dir.empty() ? "." : o.out_dir;
  fs::create_directories(dir);
  WriteFile((fs::path(dir) / "report.json").string(), merged.dump(2) + "\n");
  std::vector<std::string> pictures;
  std::vector<HtmlSection> settings;
  for (const auto& in : o.inputs) {
    const fs::path parent = fs::path(in).parent_path();
    const fs::path folder = parent.empty() ? fs::path(".") : parent;
    std::vector<std::string> pngs;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (e.path().extension() == ".png") pngs.push_back(e.path().string());
    std::sort(pngs.begin(), pngs.end());
    pictures.insert(pictures.end(), pngs.begin(), pngs.end());
    const std::string manifest = (folder / "manifest.yaml").string();
    if (fs::is_regular_file(manifest, ec)) settings.push_back({manifest, ReadFile(manifest)});
  }
  WriteFile((fs::path(dir) / "report.html").string(), FormatHtml(merged, pictures, settings));
  std::cout << (o.json_only ? merged.dump(2) + "\n" : FormatSummary(merged));
  return 0;
}

// The sessions evaluated, each with its scenario (--scenario, else the manifest's) and metrics.
struct Runs {
  std::vector<Session> sessions;
  std::vector<std::optional<ScenarioPath>> scenarios;
  std::vector<RunMetrics> metrics;
};

Runs LoadRuns(const Options& o, const ReportConfig& config, const std::optional<ScenarioPath>& scenario) {
  Runs r;
  r.sessions.reserve(o.inputs.size());
  for (size_t i = 0; i < o.inputs.size(); ++i) {
    r.sessions.push_back(LoadSession(o.inputs[i]));
    const Session& s = r.sessions.back();
    if (s.truncated) spdlog::warn("{}: the log ends in a partial event (recorder killed?)", s.log_path);
    std::optional<ScenarioPath> sc = scenario;
    if (!sc) {
      if (auto file = ScenarioFileFor(s.manifest_scenario)) {
        sc = LoadScenarioPath(*file);
        if (!sc->note.empty()) spdlog::warn("{}", sc->note);
      }
    }
    r.scenarios.push_back(sc);
  }
  for (size_t i = 0; i < r.sessions.size(); ++i) {
    r.metrics.push_back(ComputeRun(r.sessions[i], config, r.scenarios[i] ? &*r.scenarios[i] : nullptr));
    if (!o.strategies.empty()) r.metrics.back().strategy = o.strategies[i];
  }
  return r;
}

// report.json's content: each run's metrics with the notes on its scenario.
Json MakeRunsReport(const Runs& r) {
  std::vector<Json> runs;
  for (size_t i = 0; i < r.metrics.size(); ++i) {
    Json run = ToJson(r.metrics[i]);
    Json notes = Json::array();
    if (!r.scenarios[i]) notes.push_back("no scenario file: no path drawn, no box goal");
    else if (!r.scenarios[i]->note.empty()) notes.push_back(r.scenarios[i]->note);
    run["notes"] = notes;
    runs.push_back(run);
  }
  return MakeReport(runs);
}

// --out, else the first session's folder (or its log's folder), else ".".
std::string OutputDir(const Options& o, const Runs& r) {
  std::string dir = o.out_dir;
  if (dir.empty()) {
    const Session& first = r.sessions.front();
    dir = first.folder.empty() ? fs::path(first.log_path).parent_path().string() : first.folder;
    if (dir.empty()) dir = ".";
  }
  return dir;
}

// --video: what the operator saw in each session into dir/head_view[_<strategy>].mp4 and .png;
// returns the .png files.
std::vector<std::string> WriteVideos(const Options& o, const Runs& r, const std::string& dir) {
  std::vector<std::string> frames;
  tp::hmd::HeadView view(
      tp::hmd::LoadHeadViewConfig(tp::ConfigNode::LoadFile(tp::hmd::DefaultHeadViewConfigFile())));
  for (size_t i = 0; i < r.sessions.size(); ++i) {
    const std::string name = r.sessions.size() > 1 ? "head_view_" + r.metrics[i].strategy : "head_view";
    const tp::hmd::SessionVideo v = tp::hmd::RenderSessionVideo(
        view, o.inputs[i], (fs::path(dir) / (name + ".mp4")).string(), (fs::path(dir) / (name + ".png")).string());
    spdlog::info("wrote {} ({} frames, {:.1f} s) and {}", v.path, v.frames, v.duration_s, v.frame_png);
    frames.push_back(v.frame_png);
  }
  return frames;
}

// The manifest of each session that has one, for the page's settings.
std::vector<HtmlSection> ManifestSections(const Runs& r) {
  std::vector<HtmlSection> settings;
  for (size_t i = 0; i < r.sessions.size(); ++i) {
    const fs::path manifest = fs::path(r.sessions[i].folder) / "manifest.yaml";
    std::error_code ec;
    if (!r.sessions[i].folder.empty() && fs::is_regular_file(manifest, ec))
      settings.push_back(
          {r.metrics[i].strategy + ": " + manifest.string(), ReadFile(manifest.string())});
  }
  return settings;
}

// tp-report <sessions>: report.json, the pictures (unless --json-only), the videos (--video) and
// report.html; prints the summary table (the JSON with --json-only).
int Evaluate(const Options& o, const ReportConfig& config, const std::optional<ScenarioPath>& scenario) {
  const Runs r = LoadRuns(o, config, scenario);
  const Json report = MakeRunsReport(r);
  const std::string dir = OutputDir(o, r);
  fs::create_directories(dir);
  const std::string json_path = (fs::path(dir) / "report.json").string();
  WriteFile(json_path, report.dump(2) + "\n");
  spdlog::info("wrote {}", json_path);
  std::vector<std::string> picture_files;
  if (!o.json_only) {
    std::vector<Session> active;
    for (const Session& s : r.sessions) active.push_back(ActivePart(s));
    std::vector<RunInput> pictures;
    for (size_t i = 0; i < r.sessions.size(); ++i)
      pictures.push_back(RunInput{&active[i], &r.metrics[i], r.scenarios[i] ? &*r.scenarios[i] : nullptr});
    picture_files = WritePictures(pictures, config, dir);
    for (const auto& f : picture_files) spdlog::info("wrote {}", f);
  }
  if (o.video) {
    const std::vector<std::string> frames = WriteVideos(o, r, dir);
    if (!o.json_only) picture_files.insert(picture_files.end(), frames.begin(), frames.end());
  }
  const std::string html_path = (fs::path(dir) / "report.html").string();
  WriteFile(html_path, FormatHtml(report, picture_files, ManifestSections(r)));
  spdlog::info("wrote {}", html_path);
  std::cout << (o.json_only ? report.dump(2) + "\n" : FormatSummary(report));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // stdout carries the table or the JSON; log lines go to stderr.
  spdlog::set_default_logger(spdlog::stderr_color_mt("tp-report"));
  CLI::App app{"tp-report: the paper's section 5 evaluation of a recorded session (report.json, summary "
               "table, trajectory / manipulability pictures), or a live top-down view of the running system"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  Options o;
  AddOptions(app, &o);
  return tp::RunMain(app, argc, argv, &common, [&]() -> int {
    const ReportConfig config = o.config_file.empty()
                                    ? LoadReportConfig(tp::ConfigNode::Empty())
                                    : LoadReportConfig(tp::ConfigNode::LoadFile(o.config_file));
    std::optional<ScenarioPath> scenario;
    if (!o.scenario_file.empty()) {
      scenario = LoadScenarioPath(tp::ResolveNamedFile(o.scenario_file, "scenarios"));
      if (!scenario->note.empty()) spdlog::warn("{}", scenario->note);
    }
    if (o.live) return RunLive(o, common, config, scenario);
    if (o.inputs.empty()) throw std::runtime_error("give a session folder or .lcm log (or --live); see --help");
    if (!o.strategies.empty() && o.strategies.size() != o.inputs.size())
      throw std::runtime_error("--strategy given " + std::to_string(o.strategies.size()) + " times for " +
                               std::to_string(o.inputs.size()) + " inputs; give one per input or none");
    if (o.merge) return Merge(o);
    return Evaluate(o, config, scenario);
  });
}
