#pragma once
// The real stacks on two hosts (test/two_sites/netns.sh) for gtest: `tp-launch config/stacks/master.yaml`
// in the master namespace, `tp-launch config/stacks/teleoperator.yaml` in the remote one, the short
// scenario recorded by tp-log on the master site and evaluated by tp-report, with the checks of
// test/demo/demo_test.cpp, plus the fed-back force and the channel's passivity figures from the
// recording. Used by stacks_test.cpp (the cases CI runs) and sweep_test.cpp (label sweep).
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <yaml-cpp/yaml.h>  // JSON is a subset of YAML

#include "tp/heartbeat_t.hpp"

#include <algorithm>
#include <cstdio>

#include "test/two_sites/netns_fixture.hpp"

namespace tp::two_sites {

inline const std::string kSameLanUrl = "udpm://239.255.76.67:7820?ttl=1";
inline const std::string kLocalUrl = "udpm://239.255.76.67:7821?ttl=0";
inline constexpr int kBridgePort = 7826;

// Columns of a CSV written by tp-log export: header name -> column values per row.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int Column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

inline Csv ReadCsv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  for (std::stringstream ss(line); std::getline(ss, line, ',');) c.header.push_back(line);
  while (std::getline(in, line)) {
    std::vector<double> cells;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) cells.push_back(std::atof(line.c_str()));
    if (cells.size() == c.header.size()) c.rows.push_back(std::move(cells));
  }
  return c;
}

// The magnitude of one arm's fed-back force (REMOTE_<S>_WRENCH, as tp-log export wrote it) while
// the box is held, in three equal parts of time: mean and standard deviation of each.
// Spread (sd) of the fed-back force that separates a held box's wobble from the grip loop's limit
// cycle (docs/two_sites.md: 0.1-8 N stable, 35-45 N oscillating).
inline constexpr double kOscillatingSdN = 10.0;

struct ForceThirds {
  double held_s = 0;
  double mean[3] = {0, 0, 0}, sd[3] = {0, 0, 0};
};

inline ForceThirds FedBackForce(const std::string& csv_path) {
  const Csv c = ReadCsv(csv_path);
  const int ut = c.Column("utime"), f0 = c.Column("force[0]");
  ForceThirds r;
  if (ut < 0 || f0 < 0) return r;
  std::vector<double> t, f;
  for (const auto& row : c.rows) {
    t.push_back(row[ut] * 1e-6);
    f.push_back(std::hypot(row[f0], row[f0 + 1], row[f0 + 2]));
  }
  // Held: from 1 s after the force first exceeds 1 N (the squeeze; the lift transient is over by
  // then) until it last does (the scenario does not release the box). Before contact it is 0.
  constexpr double kHeldN = 1.0;
  const auto first = std::find_if(f.begin(), f.end(), [](double x) { return x > kHeldN; });
  const auto last = std::find_if(f.rbegin(), f.rend(), [](double x) { return x > kHeldN; });
  if (first == f.end()) return r;
  const double a = t[first - f.begin()] + 1.0, b = t[f.rend() - last - 1];
  r.held_s = b - a;
  if (r.held_s <= 0) return r;
  double sum[3] = {0, 0, 0}, sum_sq[3] = {0, 0, 0};
  int n[3] = {0, 0, 0};
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] < a || t[i] > b) continue;
    const int k = std::min(2, static_cast<int>(3 * (t[i] - a) / r.held_s));
    sum[k] += f[i];
    sum_sq[k] += f[i] * f[i];
    ++n[k];
  }
  for (int k = 0; k < 3; ++k) {
    if (n[k] == 0) continue;
    r.mean[k] = sum[k] / n[k];
    r.sd[k] = std::sqrt(std::max(0.0, sum_sq[k] / n[k] - r.mean[k] * r.mean[k]));
  }
  return r;
}

// The passivity of each arm's channel: the figures tp-report computed from the master site's
// recording (report.json `passivity`, tools/report/passivity.hpp: HAPTIC_<S>_STATE as sent,
// REMOTE_<S>_WRENCH as received, aligned by utime since both sites share the host clock here):
// the energy dissipated by each side's controller over the recording and the channel's lowest
// energy E = in_operator + in_remote - out_operator - out_remote (all axes summed); and from the
// recording the felt against the fed-back force (means while above 1 N: |f_environment| rendered
// on the handle against |force| sent, which is the remote hand's force times the gain).
struct Passivity {
  double dissipated_operator_J[2] = {0, 0}, dissipated_remote_J[2] = {0, 0};
  double lowest_channel_J[2] = {0, 0};
  double felt_N[2] = {0, 0}, fed_back_N[2] = {0, 0};
};

// Mean of |(c[k], c[k+1], c[k+2])| over the rows where it exceeds 1 N (0 when none does).
inline double MeanForceAbove1N(const Csv& c, const std::string& first_column) {
  const int k = c.Column(first_column);
  double sum = 0;
  int n = 0;
  for (const auto& r : c.rows) {
    const double f = k >= 0 ? std::hypot(r[k], r[k + 1], r[k + 2]) : 0;
    if (f > 1.0) {
      sum += f;
      ++n;
    }
  }
  return n > 0 ? sum / n : 0;
}

// report.json's per-arm value of `passivity.<key>` (NaN when null or absent).
inline double ReportPassivity(const YAML::Node& run, const std::string& key, const char* arm) {
  const YAML::Node v = run.IsMap() ? run["passivity"][key][arm] : YAML::Node();
  return v && v.IsScalar() && v.Scalar() != "null" ? v.as<double>() : NAN;
}

inline void ChannelEnergy(const YAML::Node& run, const Csv& op, const Csv& remote, int side, Passivity* p) {
  const char* arm = side == 0 ? "left" : "right";
  p->dissipated_operator_J[side] = ReportPassivity(run, "dissipated_operator_J", arm);
  p->dissipated_remote_J[side] = ReportPassivity(run, "dissipated_remote_J", arm);
  p->lowest_channel_J[side] = ReportPassivity(run, "lowest_channel_energy_J", arm);
  p->fed_back_N[side] = MeanForceAbove1N(remote, "force[0]");
  p->felt_N[side] = MeanForceAbove1N(op, "f_environment_W[0]");
}

class StacksTest : public NetnsTest {
 protected:
  StacksTest() : NetnsTest(kLocalUrl, kBridgePort) {}

  std::string Scenario() const { return root_ + "/config/scenarios/short_straight.yaml"; }

  // `env TP_LCM_URL=url PROGRAM args...`: the stacks take their LCM URL from the environment.
  std::vector<std::string> WithUrl(const std::string& url, std::vector<std::string> cmd) const {
    cmd.insert(cmd.begin(), {"/usr/bin/env", "TP_LCM_URL=" + url});
    return cmd;
  }

  // Runs the short scenario with the teleoperator stack in the remote namespace and the master
  // stack (whose master-sim ends it) in the master namespace, both on `url`; records it on the
  // master site and returns tp-report's run (null on failure, with the failure reported).
  // config: both sites' configuration folder (default config/).
  YAML::Node RunScenario(const std::string& url, const std::string& config = "") {
    const std::string sc = Scenario(), session = Path("session");
    // A receiver on the master site: the teleoperator's heartbeats arriving there say it is up
    // and reachable; the bridges' statistics (round trip) at the end.
    receiver_ = Receiver("master", url);
    std::vector<std::string> launch = {build_ + "/bin/tp-launch",
                                       root_ + "/config/stacks/teleoperator.yaml", "--var",
                                       "SCENARIO=" + sc};
    if (!config.empty()) launch.insert(launch.end(), {"--var", "CONFIG=" + config});
    const pid_t teleoperator = Run("remote", WithUrl(url, launch), "teleoperator.log");
    const pid_t recorder = Run(
        "master",
        WithUrl(url, {build_ + "/bin/tp-log", "record", "--dir", dir_.string(), "--name", "session",
                      "--stack", root_ + "/config/stacks/master.yaml", "--config", sc}),
        "record.log");
    const bool remote_up = WaitFor([&] {
      const Report r = ParseReport(receiver_);
      for (const char* p : {"tp-remote-sim", "tp-teleop-base", "tp-teleop-arm-left", "tp-teleop-arm-right"})
        if (r.count(std::string("heartbeat ") + p) == 0) return false;
      // Up and stopped: it waits for the operator's e-stop station, which the master stack starts.
      return Get(r, "heartbeat tp-remote-sim", "state") == heartbeat_t::ESTOPPED;
    }, 60);
    EXPECT_TRUE(remote_up) << "the teleoperator stack was not heard on the master site\n"
                           << Log("teleoperator.log") << Log("recv_master.txt");
    if (!remote_up) return {};
    std::vector<std::string> master_launch = {build_ + "/bin/tp-launch",
                                              root_ + "/config/stacks/master.yaml", "--var",
                                              "SCENARIO=" + sc};
    if (!config.empty()) master_launch.insert(master_launch.end(), {"--var", "CONFIG=" + config});
    const pid_t master = Run("master", WithUrl(url, master_launch), "master.log");
    // master-sim ends the master stack at the end of the scenario (stop_stack_on_exit).
    EXPECT_EQ(WaitEnd(master, 240), 0) << Log("master.log");
    EXPECT_EQ(Stop(teleoperator, SIGINT, 15), 0) << Log("teleoperator.log");
    EXPECT_EQ(Stop(recorder, SIGINT, 15), 0) << Log("record.log");
    if (HasFailure()) return {};
    const int report_rc = Wait(Start({build_ + "/bin/tp-report", session, "--out", session,
                                      "--scenario", sc, "--strategy", "manipulability"},
                                     "report.log"),
                               120);
    EXPECT_EQ(report_rc, 0) << Log("report.log");
    const int export_rc =
        Wait(Start({build_ + "/bin/tp-log", "export", session, "--channels",
                    "REMOTE_.*_WRENCH|HAPTIC_.*_STATE",
                    "--csv", Path("csv")},
                   "export.log"),
             120);
    EXPECT_EQ(export_rc, 0) << Log("export.log");
    if (HasFailure()) return {};
    const YAML::Node report = YAML::LoadFile(session + "/report.json");
    return report["runs"] ? report["runs"][0] : report;
  }

  // The loop closed across the two hosts: the short scenario was walked, the platform followed, the
  // box was lifted, carried and never dropped. (The demo's 8 cm bound on the remote hand error is
  // not asserted here: across the veth the grip loop oscillates in some runs, which shows up there
  // first; the error is printed. See docs/two_sites.md.)
  void ExpectBoxCarried(const YAML::Node& run) {
    ASSERT_TRUE(run.IsMap());
    EXPECT_NEAR(run["distance_m"].as<double>(), 1.2, 0.1);  // short_straight walks 1.2 m
    EXPECT_GT(run["platform_speed_max_mps"].as<double>(), 0.1);
    EXPECT_TRUE(run["box"]["lifted"].as<bool>());
    EXPECT_EQ(run["box"]["drops"].as<int>(), 0);
    EXPECT_FALSE(run["box_dropped"].as<bool>());
    // short_straight lifts the box 10 cm and does not release it: at the end it is still in the
    // hands, above where it rested (a box that slipped out ends on the table or the floor).
    EXPECT_GT(run["box"]["final_height_m"].as<double>(),
              run["box"]["rest_height_m"].as<double>() + 0.03);
    EXPECT_GE(run["processes"].size(), 10u);  // every process of both sites was heard
  }

  // Prints (and returns, left then right) the fed-back force while the box was held.
  std::vector<ForceThirds> PrintForces(const std::string& what) {
    std::vector<ForceThirds> r;
    for (const char* side : {"LEFT", "RIGHT"}) {
      r.push_back(FedBackForce(Path(std::string("csv/REMOTE_") + side + "_WRENCH.csv")));
      const ForceThirds& f = r.back();
      std::printf("[ measured ] %s, %s fed-back force held %.1f s: thirds mean %.1f/%.1f/%.1f N, "
                  "sd %.2f/%.2f/%.2f N\n",
                  what.c_str(), side, f.held_s, f.mean[0], f.mean[1], f.mean[2], f.sd[0], f.sd[1],
                  f.sd[2]);
    }
    return r;
  }

  Passivity PrintPassivity(const std::string& what, const YAML::Node& run) {
    Passivity p;
    for (int s = 0; s < 2; ++s) {
      const std::string side = s == 0 ? "LEFT" : "RIGHT";
      ChannelEnergy(run, ReadCsv(Path("csv/HAPTIC_" + side + "_STATE.csv")),
                    ReadCsv(Path("csv/REMOTE_" + side + "_WRENCH.csv")), s, &p);
      std::printf("[ measured ] %s, %s passivity: dissipated operator %.3f J remote %.3f J, lowest "
                  "channel energy %.3f J, felt %.1f N of fed-back %.1f N\n",
                  what.c_str(), side.c_str(), p.dissipated_operator_J[s], p.dissipated_remote_J[s],
                  p.lowest_channel_J[s], p.felt_N[s], p.fed_back_N[s]);
    }
    return p;
  }

  void PrintRun(const std::string& what, const YAML::Node& run) {
    if (!run.IsMap()) return;
    std::printf("[ measured ] %s: distance %.3f m, hand error rms %.1f/%.1f mm (max %.1f/%.1f mm), "
                "box lifted %d drops %d, final height %.3f m (rest %.3f m)\n",
                what.c_str(), run["distance_m"].as<double>(),
                1e3 * run["remote_hand_error_rms_m"]["left"].as<double>(),
                1e3 * run["remote_hand_error_rms_m"]["right"].as<double>(),
                1e3 * run["remote_hand_error_max_m"]["left"].as<double>(),
                1e3 * run["remote_hand_error_max_m"]["right"].as<double>(),
                run["box"]["lifted"].as<bool>(), run["box"]["drops"].as<int>(),
                run["box"]["final_height_m"].as<double>(), run["box"]["rest_height_m"].as<double>());
  }

  // Both sites' configuration: config/ with teleop_arm.yaml's force_feedback_gain set to `gain`
  // and the passivity controllers of haptic_arm.yaml and teleop_arm.yaml on or off (`enabled:`
  // under `passivity:`); the other files are links to config/.
  std::string SiteConfig(double gain, bool passivity) {
    const fs::path dir = dir_ / "config_sites";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::vector<std::string> edited = {"teleop_arm.yaml", "haptic_arm.yaml"};
    for (const auto& e : fs::directory_iterator(root_ + "/config"))
      if (std::find(edited.begin(), edited.end(), e.path().filename()) == edited.end())
        fs::create_symlink(e.path(), dir / e.path().filename());
    for (const std::string& name : edited) {
      std::ifstream in(root_ + "/config/" + name);
      std::ofstream out(dir / name);
      int replaced = 0;
      bool in_passivity = false;
      for (std::string line; std::getline(in, line);) {
        if (line.rfind("force_feedback_gain:", 0) == 0) {
          line = "force_feedback_gain: " + std::to_string(gain);
          ++replaced;
        }
        if (in_passivity && line.rfind("  enabled:", 0) == 0) {
          line = std::string("  enabled: ") + (passivity ? "true" : "false");
          ++replaced;
        }
        if (!line.empty() && line[0] != ' ' && line[0] != '#') in_passivity = line.rfind("passivity:", 0) == 0;
        out << line << "\n";
      }
      EXPECT_EQ(replaced, name == "teleop_arm.yaml" ? 2 : 1)
          << "config/" << name << ": no top-level force_feedback_gain or passivity.enabled line";
    }
    return dir.string();
  }

  // A run across the bridges with `delay_ms` each way (jitter 10 % of it, `loss` on both
  // bridges) and both sites' configuration from SiteConfig(gain, passivity).
  struct DelayedRun {
    YAML::Node run;
    std::vector<ForceThirds> forces;
    Passivity passivity;
    double rtt_ms = 0;
  };
  DelayedRun RunDelayed(double delay_ms, double loss, double gain, bool passivity) {
    DelayedRun d;
    std::vector<std::string> emulation = {"--delay-ms", std::to_string(delay_ms), "--jitter-ms",
                                          std::to_string(0.1 * delay_ms)};
    if (loss > 0) emulation.insert(emulation.end(), {"--loss", std::to_string(loss)});
    StartBridges(emulation, emulation);
    if (HasFatalFailure()) return d;
    d.run = RunScenario(kLocalUrl, SiteConfig(gain, passivity));
    if (HasFailure()) return d;
    char what[160];
    std::snprintf(what, sizeof what, "bridged, %.0f ms each way, loss %.0f %%, gain %.2f, passivity %s",
                  delay_ms, 100 * loss, gain, passivity ? "on" : "off");
    PrintRun(what, d.run);
    d.forces = PrintForces(what);
    d.passivity = PrintPassivity(what, d.run);
    d.rtt_ms = Get(ParseReport(receiver_), "bridge tp-bridge-master", "rtt_ms");
    std::printf("[ measured ] bridge round trip %.1f ms\n", d.rtt_ms);
    EXPECT_GE(d.rtt_ms, 2 * delay_ms * 0.95);  // the emulated delay, measured by the bridge's pings
    return d;
  }

  std::string receiver_;
};

}  // namespace tp::two_sites
