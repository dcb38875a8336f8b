#pragma once
// Two hosts on one machine for gtest (used by two_sites_test.cpp and stacks_test.cpp): a fixture
// that builds the namespaces with netns.sh (skips with the reason where that is not possible),
// starts programs inside a site with their output in a log file, and starts the two tp-bridges
// with the shipped configs; plus the parser of the probe's line reports.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/runtime/clock.hpp"

namespace tp::two_sites {

namespace fs = std::filesystem;

// "<kind> <name>" -> key -> value, from a probe or loop report.
using Report = std::map<std::string, std::map<std::string, double>>;

inline Report ParseReport(const std::string& path) {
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

inline double Get(const Report& r, const std::string& entry, const std::string& key) {
  auto e = r.find(entry);
  if (e == r.end()) return 0;  // never seen: count 0
  auto k = e->second.find(key);
  return k == e->second.end() ? 0 : k->second;
}

inline bool WaitFor(const std::function<bool()>& cond, double timeout_s) {
  const double deadline = MonotonicSeconds() + timeout_s;
  while (MonotonicSeconds() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return cond();
}

inline constexpr const char* kBridgeMaster = "tp-bridge-master";
inline constexpr const char* kBridgeRemote = "tp-bridge-teleoperator";

// Each test gets its own pair of namespaces (prefix from the test name), so tests may run in
// parallel. local_url: each site's own LCM (ttl=0) the bridges work on; bridge_port: their UDP port.
class NetnsTest : public ::testing::Test {
 protected:
  NetnsTest(std::string local_url, int bridge_port)
      : local_url_(std::move(local_url)), bridge_port_(bridge_port) {}

  void SetUp() override {
    root_ = std::getenv("TP_ROOT");
    build_ = std::getenv("TP_BUILD");
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    // A prefix of its own per test, so ctest may run these tests in parallel; TP_NETNS_SALT keeps
    // two test runs of different checkouts on one machine apart.
    const char* salt = std::getenv("TP_NETNS_SALT");
    prefix_ = "t" + std::to_string(std::hash<std::string>{}(name + (salt ? salt : "")) % 100000);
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
    while (!children_.empty()) Stop(children_.back());  // newest first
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
  // Stops a program started by Run() with sig; returns its exit code (-1: it ignored sig and was
  // killed after timeout_s).
  int Stop(pid_t pid, int sig = SIGTERM, double timeout_s = 5) {
    auto it = std::find(children_.begin(), children_.end(), pid);
    if (it == children_.end()) return -1;
    children_.erase(it);
    kill(pid, sig);
    const int rc = Wait(pid, timeout_s);
    if (rc < 0) ADD_FAILURE() << "pid " << pid << " ignored signal " << sig;
    return rc;
  }
  // Waits for a program started by Run() to end by itself; returns its exit code (-1: timeout,
  // then it was killed).
  int WaitEnd(pid_t pid, double timeout_s) {
    auto it = std::find(children_.begin(), children_.end(), pid);
    if (it == children_.end()) return -1;
    children_.erase(it);
    return Wait(pid, timeout_s);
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

  // A site's key pair for the authenticated bridge link, made with tp-keys once per test in the
  // test's folder; returns the private key file (the public key is in FILE.pub).
  std::string SiteKey(const std::string& site) {
    const std::string key = (dir_ / (site + ".key")).string();
    if (!fs::exists(key)) {
      EXPECT_EQ(Wait(Start({build_ + "/bin/tp-keys", "--out", key}, "keys_" + site + ".log"), 10), 0)
          << Log("keys_" + site + ".log");
    }
    return key;
  }
  std::string PublicKey(const std::string& site) {
    std::ifstream in(SiteKey(site) + ".pub");
    std::string hex;
    in >> hex;
    return hex;
  }

  // Starts the two bridges with the shipped configs on the namespaces' local LCM, each with its
  // site's key and the other's public key, and waits until both report their link up.
  void StartBridges(const std::vector<std::string>& master_extra = {},
                    const std::vector<std::string>& remote_extra = {}) {
    const std::string port = std::to_string(bridge_port_);
    for (const std::string site : {"master", "remote"}) {
      const bool m = site == "master";
      std::vector<std::string> cmd = {
          build_ + "/bin/tp-bridge", "--config",
          root_ + (m ? "/config/bridge_master.yaml" : "/config/bridge_teleoperator.yaml"),
          "--lcm-url", local_url_, "--listen", port, "--peer",
          std::string(m ? "10.77.0.2:" : "10.77.0.1:") + port, "--key", SiteKey(site),
          "--peer-key", PublicKey(m ? "remote" : "master")};
      const auto& extra = m ? master_extra : remote_extra;
      cmd.insert(cmd.end(), extra.begin(), extra.end());
      Run(site, cmd, "bridge_" + site + ".log");
    }
    for (const std::string site : {"master", "remote"}) {
      const std::string name = site == "master" ? kBridgeMaster : kBridgeRemote;
      ASSERT_EQ(RunToEnd(site, {Probe(), "wait-bridge", "--lcm-url", local_url_, "--name", name},
                         "wait_" + site + ".log", 30),
                0)
          << Log("wait_" + site + ".log") << Log("bridge_" + site + ".log");
    }
  }

  const std::string local_url_;
  const int bridge_port_;
  std::string root_, build_, prefix_;
  fs::path dir_;
  bool up_ = false;
  std::vector<pid_t> children_;
};

}  // namespace tp::two_sites
