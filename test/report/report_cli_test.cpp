// tp-report as a program: a synthetic session folder in, report.json, the table and the PNGs out.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/report/json.hpp"
#include "tools/report/test/pixels.hpp"
#include "tools/report/test/synthetic_log.hpp"

namespace tp::report {
namespace {
using testing::NonWhiteShare;
namespace fs = std::filesystem;
using testing::Reference;

struct Result {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs a shell command line; stdout and stderr are captured separately.
Result RunCommand(const std::string& command, const fs::path& dir) {
  const fs::path err_file = dir / "stderr.txt";
  Result r;
  FILE* p = ::popen((command + " 2>" + err_file.string()).c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  std::ostringstream os;
  os << in.rdbuf();
  r.err = os.str();
  return r;
}

std::string ReadText(const fs::path& f) {
  std::ifstream in(f);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}


class ReportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tp_report_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "session");
    testing::WriteReferenceSession((dir_ / "session" / "log.lcm").string());
    std::ofstream(dir_ / "session" / "manifest.yaml") << "stack: loopback\nstarted: 2024-01-01T00:00:00\n";
    std::ofstream(dir_ / "line.yaml") << "name: line\npath:\n  - [-1, 0]\n  - [0, 0]\n  - [1, 0]\n";
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Path(const std::string& rel) const { return (dir_ / rel).string(); }
  fs::path dir_;
};

TEST_F(ReportCli, WritesTheReportTheTableAndThePictures) {
  const Result r = RunCommand("tp-report " + Path("session") + " --scenario " + Path("line.yaml") + " --out " +
                           Path("out"),
                       dir_);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

  const Json report = ParseJson(ReadText(dir_ / "out" / "report.json"));
  ASSERT_EQ(report.at("runs").size(), 1u);
  const Json& run = report.at("runs")[0];
  EXPECT_EQ(run.at("strategy").get<std::string>(), "arm_workspace");
  EXPECT_EQ(run.at("scenario").get<std::string>(), "line");
  EXPECT_NEAR(run.at("distance_m").get<double>(), Reference::kDistance_m, 0.012);
  EXPECT_NEAR(run.at("duration_s").get<double>(), Reference::kDuration_s, 0.1);
  EXPECT_NEAR(run.at("avg_speed_mps").get<double>(), Reference::kSpeed_mps, 0.0025);
  EXPECT_NEAR(run.at("manipulability_min").at("left").get<double>(), Reference::kManipMinLeft, 1e-9);
  EXPECT_NEAR(run.at("manipulability_mean").at("left").get<double>(), Reference::kManipMeanLeft, 1e-6);
  EXPECT_NEAR(run.at("manipulability_min").at("right").get<double>(), Reference::kManipMinRight, 1e-9);
  EXPECT_NEAR(run.at("manipulability_mean").at("right").get<double>(), Reference::kManipMeanRight, 1e-6);
  EXPECT_NEAR(run.at("workspace_limit_fraction").get<double>(), Reference::kLimitEither, 1e-6);
  EXPECT_NEAR(run.at("platform_speed_max_mps").get<double>(), Reference::kPlatformSpeedMax_mps, 1e-6);
  EXPECT_NEAR(run.at("remote_hand_error_rms_m").at("left").get<double>(), Reference::kHandErrorLeft_m, 1e-6);
  EXPECT_NEAR(run.at("remote_hand_error_rms_m").at("right").get<double>(), Reference::kHandErrorRight_m, 1e-6);
  EXPECT_TRUE(run.at("box_dropped").get<bool>());
  EXPECT_EQ(run.at("processes").at("tp-platform").at("overruns").get<double>(), 3);
  EXPECT_EQ(run.at("processes").at("tp-haptic-arm-left").at("rx_lost").get<double>(), 1);
  EXPECT_EQ(run.at("inputs").at("REMOTE_STATE").at("rejected").get<double>(), 1);
  // Passivity (the reference ledgers, worked out in synthetic_log.hpp and passivity_test.cpp).
  const Json& passivity = run.at("passivity");
  EXPECT_NEAR(passivity.at("dissipated_operator_J").at("left").get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(passivity.at("lowest_channel_energy_J").at("left").get<double>(), -0.6983, 1e-9);
  EXPECT_EQ(passivity.at("active_fraction_remote").at("right").get<double>(), 0.0);  // off, not null
  EXPECT_NE(r.out.find("passivity: lowest channel energy [J] (L / R)"), std::string::npos) << r.out;

  // The table on stdout, the log lines on stderr.
  EXPECT_NE(r.out.find("distance_m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("21.2 / 16.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tp-platform"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("report.json"), std::string::npos) << r.err;

  for (const char* name : {"trajectory.png", "manipulability.png", "manipulability_map.png", "passivity.png"}) {
    const cv::Mat img = cv::imread(Path("out/") + name);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_GT(img.cols, 500) << name;
    EXPECT_GT(img.rows, 300) << name;
    EXPECT_GT(NonWhiteShare(img), 0.02) << name;
    cv::Scalar mean, stddev;
    cv::meanStdDev(img, mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20.0) << name;
  }
}

// Occurrences of `needle` in `text`.
size_t Count(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// Tested as a person sees it: headless Chromium (Debian's `chromium`, in tools/tp's DEB_PACKAGES)
// loads report.html from disk, with a probe script appended to a copy that puts into the title how
// many pictures the browser decoded (naturalWidth > 0) of how many there are; and a screenshot.
TEST_F(ReportCli, WritesAReportHtmlThatABrowserShowsWithEveryPicture) {
  const Result r = RunCommand("tp-report " + Path("session") + " --scenario " + Path("line.yaml") + " --out " +
                                  Path("out"),
                              dir_);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string html = ReadText(dir_ / "out" / "report.html");
  size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) pngs += e.path().extension() == ".png";
  ASSERT_EQ(pngs, 4u);
  EXPECT_EQ(Count(html, "src=\"data:image/png;base64,"), pngs);   // self-contained: every picture inside
  EXPECT_EQ(Count(html, "src=\"http"), 0u);
  EXPECT_NE(html.find("<td>21.2 / 16.0</td>"), std::string::npos);          // the paper's column
  EXPECT_NE(html.find("<td>tp-platform</td>"), std::string::npos);          // loop statistics
  EXPECT_NE(html.find("stack: loopback"), std::string::npos);               // the run's settings

  std::ofstream(dir_ / "probe.html")
      << html
      << "<script>window.addEventListener('load', () => { const i = [...document.images];"
         " document.title = 'decoded ' + i.filter(x => x.complete && x.naturalWidth > 0).length +"
         " ' of ' + i.length; });</script>\n";
  const std::string chromium = "chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage "
                               "--user-data-dir=" + Path("chromium-profile") + " --virtual-time-budget=10000 ";
  const Result dom = RunCommand(chromium + "--dump-dom file://" + Path("probe.html"), dir_);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_NE(dom.out.find("<title>decoded 4 of 4</title>"), std::string::npos) << dom.out.substr(0, 400);

  const Result shot = RunCommand(chromium + "--window-size=1200,2400 --screenshot=" + Path("shot.png") +
                                     " file://" + Path("out/report.html"),
                                 dir_);
  ASSERT_EQ(shot.exit_code, 0) << shot.err;
  const cv::Mat img = cv::imread(Path("shot.png"));
  ASSERT_FALSE(img.empty());
  EXPECT_GT(NonWhiteShare(img), 0.05);   // tables and pictures, not a blank page
}

TEST_F(ReportCli, JsonOnlyPrintsTheReportAndDrawsNothing) {
  const Result r = RunCommand("tp-report " + Path("session/log.lcm") + " --json-only --out " + Path("out"), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json printed = ParseJson(r.out);
  EXPECT_EQ(printed.dump(2), ParseJson(ReadText(dir_ / "out" / "report.json")).dump(2));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "trajectory.png"));
  // No scenario given: noted, and the box is still judged (it fell with no hand on it).
  const Json& run = printed.at("runs")[0];
  EXPECT_EQ(run.at("notes").size(), 1u);
  EXPECT_TRUE(run.at("box_dropped").get<bool>());
}

TEST_F(ReportCli, TwoSessionsAndAMergeGiveOneReportWithBothRuns) {
  fs::copy(dir_ / "session", dir_ / "session2", fs::copy_options::recursive);
  const Result both = RunCommand("tp-report " + Path("session") + " " + Path("session2") +
                              " --strategy manipulability --strategy arm_workspace --out " + Path("both"),
                          dir_);
  ASSERT_EQ(both.exit_code, 0) << both.err;
  const Json report = ParseJson(ReadText(dir_ / "both" / "report.json"));
  ASSERT_EQ(report.at("runs").size(), 2u);
  EXPECT_EQ(report.at("runs")[0].at("strategy").get<std::string>(), "manipulability");
  EXPECT_NE(both.out.find("manipulability"), std::string::npos);
  const cv::Mat traj = cv::imread(Path("both/trajectory.png"));
  EXPECT_GT(traj.cols, traj.rows * 3 / 2);  // two room panels side by side

  ASSERT_EQ(RunCommand("tp-report " + Path("session") + " --json-only --strategy manipulability --out " + Path("a"), dir_)
                .exit_code, 0);
  ASSERT_EQ(RunCommand("tp-report " + Path("session2") + " --json-only --out " + Path("b"), dir_).exit_code, 0);
  const Result merged = RunCommand("tp-report --merge " + Path("a/report.json") + " " + Path("b/report.json") +
                                " --out " + Path("merged"),
                            dir_);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  const Json m = ParseJson(ReadText(dir_ / "merged" / "report.json"));
  ASSERT_EQ(m.at("runs").size(), 2u);
  EXPECT_EQ(m.at("runs")[1].at("strategy").get<std::string>(), "arm_workspace");
  std::istringstream lines(merged.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_LT(header.find("manipulability"), header.find("arm_workspace")) << merged.out;
}

TEST_F(ReportCli, LiveViewWithoutADisplayFailsWithAClearMessage) {
  const Result r = RunCommand("env -u DISPLAY -u WAYLAND_DISPLAY tp-report --live", dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("DISPLAY"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Abort"), std::string::npos) << r.err;
}

TEST_F(ReportCli, BadInputsAreOneClearLineAndExitCodeOne) {
  const Result missing = RunCommand("tp-report " + Path("no-such-session"), dir_);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("no-such-session"), std::string::npos) << missing.err;

  std::ofstream(dir_ / "bad.yaml") << "path: {step_mm: 3}\n";
  const Result config = RunCommand("tp-report " + Path("session") + " --config " + Path("bad.yaml"), dir_);
  EXPECT_EQ(config.exit_code, 1);
  EXPECT_NE(config.err.find("step_mm"), std::string::npos) << config.err;

  const Result labels = RunCommand("tp-report " + Path("session") + " --strategy a --strategy b", dir_);
  EXPECT_EQ(labels.exit_code, 1);
  EXPECT_NE(labels.err.find("--strategy"), std::string::npos) << labels.err;

  EXPECT_EQ(RunCommand("tp-report --version", dir_).exit_code, 0);
  EXPECT_NE(RunCommand("tp-report --help", dir_).out.find("--scenario"), std::string::npos);
}

}  // namespace
}  // namespace tp::report
