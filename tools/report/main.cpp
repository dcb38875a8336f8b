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

}  // namespace

int main(int argc, char** argv) {
  // stdout carries the table or the JSON; log lines go to stderr.
  spdlog::set_default_logger(spdlog::stderr_color_mt("tp-report"));
  CLI::App app{"tp-report: the paper's section 5 evaluation of a recorded session (report.json, summary "
               "table, trajectory / manipulability pictures), or a live top-down view of the running system"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  std::vector<std::string> inputs, strategies;
  std::string out_dir, scenario_file, config_file;
  bool json_only = false, merge = false, live = false, video = false;
  double live_rate_hz = 20.0, live_seconds = 0.0;
  app.add_option("inputs", inputs,
                 "session folders or .lcm logs, one run each (with --merge: report.json files)");
  app.add_option("--out", out_dir, "output folder (default: the session folder, or the log's folder)");
  app.add_option("--scenario", scenario_file,
                 "scenario (a name in config/scenarios/ or a file) whose path is drawn and whose end "
                 "is the box goal");
  app.add_option("--config", config_file, "report configuration YAML (see tools/report/report.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--strategy", strategies, "label of each run (default: from PLATFORM_TARGET or the manifest)");
  app.add_flag("--json-only", json_only, "write only report.json (no pictures) and print it instead of the table");
  app.add_flag("--merge", merge, "merge the runs of several report.json files into --out/report.json");
  app.add_flag("--video", video,
               "also render what the operator saw (tp-hmd-view, config/hmd_view.yaml) into --out/head_view.mp4, "
               "its middle frame head_view.png among the pictures");
  app.add_flag("--live", live, "live top-down view of the running system (needs a display)");
  app.add_option("--live-rate", live_rate_hz, "live view refresh rate [Hz]")->check(CLI::Range(1.0, 100.0));
  app.add_option("--live-seconds", live_seconds, "close the live view after this long [s] (0: never)")
      ->check(CLI::Range(0.0, 1e6));

  return tp::RunMain(app, argc, argv, &common, [&]() -> int {
    ReportConfig config = config_file.empty() ? LoadReportConfig(tp::ConfigNode::Empty())
                                              : LoadReportConfig(tp::ConfigNode::LoadFile(config_file));
    std::optional<ScenarioPath> scenario;
    if (!scenario_file.empty()) {
      scenario = LoadScenarioPath(tp::ResolveNamedFile(scenario_file, "scenarios"));
      if (!scenario->note.empty()) spdlog::warn("{}", scenario->note);
    }

    if (live) {
      std::string why;
      if (!tp::report::DisplayAvailable(&why)) throw std::runtime_error("tp-report --live: " + why);
      auto bus = tp::MakeLcmBus(common.lcm_url);
      LiveView view(*bus, config, scenario.value_or(ScenarioPath{}));
      tp::BusThread thread(*bus);
      RunLiveWindow(view, live_rate_hz, live_seconds);
      return 0;
    }

    if (inputs.empty()) throw std::runtime_error("give a session folder or .lcm log (or --live); see --help");
    if (!strategies.empty() && strategies.size() != inputs.size())
      throw std::runtime_error("--strategy given " + std::to_string(strategies.size()) + " times for " +
                               std::to_string(inputs.size()) + " inputs; give one per input or none");

    if (merge) {
      std::vector<Json> reports;
      for (const auto& in : inputs) {
        try {
          reports.push_back(ParseJson(ReadFile(in)));
        } catch (const JsonError& e) {
          throw std::runtime_error(in + ": " + e.what());
        }
      }
      const Json merged = MergeReports(reports);
      const std::string dir = out_dir.empty() ? "." : out_dir;
      fs::create_directories(dir);
      WriteFile((fs::path(dir) / "report.json").string(), merged.dump(2) + "\n");
      // The page embeds the pictures and shows the manifest found beside each merged report.
      std::vector<std::string> pictures;
      std::vector<HtmlSection> settings;
      for (const auto& in : inputs) {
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
      std::cout << (json_only ? merged.dump(2) + "\n" : FormatSummary(merged));
      return 0;
    }

    std::vector<Session> sessions;
    std::vector<std::optional<ScenarioPath>> scenarios;
    std::vector<RunMetrics> metrics;
    sessions.reserve(inputs.size());
    for (size_t i = 0; i < inputs.size(); ++i) {
      sessions.push_back(LoadSession(inputs[i]));
      const Session& s = sessions.back();
      if (s.truncated) spdlog::warn("{}: the log ends in a partial event (recorder killed?)", s.log_path);
      std::optional<ScenarioPath> sc = scenario;
      if (!sc) {
        if (auto file = ScenarioFileFor(s.manifest_scenario)) {
          sc = LoadScenarioPath(*file);
          if (!sc->note.empty()) spdlog::warn("{}", sc->note);
        }
      }
      scenarios.push_back(sc);
    }
    for (size_t i = 0; i < sessions.size(); ++i) {
      metrics.push_back(ComputeRun(sessions[i], config, scenarios[i] ? &*scenarios[i] : nullptr));
      if (!strategies.empty()) metrics.back().strategy = strategies[i];
    }
    std::vector<Json> runs;
    for (size_t i = 0; i < metrics.size(); ++i) {
      Json run = ToJson(metrics[i]);
      Json notes = Json::array();
      if (!scenarios[i]) notes.push_back("no scenario file: no path drawn, no box goal");
      else if (!scenarios[i]->note.empty()) notes.push_back(scenarios[i]->note);
      run["notes"] = notes;
      runs.push_back(run);
    }
    const Json report = MakeReport(runs);

    std::string dir = out_dir;
    if (dir.empty()) {
      dir = sessions.front().folder.empty() ? fs::path(sessions.front().log_path).parent_path().string()
                                            : sessions.front().folder;
      if (dir.empty()) dir = ".";
    }
    fs::create_directories(dir);
    const std::string json_path = (fs::path(dir) / "report.json").string();
    WriteFile(json_path, report.dump(2) + "\n");
    spdlog::info("wrote {}", json_path);
    std::vector<std::string> picture_files;
    if (!json_only) {
      std::vector<Session> active;
      for (const Session& s : sessions) active.push_back(ActivePart(s));
      std::vector<RunInput> pictures;
      for (size_t i = 0; i < sessions.size(); ++i)
        pictures.push_back(RunInput{&active[i], &metrics[i], scenarios[i] ? &*scenarios[i] : nullptr});
      picture_files = WritePictures(pictures, config, dir);
      for (const auto& f : picture_files) spdlog::info("wrote {}", f);
    }
    if (video) {
      tp::hmd::HeadView view(
          tp::hmd::LoadHeadViewConfig(tp::ConfigNode::LoadFile(tp::hmd::DefaultHeadViewConfigFile())));
      for (size_t i = 0; i < sessions.size(); ++i) {
        const std::string name = sessions.size() > 1 ? "head_view_" + metrics[i].strategy : "head_view";
        const tp::hmd::SessionVideo v = tp::hmd::RenderSessionVideo(
            view, inputs[i], (fs::path(dir) / (name + ".mp4")).string(), (fs::path(dir) / (name + ".png")).string());
        spdlog::info("wrote {} ({} frames, {:.1f} s) and {}", v.path, v.frames, v.duration_s, v.frame_png);
        if (!json_only) picture_files.push_back(v.frame_png);
      }
    }
    std::vector<HtmlSection> settings;
    for (size_t i = 0; i < sessions.size(); ++i) {
      const fs::path manifest = fs::path(sessions[i].folder) / "manifest.yaml";
      std::error_code ec;
      if (!sessions[i].folder.empty() && fs::is_regular_file(manifest, ec))
        settings.push_back(
            {metrics[i].strategy + ": " + manifest.string(), ReadFile(manifest.string())});
    }
    const std::string html_path = (fs::path(dir) / "report.html").string();
    WriteFile(html_path, FormatHtml(report, picture_files, settings));
    spdlog::info("wrote {}", html_path);
    std::cout << (json_only ? report.dump(2) + "\n" : FormatSummary(report));
    return 0;
  });
}
