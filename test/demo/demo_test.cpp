// The main job end to end: `tools/demo.sh` (what `tools/tp demo` runs) on a short scenario, both
// strategies, through tp-launch, tp-log and tp-report; checks the report's keys and ranges. The
// stack runs on the demo's URL (one port, each process' socket filtered to its channels).
#include <gtest/gtest.h>

#include <cstdio>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>  // JSON is a subset of YAML: no JSON library needed to read the report

namespace fs = std::filesystem;

namespace {

std::string Root() { return std::getenv("TP_ROOT"); }

// report.json's passivity figures of a one-host run with the shipped configuration (passivity on):
// every figure defined and in range, and the channel never below zero beyond the observers'
// one-sample approximation (0.1 J, the tolerance of common/tdpa's delayed-wall test).
void ExpectPassivityFigures(const YAML::Node& p) {
  ASSERT_TRUE(p.IsMap());
  for (const char* arm : {"left", "right"}) {
    SCOPED_TRACE(arm);
    for (const char* key : {"dissipated_operator_J", "dissipated_remote_J", "drift_max_m"})
      EXPECT_GE(p[key][arm].as<double>(), 0.0) << key;
    for (const char* key : {"active_fraction_operator", "active_fraction_remote"}) {
      EXPECT_GE(p[key][arm].as<double>(), 0.0) << key;
      EXPECT_LE(p[key][arm].as<double>(), 1.0) << key;
    }
    EXPECT_GE(p["lowest_channel_energy_J"][arm].as<double>(), -0.1);
    std::printf("[ measured ] %s passivity: dissipated operator %.3f J remote %.3f J, lowest channel %.3f J, "
                "active %.3f / %.3f, drift max %.1f mm\n",
                arm, p["dissipated_operator_J"][arm].as<double>(), p["dissipated_remote_J"][arm].as<double>(),
                p["lowest_channel_energy_J"][arm].as<double>(), p["active_fraction_operator"][arm].as<double>(),
                p["active_fraction_remote"][arm].as<double>(), 1e3 * p["drift_max_m"][arm].as<double>());
  }
}

TEST(Demo, ShortScenarioBothStrategiesGivesASaneReport) {
  const fs::path out = fs::temp_directory_path() / ("tp_demo_test_" + std::to_string(getpid()));
  fs::remove_all(out);
  const std::string cmd = "TP_LCM_URL='udpm://239.255.76.67:7771?ttl=0' " + Root() +
                          "/tools/demo.sh --scenario short_straight --strategy both --out " +
                          out.string() + " > " + (out.string() + ".log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(out.string() + ".log");
  std::stringstream ss;
  ss << log.rdbuf();
  ASSERT_EQ(rc, 0) << ss.str();
  ASSERT_TRUE(fs::exists(out / "report.json")) << ss.str();
  const YAML::Node report = YAML::LoadFile((out / "report.json").string());
  const YAML::Node runs = report["runs"];
  ASSERT_TRUE(runs.IsSequence());
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& run : runs) {
    SCOPED_TRACE(run["strategy"].as<std::string>());
    const double distance = run["distance_m"].as<double>();
    const double duration = run["duration_s"].as<double>();
    EXPECT_GT(distance, 0.5);
    EXPECT_LT(distance, 10.0);
    EXPECT_GT(duration, 1.0);
    EXPECT_NEAR(run["avg_speed_mps"].as<double>(), distance / duration, 1e-6);
    EXPECT_GT(run["avg_speed_mps"].as<double>(), 0.05);
    EXPECT_LT(run["avg_speed_mps"].as<double>(), 1.5);
    for (const char* arm : {"left", "right"}) {
      SCOPED_TRACE(arm);
      const double mmin = run["manipulability_min"][arm].as<double>();
      const double mmean = run["manipulability_mean"][arm].as<double>();
      // The platform keeps the arms near r_opt: never near singular, and the mean close to the
      // best (1.10 m/s at r_opt with the default limits, computed by tp-haptic-arm).
      EXPECT_GT(mmin, 0.3);
      EXPECT_LE(mmin, mmean);
      EXPECT_GT(mmean, 0.7);
      EXPECT_LE(mmean, 1.1 + 1e-3);
      // The remote hand follows the handle at all (a hand that does not follow is off by most of
      // the 1.2 m walk). How closely is a performance figure: 1-3 cm rms when the simulation keeps
      // real time, up to 19 cm seen beside `stress-ng --cpu 1`, where the remote base lags; it is
      // measured in the benchmarks and the README's demo runs, not asserted here.
      EXPECT_LT(run["remote_hand_error_rms_m"][arm].as<double>(), 0.3);
      std::printf("[ measured ] %s hand error rms %.3f m\n", arm, run["remote_hand_error_rms_m"][arm].as<double>());
    }
    EXPECT_NEAR(distance, 1.2, 0.1);  // short_straight walks 1.2 m
    EXPECT_GE(run["workspace_limit_fraction"].as<double>(), 0.0);
    EXPECT_LE(run["workspace_limit_fraction"].as<double>(), 0.2);
    EXPECT_GT(run["platform_speed_max_mps"].as<double>(), 0.1);  // it followed the operator
    EXPECT_LE(run["platform_speed_max_mps"].as<double>(), 1.5 + 1e-6);
    EXPECT_NEAR(run["platform_distance_m"].as<double>(), distance, 0.2);
    // The box was lifted off the table, carried, and never dropped.
    EXPECT_TRUE(run["box"]["lifted"].as<bool>());
    EXPECT_EQ(run["box"]["drops"].as<int>(), 0);
    EXPECT_FALSE(run["box_dropped"].as<bool>());
    ASSERT_TRUE(run["processes"].IsMap());
    EXPECT_GE(run["processes"].size(), 10u);  // every process of the stack reported its loop
    ExpectPassivityFigures(run["passivity"]);
  }
  // What the operator saw, rendered after each run (tp-report --video).
  for (const char* strategy : {"manipulability", "arm_workspace"}) {
    EXPECT_GT(fs::exists(out / strategy / "head_view.mp4") ? fs::file_size(out / strategy / "head_view.mp4") : 0, 10000u)
        << strategy;
  }
  for (const char* png : {"trajectory.png", "manipulability.png", "manipulability_map.png", "passivity.png",
                          "head_view.png"}) {
    bool found = false;
    for (const auto& e : fs::recursive_directory_iterator(out))
      if (e.path().filename() == png && fs::file_size(e.path()) > 1000) found = true;
    EXPECT_TRUE(found) << png;
  }
  fs::remove_all(out);
}

}  // namespace
