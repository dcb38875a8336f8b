#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>

#include <lcm/lcm-cpp.hpp>

#include "common/runtime/node.hpp"
#include "tools/report/report.hpp"
#include "tools/report/test/synthetic_log.hpp"

namespace tp::report {
namespace {
namespace fs = std::filesystem;
using testing::Reference;

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tp_report_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ReportTest, ReferenceSessionGivesTheAnalyticNumbers) {
  const std::string log = (dir_ / "log.lcm").string();
  testing::WriteReferenceSession(log);
  const Session s = LoadSession(dir_.string());
  EXPECT_EQ(s.log_path, log);
  ScenarioPath scenario;
  scenario.name = "line";
  scenario.path = {{-1, 0}, {1, 0}};
  scenario.goal = Eigen::Vector2d(1, 0);
  const RunMetrics r = ComputeRun(s, LoadReportConfig(ConfigNode::Empty()), &scenario);

  EXPECT_EQ(r.strategy, "arm_workspace");
  EXPECT_EQ(r.scenario, "line");
  EXPECT_NEAR(r.distance_m, Reference::kDistance_m, 0.012);
  EXPECT_NEAR(r.duration_s, Reference::kDuration_s, 0.1);
  EXPECT_NEAR(r.avg_speed_mps, Reference::kSpeed_mps, 0.0025);
  EXPECT_NEAR(r.manipulability[kLeft].min, Reference::kManipMinLeft, 1e-12);
  EXPECT_NEAR(r.manipulability[kLeft].mean, Reference::kManipMeanLeft, 1e-9);
  EXPECT_NEAR(r.manipulability[kRight].min, Reference::kManipMinRight, 1e-12);
  EXPECT_NEAR(r.manipulability[kRight].mean, Reference::kManipMeanRight, 1e-9);
  EXPECT_NEAR(r.workspace_limit_fraction_by_arm[kLeft], Reference::kLimitLeft, 1e-9);
  EXPECT_NEAR(r.workspace_limit_fraction_by_arm[kRight], Reference::kLimitRight, 1e-9);
  EXPECT_NEAR(r.workspace_limit_fraction, Reference::kLimitEither, 1e-9);
  EXPECT_NEAR(r.workspace_wall_flag_fraction[kLeft], 0.0, 1e-12);
  EXPECT_NEAR(r.hand_error[kLeft].rms_m, Reference::kHandErrorLeft_m, 1e-9);
  EXPECT_NEAR(r.hand_error[kRight].rms_m, Reference::kHandErrorRight_m, 1e-9);
  EXPECT_NEAR(r.platform_speed_max_mps, Reference::kPlatformSpeedMax_mps, 1e-9);
  EXPECT_NEAR(r.platform_distance_m, 8.0 / M_PI, 0.011);
  EXPECT_TRUE(r.box.found);
  EXPECT_TRUE(r.box.lifted);
  EXPECT_TRUE(r.box.dropped);
  EXPECT_NEAR(r.box.first_drop_time_s, Reference::kDropTime_s, 0.021);  // remote samples every 20 ms

  ASSERT_EQ(r.processes.size(), 2u);
  const ProcessStats& p = r.processes[0].process == "tp-platform" ? r.processes[0] : r.processes[1];
  EXPECT_EQ(p.process, "tp-platform");
  EXPECT_EQ(p.overruns, 3);  // the last heartbeat, not an earlier one
  EXPECT_EQ(p.rx_rejected, 2);
  EXPECT_EQ(p.rx_lost, 1);
  EXPECT_DOUBLE_EQ(p.period_p99_s, 0.005);
  EXPECT_DOUBLE_EQ(p.period_max_s, 0.009);

  // The three bad messages were rejected and counted, each on its channel.
  EXPECT_EQ(r.inputs.at(channels::kTrackingOperator).rejected, 1);
  EXPECT_EQ(r.inputs.at(channels::HapticState("RIGHT")).rejected, 1);
  EXPECT_EQ(r.inputs.at(channels::kRemoteState).rejected, 1);
  EXPECT_EQ(r.inputs.at(channels::kTrackingOperator).accepted, 601);
  EXPECT_TRUE(r.missing.empty());
  EXPECT_FALSE(r.log_truncated);
}

TEST_F(ReportTest, CircleWalkMeasuresItsCircumference) {
  const std::string log = (dir_ / "circle.lcm").string();
  testing::WriteCircleWalk(log, 0.5, 0.25, 0.001, 9);
  const RunMetrics r = ComputeRun(LoadSession(log), ReportConfig{}, nullptr);
  EXPECT_NEAR(r.distance_m, M_PI, 0.01);
  EXPECT_NEAR(r.duration_s, 4 * M_PI, 0.1);
  EXPECT_NEAR(r.avg_speed_mps, 0.25, 0.003);
  // Only the torso is in this log: the other keys are NaN (null) and the inputs are listed missing.
  EXPECT_TRUE(std::isnan(r.manipulability[kLeft].mean));
  EXPECT_TRUE(std::isnan(r.platform_speed_max_mps));
  EXPECT_FALSE(r.box.found);
  EXPECT_EQ(r.strategy, "unknown");
  EXPECT_EQ(r.missing.size(), 7u);  // torso only: 2 haptic states, 2 remote wrenches, platform, remote, heartbeat
  const Json j = ToJson(r);
  EXPECT_TRUE(j.at("box_dropped").is_null());
  EXPECT_TRUE(j.at("manipulability_mean").at("left").is_null());
}

// A session recorded in parts (tp-log record --split-mb: log.lcm, log.001.lcm, ...) gives the
// same report as the one file it was cut from.
TEST_F(ReportTest, ASessionInPartsGivesTheReportOfTheWholeLog) {
  const std::string whole = (dir_ / "whole.lcm").string();
  testing::WriteReferenceSession(whole);
  fs::create_directories(dir_ / "parts");
  {
    lcm::LogFile in(whole, "r");
    std::unique_ptr<lcm::LogFile> out;
    int n = 0, part = -1;
    while (const lcm::LogEvent* ev = in.readNextEvent()) {
      if (n++ % 500 == 0) {
        ++part;
        char name[32];
        std::snprintf(name, sizeof name, part == 0 ? "log.lcm" : "log.%03d.lcm", part);
        out = std::make_unique<lcm::LogFile>((dir_ / "parts" / name).string(), "w");
      }
      lcm::LogEvent copy = *ev;
      ASSERT_EQ(out->writeEvent(&copy), 0);
    }
    ASSERT_GE(part, 2) << "the reference session is cut into at least three parts";
  }
  const Session s = LoadSession((dir_ / "parts").string());
  EXPECT_FALSE(s.truncated);
  // Everything but the source line (the file names differ).
  const std::regex source("\"source\": \"[^\"]*\"");
  EXPECT_EQ(std::regex_replace(ToJson(ComputeRun(s, ReportConfig{}, nullptr)).dump(2), source, ""),
            std::regex_replace(ToJson(ComputeRun(LoadSession(whole), ReportConfig{}, nullptr)).dump(2), source, ""));
}

TEST_F(ReportTest, JsonHoldsEveryKeyOfTheIssue) {
  const std::string log = (dir_ / "log.lcm").string();
  testing::WriteReferenceSession(log);
  const Json j = ToJson(ComputeRun(LoadSession(log), ReportConfig{}, nullptr));
  for (const char* key : {"strategy", "scenario", "distance_m", "duration_s", "avg_speed_mps",
                          "manipulability_min", "manipulability_mean", "workspace_limit_fraction",
                          "platform_speed_max_mps", "remote_hand_error_rms_m", "box_dropped", "processes"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j.at("manipulability_mean").at("right").get<double>(), Reference::kManipMeanRight, 1e-9);
  EXPECT_EQ(j.at("processes").at("tp-platform").at("overruns").get<double>(), 3);
  EXPECT_TRUE(j.at("box_dropped").get<bool>());
  // Round trip through text.
  EXPECT_EQ(ParseJson(j.dump(2)).dump(2), j.dump(2));
}

TEST_F(ReportTest, MergeConcatenatesRunsAndTheSummaryShowsThemSideBySide) {
  const std::string log = (dir_ / "log.lcm").string();
  testing::WriteReferenceSession(log);
  RunMetrics a = ComputeRun(LoadSession(log), ReportConfig{}, nullptr);
  a.strategy = "manipulability";
  RunMetrics b = a;
  b.strategy = "arm_workspace";
  b.distance_m = 16.0;
  const Json merged = MergeReports({MakeReport({ToJson(a)}), MakeReport({ToJson(b)})});
  ASSERT_EQ(merged.at("runs").size(), 2u);
  EXPECT_EQ(merged.at("runs")[1].at("strategy").get<std::string>(), "arm_workspace");
  EXPECT_THROW(MergeReports({ParseJson("{\"x\": 1}")}), JsonError);

  const std::string table = FormatSummary(merged);
  std::istringstream lines(table);
  std::string header, line, distance;
  std::getline(lines, header);
  while (std::getline(lines, line))
    if (line.rfind("distance_m", 0) == 0) distance = line;
  EXPECT_NE(header.find("manipulability"), std::string::npos);
  EXPECT_NE(header.find("arm_workspace"), std::string::npos);
  EXPECT_NE(header.find("paper"), std::string::npos);
  // Values in the run columns, the paper's reference last.
  char first[16];
  std::snprintf(first, sizeof first, "%.2f", a.distance_m);
  EXPECT_NE(distance.find(first), std::string::npos) << distance;
  EXPECT_NE(distance.find("16.00"), std::string::npos) << distance;
  EXPECT_NE(distance.find("21.2 / 16.0"), std::string::npos) << distance;
  EXPECT_LT(distance.find(first), distance.find("16.00"));
  // Columns are aligned: the arm_workspace column starts at the same offset in header and row.
  EXPECT_EQ(header.find("arm_workspace"), distance.find("16.00"));
  EXPECT_NE(table.find("tp-haptic-arm-left"), std::string::npos);
}

TEST_F(ReportTest, FindsTheLogInASessionFolderAndReadsTheManifest) {
  testing::WriteCircleWalk((dir_ / "session-2024.lcm").string(), 0.5, 0.25, 0.0, 1);
  std::ofstream(dir_ / "manifest.yaml") << "strategy: manipulability\nscenario: paper_path\ngit: abc\n";
  const Session s = LoadSession(dir_.string());
  EXPECT_EQ(fs::path(s.log_path).filename(), "session-2024.lcm");
  EXPECT_EQ(s.manifest_strategy, "manipulability");
  EXPECT_EQ(s.manifest_scenario, "paper_path");
  EXPECT_EQ(DetectStrategy(s), "manipulability");
  // Two candidate logs: ambiguous, refused with the reason.
  testing::WriteCircleWalk((dir_ / "other.lcm").string(), 0.5, 0.25, 0.0, 1);
  EXPECT_THROW(LoadSession(dir_.string()), std::runtime_error);
  EXPECT_THROW(LoadSession((dir_ / "nothing-here").string()), std::runtime_error);
}

TEST_F(ReportTest, TruncatedLogIsReadUpToTheLastCompleteEvent) {
  const std::string log = (dir_ / "log.lcm").string();
  testing::WriteCircleWalk(log, 0.5, 0.25, 0.0, 1);
  const auto full = LoadSession(log).torso.size();
  fs::resize_file(log, fs::file_size(log) - 30);  // cut into the last event
  const Session s = LoadSession(log);
  EXPECT_TRUE(s.truncated);
  EXPECT_EQ(s.torso.size(), full - 1);
}

TEST(ReportConfig, RejectsUnknownKeysAndBadRanges) {
  EXPECT_NO_THROW(LoadReportConfig(ConfigNode::LoadString("path: {step_m: 0.02}\nbox: {name: crate}\n")));
  const ReportConfig c = LoadReportConfig(ConfigNode::LoadString("box: {goal_xy: [1.5, -2]}\n"));
  ASSERT_TRUE(c.box_goal);
  EXPECT_EQ(*c.box_goal, Eigen::Vector2d(1.5, -2));
  EXPECT_THROW(LoadReportConfig(ConfigNode::LoadString("path: {stepm: 0.02}\n")), ConfigError);
  EXPECT_THROW(LoadReportConfig(ConfigNode::LoadString("path: {step_m: -1}\n")), ConfigError);
  EXPECT_THROW(LoadReportConfig(ConfigNode::LoadString("workspace: {r_min_m: 0.8}\n")), ConfigError);
  EXPECT_THROW(LoadReportConfig(ConfigNode::LoadString("box: {lift_m: 0.01, down_m: 0.02}\n")), ConfigError);
}

TEST(ReportConfig, TheShippedFileHoldsExactlyTheDefaults) {
  const char* root = std::getenv("TP_ROOT");
  ASSERT_NE(root, nullptr);
  const ReportConfig file = LoadReportConfig(ConfigNode::LoadFile(std::string(root) + "/tools/report/report.yaml"));
  const ReportConfig d = LoadReportConfig(ConfigNode::Empty());
  EXPECT_EQ(file.path.window_s, d.path.window_s);
  EXPECT_EQ(file.path.step_m, d.path.step_m);
  EXPECT_EQ(file.workspace.r_min_m, d.workspace.r_min_m);
  EXPECT_EQ(file.workspace.r_max_m, d.workspace.r_max_m);
  EXPECT_EQ(file.workspace.z_min_m, d.workspace.z_min_m);
  EXPECT_EQ(file.workspace.z_max_m, d.workspace.z_max_m);
  EXPECT_EQ(file.workspace.x_min_m, d.workspace.x_min_m);
  EXPECT_EQ(file.workspace_margin_m, d.workspace_margin_m);
  EXPECT_EQ(file.max_gap_s, d.max_gap_s);
  EXPECT_EQ(file.hand_max_gap_s, d.hand_max_gap_s);
  EXPECT_EQ(file.box.name, d.box.name);
  EXPECT_EQ(file.box.lift_m, d.box.lift_m);
  EXPECT_EQ(file.box.down_m, d.box.down_m);
  EXPECT_EQ(file.box.goal_radius_m, d.box.goal_radius_m);
  EXPECT_FALSE(file.box_goal);
  EXPECT_EQ(file.room_x_m, d.room_x_m);
  EXPECT_EQ(file.platform_length_m, d.platform_length_m);
  EXPECT_EQ(file.arm_config, d.arm_config);
  EXPECT_EQ(file.arm.qd_max, d.arm.qd_max);
}

TEST(ReportConfig, TakesTheWorkspaceFromTheArmModelUnlessOverridden) {
  const ArmWorkspace d = WorkspaceFromModel(Vishard7Model{});
  EXPECT_DOUBLE_EQ(d.r_min_m, 0.10);
  EXPECT_DOUBLE_EQ(d.r_max_m, 0.69);
  EXPECT_NEAR(d.z_min_m, -0.3, 1e-12);
  EXPECT_NEAR(d.z_max_m, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(d.x_min_m, 0.0);

  const auto dir = fs::temp_directory_path() / ("tp_report_arm_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "arm.yaml") << "model:\n  workspace: {r_max_m: 0.6}\n  joints:\n    q1: {min_m: -0.25, max_m: 0.2}\n"
                                  << "admittance: {mass_horizontal_kg: 3}\n";  // other sections: not ours
  const ReportConfig c = LoadReportConfig(
      ConfigNode::LoadString("arm_config: " + (dir / "arm.yaml").string() + "\n"));
  EXPECT_DOUBLE_EQ(c.workspace.r_max_m, 0.6);
  EXPECT_NEAR(c.workspace.z_min_m, -0.25, 1e-12);
  EXPECT_NEAR(c.workspace.z_max_m, 0.2, 1e-12);
  const ReportConfig o = LoadReportConfig(ConfigNode::LoadString(
      "arm_config: " + (dir / "arm.yaml").string() + "\nworkspace: {r_max_m: 0.5}\n"));
  EXPECT_DOUBLE_EQ(o.workspace.r_max_m, 0.5);
  EXPECT_THROW(LoadReportConfig(ConfigNode::LoadString("arm_config: " + (dir / "none.yaml").string() + "\n")),
               ConfigError);
  fs::remove_all(dir);
}

TEST(ScenarioPath, ReadsPairsOrMapsAndFallsBackToTheLastPointAsGoal) {
  const auto dir = fs::temp_directory_path() / ("tp_report_scenario_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "a.yaml") << "name: zigzag\npath:\n  - [0, 0]\n  - {x: 1, y: 0.5}\n  - [2, 0]\nspeed_mps: 0.25\n";
  const ScenarioPath a = LoadScenarioPath((dir / "a.yaml").string());
  EXPECT_EQ(a.name, "zigzag");
  ASSERT_EQ(a.path.size(), 3u);
  EXPECT_EQ(a.path[1], Eigen::Vector2d(1, 0.5));
  ASSERT_TRUE(a.goal);
  EXPECT_EQ(*a.goal, Eigen::Vector2d(2, 0));
  EXPECT_TRUE(a.note.empty());

  std::ofstream(dir / "b.yaml") << "goal: [1, 1]\n";
  const ScenarioPath b = LoadScenarioPath((dir / "b.yaml").string());
  EXPECT_TRUE(b.path.empty());
  EXPECT_FALSE(b.note.empty());
  EXPECT_EQ(*b.goal, Eigen::Vector2d(1, 1));

  // A tp-master-sim scenario: its nominal path, ending at the goal.
  std::ofstream(dir / "d.yaml") << "name: d\nstart: {xy: [0, 0], heading_deg: 90}\n"
                                   "segments:\n  - {type: line, length_m: 1.0}\n";
  const ScenarioPath d = LoadScenarioPath((dir / "d.yaml").string());
  ASSERT_GE(d.path.size(), 2u);
  EXPECT_LT((d.path.front() - Eigen::Vector2d(0, 0)).norm(), 1e-9);
  EXPECT_LT((d.path.back() - Eigen::Vector2d(0, 1)).norm(), 1e-9);
  ASSERT_TRUE(d.goal);
  EXPECT_LT((*d.goal - Eigen::Vector2d(0, 1)).norm(), 1e-9);
  std::ofstream(dir / "e.yaml") << "name: e\nsegments:\n  - {type: lime, length_m: 1.0}\n";
  EXPECT_THROW(LoadScenarioPath((dir / "e.yaml").string()), std::runtime_error);

  std::ofstream(dir / "c.yaml") << "path:\n  - [0, oops]\n";
  EXPECT_THROW(LoadScenarioPath((dir / "c.yaml").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tp::report
