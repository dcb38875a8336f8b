// Two hosts on one machine (test/two_sites/netns.sh): namespaces <prefix>_master and
// <prefix>_remote joined by a veth pair.
//  A. Same LAN: LCM multicast with ttl=1 crosses the veth; with ttl=0 it stays in its namespace.
//  B. Across networks: each namespace's LCM is local (ttl=0) and tp-bridge (with the shipped
//     configs) forwards over unicast: the chosen channels arrive, the others do not, nothing loops
//     back, emulated loss is counted exactly, the rate limit holds and keeps the latest value,
//     events pass in full, and a force-feedback loop stays stable with 50 ms added each way.
// Needs root and network namespaces: skips with the reason where they are missing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include "common/runtime/clock.hpp"

namespace fs = std::filesystem;

namespace tp {
namespace {

// "<kind> <name>" -> key -> value, from a probe or loop report.
using Report = std::map<std::string, std::map<std::string, double>>;

Report ParseReport(const std::string& path) {
  Report r;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string kind, name, key;
    ls >> kind;
    if (kind != "result" && kind != "error") ls >> name;
    auto& entry = r[kind + (name.empty() ? "" : " " + name)];
    for (double value; ls >> key >> value;) entry[key] = value;
  }
  return r;
}

double Get(const Report& r, const std::string& entry, const std::string& key) {
  auto e = r.find(entry);
  if (e == r.end()) return 0;  // never seen: count 0
  auto k = e->second.find(key);
  return k == e->second.end() ? 0 : k->second;
}

bool WaitFor(const std::function<bool()>& cond, double timeout_s) {
  const double deadline = MonotonicSeconds() + timeout_s;
  while (MonotonicSeconds() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return cond();
}

constexpr const char* kBridgeMaster = "tp-bridge-master";
constexpr const char* kBridgeRemote = "tp-bridge-teleoperator";
constexpr int kBridgePort = 7816;  // inside each namespace (bridge range 7810-7829)
const std::string kSameLanUrl = "udpm://239.255.76.67:7810?ttl=1";
const std::string kLocalUrl = "udpm://239.255.76.67:7811?ttl=0";

class TwoSitesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::getenv("TP_ROOT");
    build_ = std::getenv("TP_BUILD");
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    // A prefix of its own per test, so ctest may run these tests in parallel.
    prefix_ = "t" + std::to_string(std::hash<std::string>{}(name) % 100000);
    dir_ = fs::temp_directory_path() / ("tp_two_sites_" + prefix_ + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string out;
    const int rc = Script({"up"}, &out);
    if (rc == 77) GTEST_SKIP() << "two hosts not available here: " << out;
    ASSERT_EQ(rc, 0) << out;
    up_ = true;
  }

  void TearDown() override {
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) Stop(*it);
    if (up_) {
      std::string out;
      EXPECT_EQ(Script({"down"}, &out), 0) << out;
    }
    if (!HasFailure()) fs::remove_all(dir_);
    else std::cerr << "logs kept in " << dir_ << "\n";
  }

  std::vector<std::string> ScriptArgv(const std::vector<std::string>& args) const {
    std::vector<std::string> argv = {root_ + "/test/two_sites/netns.sh", "--prefix", prefix_};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }

  // Starts argv with stdout and stderr into dir_/log; returns the PID.
  pid_t Start(const std::vector<std::string>& args, const std::string& log) {
    const std::string path = (dir_ / log).string();
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {  // only async-signal-safe calls until exec (the test may have threads)
      const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0) _exit(126);
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      execv(argv[0], argv.data());
      _exit(127);
    }
    return pid;
  }

  // Waits for pid to exit within timeout_s; returns its exit code, or -1 (then kills it).
  static int Wait(pid_t pid, double timeout_s) {
    const double deadline = MonotonicSeconds() + timeout_s;
    int status = 0;
    while (true) {
      const pid_t r = waitpid(pid, &status, WNOHANG);
      if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (MonotonicSeconds() > deadline) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  int Script(const std::vector<std::string>& args, std::string* out) {
    const std::string log = "netns_" + args[0] + ".log";
    const int rc = Wait(Start(ScriptArgv(args), log), 30);
    std::ifstream in(dir_ / log);
    std::stringstream ss;
    ss << in.rdbuf();
    *out = ss.str();
    return rc;
  }

  // A long-running program in a site, stopped (SIGTERM) in TearDown or by Stop().
  pid_t Run(const std::string& site, std::vector<std::string> cmd, const std::string& log) {
    std::vector<std::string> args = {"exec", site};
    args.insert(args.end(), cmd.begin(), cmd.end());
    const pid_t pid = Start(ScriptArgv(args), log);
    children_.push_back(pid);
    return pid;
  }
  // Runs a program in a site to its end; returns its exit code (-1: timeout).
  int RunToEnd(const std::string& site, std::vector<std::string> cmd, const std::string& log,
               double timeout_s) {
    std::vector<std::string> args = {"exec", site};
    args.insert(args.end(), cmd.begin(), cmd.end());
    return Wait(Start(ScriptArgv(args), log), timeout_s);
  }
  void Stop(pid_t pid) {
    auto it = std::find(children_.begin(), children_.end(), pid);
    if (it == children_.end()) return;
    children_.erase(it);
    kill(pid, SIGTERM);
    if (Wait(pid, 5) < 0) ADD_FAILURE() << "pid " << pid << " ignored SIGTERM";
  }

  std::string Log(const std::string& name) const {
    std::ifstream in(dir_ / name);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Probe() const { return build_ + "/test/two_sites_probe"; }

  // A recv probe in a site; returns the report path once it is subscribed.
  std::string Receiver(const std::string& site, const std::string& url) {
    const std::string out = Path("recv_" + site + ".txt"), ready = Path("recv_" + site + ".ready");
    Run(site, {Probe(), "recv", "--lcm-url", url, "--out", out, "--ready", ready},
        "recv_" + site + ".log");
    EXPECT_TRUE(WaitFor([&] { return fs::exists(ready); }, 15)) << Log("recv_" + site + ".log");
    return out;
  }
  int Send(const std::string& site, const std::string& url, const std::string& channels, int count,
           double rate_hz, const std::string& tag) {
    const std::string name = site == "master" ? "probe-master" : "probe-remote";
    const std::string origin = site == "master" ? "1" : "2";
    return RunToEnd(site,
                    {Probe(), "send", "--lcm-url", url, "--channels", channels, "--count",
                     std::to_string(count), "--rate-hz", std::to_string(rate_hz), "--name", name,
                     "--origin", origin},
                    "send_" + site + "_" + tag + ".log", 60);
  }

  // Starts the two bridges with the shipped configs on the namespaces' local LCM and waits until
  // both report their link up.
  void StartBridges(const std::vector<std::string>& master_extra = {},
                    const std::vector<std::string>& remote_extra = {}) {
    const std::string port = std::to_string(kBridgePort);
    for (const std::string site : {"master", "remote"}) {
      const bool m = site == "master";
      std::vector<std::string> cmd = {
          build_ + "/bin/tp-bridge", "--config",
          root_ + (m ? "/config/bridge_master.yaml" : "/config/bridge_teleoperator.yaml"),
          "--lcm-url", kLocalUrl, "--listen", port, "--peer",
          std::string(m ? "10.77.0.2:" : "10.77.0.1:") + port};
      const auto& extra = m ? master_extra : remote_extra;
      cmd.insert(cmd.end(), extra.begin(), extra.end());
      Run(site, cmd, "bridge_" + site + ".log");
    }
    for (const std::string site : {"master", "remote"}) {
      const std::string name = site == "master" ? kBridgeMaster : kBridgeRemote;
      ASSERT_EQ(RunToEnd(site, {Probe(), "wait-bridge", "--lcm-url", kLocalUrl, "--name", name},
                         "wait_" + site + ".log", 30),
                0)
          << Log("wait_" + site + ".log") << Log("bridge_" + site + ".log");
    }
  }

  std::string root_, build_, prefix_;
  fs::path dir_;
  bool up_ = false;
  std::vector<pid_t> children_;
};

// --- A. one LAN ----------------------------------------------------------------------------

TEST_F(TwoSitesTest, MulticastWithTtl1CrossesTheLan) {
  const std::string report = Receiver("remote", kSameLanUrl);
  ASSERT_EQ(Send("master", kSameLanUrl, "HAPTIC_LEFT_STATE,TP_HEARTBEAT", 100, 200, "a"), 0)
      << Log("send_master_a.log");
  EXPECT_TRUE(WaitFor([&] {
    const Report r = ParseReport(report);
    return Get(r, "channel HAPTIC_LEFT_STATE@1", "count") == 100 &&
           Get(r, "channel TP_HEARTBEAT@probe-master", "count") == 100;
  }, 10)) << Log("recv_remote.txt");
}

TEST_F(TwoSitesTest, MulticastWithTtl0StaysOnItsHost) {
  const std::string remote = Receiver("remote", kLocalUrl);
  const std::string local = Receiver("master", kLocalUrl);
  ASSERT_EQ(Send("master", kLocalUrl, "HAPTIC_LEFT_STATE", 100, 200, "a"), 0);
  // Sent: the sender's own host heard all of it ...
  ASSERT_TRUE(WaitFor([&] {
    return Get(ParseReport(local), "channel HAPTIC_LEFT_STATE@1", "count") == 100;
  }, 10)) << Log("recv_master.txt");
  // ... and by then the other host would have heard it too; with ttl=0 it did not.
  ASSERT_TRUE(WaitFor([&] { return fs::exists(remote); }, 5));
  EXPECT_EQ(Get(ParseReport(remote), "channel HAPTIC_LEFT_STATE@1", "count"), 0)
      << Log("recv_remote.txt");
}

// --- B. across networks: tp-bridge -------------------------------------------------------

TEST_F(TwoSitesTest, BridgeForwardsTheChosenChannelsEachWayAndNothingElse) {
  ASSERT_NO_FATAL_FAILURE(StartBridges());
  const std::string at_remote = Receiver("remote", kLocalUrl);
  const std::string at_master = Receiver("master", kLocalUrl);
  // Each site also publishes channels that must not cross: its own internal ones and the other
  // direction's (e.g. the master publishing REMOTE_LEFT_WRENCH).
  const std::string master_channels =
      "HAPTIC_LEFT_STATE,HAPTIC_RIGHT_STATE,PLATFORM_STATE,TP_ESTOP,TP_HEARTBEAT,"
      "HAPTIC_LEFT_COMMAND,HAPTIC_LEFT_SENSOR,PLATFORM_TARGET,TRACKING_OPERATOR,CAN_PLATFORM_TX,"
      "REMOTE_LEFT_WRENCH,REMOTE_STATE";
  const std::string remote_channels =
      "REMOTE_LEFT_WRENCH,REMOTE_RIGHT_WRENCH,REMOTE_STATE,TP_ESTOP,TP_HEARTBEAT,"
      "REMOTE_LEFT_ARM_COMMAND,REMOTE_BASE_COMMAND,HAPTIC_LEFT_STATE,PLATFORM_STATE";
  const int n = 50;  // at 50 Hz: below every rate limit, so every message must arrive
  std::thread remote_sender([&] { Send("remote", kLocalUrl, remote_channels, n, 50, "b"); });
  EXPECT_EQ(Send("master", kLocalUrl, master_channels, n, 50, "b"), 0) << Log("send_master_b.log");
  remote_sender.join();

  const std::vector<std::string> to_remote = {"HAPTIC_LEFT_STATE@1", "HAPTIC_RIGHT_STATE@1",
                                              "PLATFORM_STATE@1", "TP_ESTOP@probe-master",
                                              "TP_HEARTBEAT@probe-master"};
  const std::vector<std::string> to_master = {"REMOTE_LEFT_WRENCH@2", "REMOTE_RIGHT_WRENCH@2",
                                              "REMOTE_STATE@2", "TP_ESTOP@probe-remote",
                                              "TP_HEARTBEAT@probe-remote"};
  auto all_arrived = [&](const std::string& path, const std::vector<std::string>& list) {
    const Report r = ParseReport(path);
    for (const auto& c : list)
      if (Get(r, "channel " + c, "count") < n) return false;
    return true;
  };
  ASSERT_TRUE(WaitFor([&] { return all_arrived(at_remote, to_remote); }, 10)) << Log("recv_remote.txt");
  ASSERT_TRUE(WaitFor([&] { return all_arrived(at_master, to_master); }, 10)) << Log("recv_master.txt");
  const Report r = ParseReport(at_remote), m = ParseReport(at_master);
  for (const auto& [report, list] : {std::pair{&r, to_remote}, std::pair{&m, to_master}}) {
    for (const auto& c : list) {
      EXPECT_EQ(Get(*report, "channel " + c, "count"), n) << c;  // all, once each
      EXPECT_EQ(Get(*report, "channel " + c, "gaps"), 0) << c;
      EXPECT_EQ(Get(*report, "channel " + c, "last_seq"), n - 1) << c;
    }
  }
  // Not chosen: never crossed (everything was sent interleaved with what did cross).
  for (const std::string c : {"HAPTIC_LEFT_COMMAND@1", "HAPTIC_LEFT_SENSOR@1", "PLATFORM_TARGET@1",
                              "TRACKING_OPERATOR@1", "CAN_PLATFORM_TX@1", "REMOTE_LEFT_WRENCH@1",
                              "REMOTE_STATE@1"}) {
    EXPECT_EQ(r.count("channel " + c), 0u) << c << " crossed to the robot site";
  }
  for (const std::string c : {"REMOTE_LEFT_ARM_COMMAND@2", "REMOTE_BASE_COMMAND@2",
                              "HAPTIC_LEFT_STATE@2", "PLATFORM_STATE@2"}) {
    EXPECT_EQ(m.count("channel " + c), 0u) << c << " crossed to the operator site";
  }
  // No loops: each site heard its own e-stops and heartbeats once, not echoed back by the bridges.
  EXPECT_EQ(Get(m, "channel TP_ESTOP@probe-master", "count"), n);
  EXPECT_EQ(Get(m, "channel TP_HEARTBEAT@probe-master", "count"), n);
  EXPECT_EQ(Get(r, "channel TP_ESTOP@probe-remote", "count"), n);
  EXPECT_EQ(Get(r, "channel TP_HEARTBEAT@probe-remote", "count"), n);
  EXPECT_GT(Get(r, "bridge tp-bridge-teleoperator", "echo_suppressed"), 0);
  EXPECT_GT(Get(m, "bridge tp-bridge-master", "echo_suppressed"), 0);
  // Each bridge's heartbeat crossed to the other site, RUNNING.
  EXPECT_EQ(Get(r, "heartbeat tp-bridge-master", "state"), 1);
  EXPECT_EQ(Get(m, "heartbeat tp-bridge-teleoperator", "state"), 1);
  for (const auto& [report, bridge] :
       {std::pair{&r, "bridge tp-bridge-teleoperator"}, std::pair{&m, "bridge tp-bridge-master"}}) {
    EXPECT_EQ(Get(*report, bridge, "rx_malformed"), 0);
    EXPECT_EQ(Get(*report, bridge, "rx_rejected_channel"), 0);  // the sender did not even send them
    EXPECT_EQ(Get(*report, bridge, "rx_lost"), 0);
    EXPECT_EQ(Get(*report, bridge, "link_up"), 1);
  }
}

TEST_F(TwoSitesTest, BridgeCountsEmulatedLossExactly) {
  ASSERT_NO_FATAL_FAILURE(StartBridges({"--loss", "0.1", "--seed", "5"}, {"--loss", "0.1", "--seed", "6"}));
  const std::string at_remote = Receiver("remote", kLocalUrl);
  const std::string at_master = Receiver("master", kLocalUrl);
  // TP_HEARTBEAT is an event channel (no rate limit, one copy): each message is one datagram, so
  // the messages missing at the receiver are exactly the link's losses among them.
  const int n = 400;
  ASSERT_EQ(Send("master", kLocalUrl, "TP_HEARTBEAT", n, 200, "loss"), 0);
  // Pings keep flowing, so every gap closes; the receiver's count then equals the sender's truth.
  double lost = -1, emulated = -2;
  EXPECT_TRUE(WaitFor([&] {
    lost = Get(ParseReport(at_remote), "bridge tp-bridge-teleoperator", "rx_lost");
    emulated = Get(ParseReport(at_master), "bridge tp-bridge-master", "tx_emulated_lost");
    return lost > 0 && lost == emulated;
  }, 15)) << "receiver counted " << lost << ", sender dropped " << emulated;
  const Report r = ParseReport(at_remote);
  const double got = Get(r, "channel TP_HEARTBEAT@probe-master", "count");
  const double gaps = Get(r, "channel TP_HEARTBEAT@probe-master", "gaps");
  // Binomial(400, 0.9): mean 360, sigma 6; 6 sigma. Every message is either received or a gap.
  EXPECT_NEAR(got, 0.9 * n, 36);
  EXPECT_GT(gaps, 0);
  EXPECT_LE(got + gaps, n);
  EXPECT_GE(got + gaps, n - 5);  // only a lost tail can hide from the gap count
  EXPECT_LE(gaps, lost);         // the link loss also covers pings and the bridges' heartbeats
  EXPECT_GT(Get(r, "bridge tp-bridge-teleoperator", "rx_loss_ratio"), 0);
  EXPECT_EQ(Get(r, "bridge tp-bridge-teleoperator", "rx_malformed"), 0);
  std::cout << "[ measured ] 10 % emulated loss: " << n - got << " of " << n
            << " messages missing, link loss counted " << lost << " = dropped " << emulated << "\n";
}

TEST_F(TwoSitesTest, BridgeRateLimitKeepsTheLatestValueAndEventsPassInFull) {
  ASSERT_NO_FATAL_FAILURE(StartBridges());
  const std::string at_remote = Receiver("remote", kLocalUrl);
  const std::string at_master = Receiver("master", kLocalUrl);
  const int n = 1500;  // ~1 kHz into the 500 Hz limit of HAPTIC_*_STATE (config/bridge_master.yaml)
  ASSERT_EQ(Send("master", kLocalUrl, "HAPTIC_LEFT_STATE", n, 1000, "rate"), 0);
  ASSERT_EQ(Send("master", kLocalUrl, "TP_ESTOP", 30, 5000, "burst"), 0);  // 30 in 6 ms
  ASSERT_TRUE(WaitFor([&] {
    const Report r = ParseReport(at_remote);
    return Get(r, "channel HAPTIC_LEFT_STATE@1", "last_seq") == n - 1 &&
           Get(r, "channel TP_ESTOP@probe-master", "count") == 30;
  }, 10)) << Log("recv_remote.txt");  // the latest value always arrives
  const Report r = ParseReport(at_remote), m = ParseReport(at_master);
  const double got = Get(r, "channel HAPTIC_LEFT_STATE@1", "count");
  const double span = Get(r, "channel HAPTIC_LEFT_STATE@1", "span_s");
  const double sent = Get(m, "channel HAPTIC_LEFT_STATE@1", "count");
  EXPECT_EQ(sent, n);
  // At most 500 per second of the receive span (+2: both ends of the span, + receive jitter).
  EXPECT_LE(got, 500 * span + 3);
  EXPECT_GE(got, 0.5 * 500 * span);  // and the limiter does not starve the stream
  EXPECT_LT(got, n);
  EXPECT_EQ(Get(r, "channel HAPTIC_LEFT_STATE@1", "reordered"), 0);
  EXPECT_GT(Get(m, "bridge tp-bridge-master", "tx_coalesced"), 0);
  EXPECT_EQ(Get(r, "channel TP_ESTOP@probe-master", "gaps"), 0);
  std::cout << "[ measured ] " << n << " messages at ~1 kHz -> " << got << " forwarded in " << span
            << " s (" << got / span << " Hz, limit 500 Hz), last value kept\n";
}

// The closed loop over the bridge with 50 ms added each way (see docs/two_sites.md).
class TwoSitesLoopTest : public TwoSitesTest {
 protected:
  Report RunLoop(double damping) {
    StartBridges({"--delay-ms", "50"}, {"--delay-ms", "50"});
    if (HasFatalFailure()) return {};
    const std::string at_master = Receiver("master", kLocalUrl);
    Run("remote", {build_ + "/test/two_sites_loop_remote", "--lcm-url", kLocalUrl}, "loop_remote.log");
    const std::string out = Path("loop.txt");
    const int rc = RunToEnd("master",
                            {build_ + "/test/two_sites_loop_master", "--lcm-url", kLocalUrl,
                             "--damping", std::to_string(damping), "--round-trip", "0.1",
                             "--run-s", "6", "--out", out},
                            "loop_master.log", 60);
    EXPECT_EQ(rc, 0) << Log("loop_master.log") << Log("loop.txt");
    Report r = ParseReport(out);
    const Report stats = ParseReport(at_master);
    r["rtt"]["rtt_ms"] = Get(stats, "bridge tp-bridge-master", "rtt_ms");
    return r;
  }
};

TEST_F(TwoSitesLoopTest, ClosedLoopStaysStableWith50msEachWay) {
  const Report r = RunLoop(160);  // about twice the critical damping of this loop
  ASSERT_FALSE(HasFatalFailure());
  const double first = Get(r, "result", "first_p2p_m"), last = Get(r, "result", "last_p2p_m");
  const double rtt = Get(r, "rtt", "rtt_ms");
  EXPECT_GE(rtt, 100.0);  // the emulated 2 x 50 ms, measured by the bridge's pings
  EXPECT_LT(rtt, 150.0);
  EXPECT_GT(first, 0.001);  // the 2 N step moved the handle by millimetres
  EXPECT_LE(last, first);   // the oscillation did not grow ...
  EXPECT_LT(last, 0.05 * first);  // ... it died out
  // A loaded machine may stall the feedback now and then (rendered as no force); the loop must
  // not depend on that, but it must be rare.
  const double stale = Get(r, "result", "stale_cycles"), samples = Get(r, "result", "samples");
  EXPECT_LT(stale, 0.05 * samples);
  std::cout << "[ measured ] B = 160 N s/m (critical " << Get(r, "result", "critical_Ns_m")
            << "), rtt " << rtt << " ms: peak-to-peak first " << first * 1e3 << " mm, last "
            << last * 1e3 << " mm, stale feedback in " << stale << " of " << samples
            << " cycles\n";
}

// The same loop with too little damping for the delay: the oscillation grows (so the measure
// above can fail).
TEST_F(TwoSitesLoopTest, ClosedLoopWithTooLittleDampingGrows) {
  const Report r = RunLoop(60);  // about 0.75 x critical
  ASSERT_FALSE(HasFatalFailure());
  const double first = Get(r, "result", "first_p2p_m"), last = Get(r, "result", "last_p2p_m");
  EXPECT_GT(last, 1.5 * first);
  std::cout << "[ measured ] B = 60 N s/m: peak-to-peak first " << first * 1e3 << " mm, last "
            << last * 1e3 << " mm\n";
}

}  // namespace
}  // namespace tp
