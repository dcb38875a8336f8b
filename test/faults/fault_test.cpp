// Fault tests of the whole loopback stack (every process of both sites, through tp-launch):
//  - kill -9 each process in turn mid-run: its consumers reach their safe state, the launcher
//    restarts it, and the consumers resume once it is back;
//  - cut the master site off mid-motion (SIGSTOP of every master process): the remote robot stops
//    within a stated distance;
//  - flood our channels with malformed and hostile messages and LCM with unrelated traffic: the
//    loops keep running, nothing invalid is commanded, the rejections are counted (the loop rates
//    under the flood are printed, not asserted: they depend on the machine's load).
// Each consumer's reaction is judged from its own record (the stale_* fields of its heartbeat, on
// this host's monotonic clock: its last accepted input and the cycle that took the safe action),
// not from a wall-clock bound seen from here; the reaction times are printed ("[ measured ]") and
// quoted in the README's safety section.
#include <dirent.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "common/testing/process.hpp"
#include "tools/estop/control_socket.hpp"
#include "tp/haptic_command_t.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/remote_arm_command_t.hpp"
#include "tp/remote_base_command_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace fs = std::filesystem;

namespace tp {
namespace {

using testutil::Child;
using testutil::WaitFor;

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

pid_t ParentOf(pid_t pid) {
  const std::string stat = testutil::ReadFile("/proc/" + std::to_string(pid) + "/stat");
  const size_t close = stat.rfind(')');  // "pid (comm) state ppid ..."
  if (close == std::string::npos) return -1;
  char state = 0;
  int ppid = -1;
  std::sscanf(stat.c_str() + close + 1, " %c %d", &state, &ppid);
  return ppid;
}

// Pids of the children of `parent` (our tp-launch) whose command line contains every one of `words`.
std::vector<pid_t> FindProcesses(pid_t parent, const std::vector<std::string>& words) {
  std::vector<pid_t> out;
  DIR* d = opendir("/proc");
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0) continue;
    std::string cmd = testutil::ReadFile("/proc/" + std::string(e->d_name) + "/cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    bool all = !cmd.empty();
    for (const std::string& w : words) all = all && cmd.find(w) != std::string::npos;
    if (all && ParentOf(pid) == parent) out.push_back(pid);
  }
  closedir(d);
  return out;
}

// Watches one channel for a "safe" condition: when it first holds after Arm(), and when it first
// stops holding after that (the consumer resumed).
class Watch {
 public:
  template <class Msg>
  static std::unique_ptr<Watch> On(Bus& bus, const std::string& channel,
                                   std::function<bool(const Msg&)> safe) {
    auto w = std::unique_ptr<Watch>(new Watch);
    auto sub = std::make_shared<Subscriber<Msg>>(bus, channel);
    Watch* raw = w.get();
    sub->OnMessage([raw, safe](const Sample<Msg>& s) { raw->Observe(safe(s.msg), s.receive_time_s); });
    w->keep_ = sub;
    return w;
  }
  void Arm(double t) {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = t;
    safe_at_ = resumed_at_ = NAN;
    seen_ = false;
  }
  double safe_at() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return safe_at_;
  }
  double resumed_at() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return resumed_at_;
  }
  bool currently_safe() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_safe_;
  }
  bool seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }

 private:
  Watch() = default;
  void Observe(bool safe, double t) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_safe_ = safe;
    if (t < armed_) return;
    seen_ = true;
    if (safe && std::isnan(safe_at_)) safe_at_ = t;
    if (!safe && !std::isnan(safe_at_) && std::isnan(resumed_at_)) resumed_at_ = t;
  }
  mutable std::mutex mutex_;
  double armed_ = INFINITY, safe_at_ = NAN, resumed_at_ = NAN;
  bool last_safe_ = false, seen_ = false;
  std::shared_ptr<void> keep_;
};

class StackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Env("TP_ROOT").empty()) GTEST_SKIP() << "TP_ROOT not set (run through ctest or tools/tp test)";
    const int port = 7750 + static_cast<int>(getpid() % 8);
    url_ = "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
    setenv("TP_LCM_URL", url_.c_str(), 1);
    dir_ = fs::temp_directory_path() / ("tp_fault_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    bus_ = MakeLcmBus(url_);
  }
  void TearDown() override {
    if (stack_) {
      stack_->Signal(SIGINT);
      if (!stack_->Wait(15.0)) stack_->Signal(SIGKILL);
      stack_->Wait(5.0);
    }
    thread_.reset();
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // Starts the loopback stack on the paper's path (long enough for every fault) and waits until
  // the loop is closed: both remote arms follow their handles.
  void StartStack(Watch* running) {
    thread_ = std::make_unique<BusThread>(*bus_);
    stack_ = std::make_unique<Child>(
        std::vector<std::string>{"tp-launch", Env("TP_ROOT") + "/config/stacks/loopback.yaml", "--var",
                                 "SCENARIO=" + Env("TP_ROOT") + "/config/scenarios/paper_path.yaml"},
        (dir_ / "stack.log").string(), (dir_ / "stack.err").string());
    ASSERT_TRUE(WaitFor([&] { return running->seen() && !running->currently_safe(); }, 40.0))
        << "the stack did not close the loop; log in " << (dir_ / "stack.log") << "\n"
        << testutil::ReadFile((dir_ / "stack.log").string()).substr(0, 4000);
  }

  // A command line to the stack's e-stop station ("engage why", "release", "enable").
  bool Station(const std::string& line) {
    try {
      return estop::SendControl(estop::ControlSocketName("operator", url_), line).rfind("ok", 0) == 0;
    } catch (const std::exception& e) {
      std::cout << "e-stop station: " << e.what() << "\n";
      return false;
    }
  }
  // The latest heartbeat state of every process (TP_HEARTBEAT).
  void WatchHeartbeats() {
    heartbeats_ = std::make_unique<Subscriber<heartbeat_t>>(*bus_, channels::kHeartbeat, Validator<heartbeat_t>{}, Publishers::kMany);
    heartbeats_->OnMessage([this](const Sample<heartbeat_t>& s) {
      std::lock_guard<std::mutex> lock(hb_mutex_);
      hb_state_[s.msg.process] = s.msg.state;
      hb_last_[s.msg.process] = s.msg;
    });
  }
  // The latest heartbeat of a process, if one arrived.
  std::optional<heartbeat_t> LastHeartbeat(const std::string& process) {
    std::lock_guard<std::mutex> lock(hb_mutex_);
    const auto it = hb_last_.find(process);
    if (it == hb_last_.end()) return std::nullopt;
    return it->second;
  }
  int HeartbeatState(const std::string& process) {
    std::lock_guard<std::mutex> lock(hb_mutex_);
    const auto it = hb_state_.find(process);
    return it == hb_state_.end() ? -1 : it->second;
  }
  void ForgetHeartbeat(const std::string& process) {
    std::lock_guard<std::mutex> lock(hb_mutex_);
    hb_state_.erase(process);
  }

  std::string url_;
  fs::path dir_;
  std::unique_ptr<Bus> bus_;
  std::unique_ptr<Subscriber<heartbeat_t>> heartbeats_;
  std::mutex hb_mutex_;
  std::map<std::string, int> hb_state_;
  std::map<std::string, heartbeat_t> hb_last_;
  std::unique_ptr<BusThread> thread_;
  std::unique_ptr<Child> stack_;
};

struct Victim {
  std::string name;                // stack process name
  std::string process;             // its heartbeat name
  std::vector<std::string> match;  // words of its command line
  Watch* watch;                    // a consumer's safe state
  const char* safe_action;         // what the consumer does
  double stale_s;                  // the consumer's configured stale time
  std::string consumer;            // the consumer's heartbeat name
  std::string input;               // the consumer's name of the input that goes stale
};

// Judges a consumer's watchdog from its own record (the stale_* fields of its heartbeat, on this
// host's monotonic clock): the record is of this kill and of the configured watchdog, and the
// safe action was taken in the first cycle after the watchdog expired. A late cycle on a loaded
// machine makes the reaction late, never wrong, so the bound is in the consumer's cycles, not in
// milliseconds; the milliseconds are printed.
void ExpectReactedInTheFirstCycleAfterTheWatchdog(const heartbeat_t& hb, const Victim& v, double t_kill) {
  EXPECT_EQ(hb.stale_input, v.input);
  EXPECT_DOUBLE_EQ(hb.stale_max_age_s, v.stale_s) << "the watchdog the consumer applied";
  ASSERT_FALSE(std::isnan(hb.stale_last_input_s)) << "no last input recorded";
  EXPECT_GT(hb.stale_last_input_s, t_kill - 1.0) << "the input flowed until the kill";
  const double expired = hb.stale_last_input_s + hb.stale_max_age_s;
  EXPECT_GT(hb.stale_detected_s, expired) << "found stale before its watchdog expired";
  EXPECT_LE(hb.stale_previous_cycle_s, expired) << "a cycle after the watchdog expired did not act";
  std::cout << "[ measured ] " << v.consumer << " (its own clock): " << v.input << " last accepted, safe action "
            << (hb.stale_detected_s - hb.stale_last_input_s) * 1e3 << " ms later (watchdog "
            << v.stale_s * 1e3 << " ms, its previous cycle " << (hb.stale_detected_s - hb.stale_previous_cycle_s) * 1e3
            << " ms before)\n";
}

TEST_F(StackTest, KillingEachProcessMakesItsConsumersSafeAndTheyResumeAfterTheRestart) {
  using RS = remote_state_t;
  using PS = platform_state_t;
  auto left_cmd = Watch::On<remote_arm_command_t>(*bus_, "REMOTE_LEFT_ARM_COMMAND",
                                                  [](const remote_arm_command_t& m) { return !m.enable; });
  auto right_cmd = Watch::On<remote_arm_command_t>(*bus_, "REMOTE_RIGHT_ARM_COMMAND",
                                                   [](const remote_arm_command_t& m) { return !m.enable; });
  auto arm_stale = Watch::On<RS>(*bus_, "REMOTE_STATE", [](const RS& m) { return (m.flags & RS::FLAG_ARM_STALE) != 0; });
  auto base_stale = Watch::On<RS>(*bus_, "REMOTE_STATE", [](const RS& m) { return (m.flags & RS::FLAG_BASE_STALE) != 0; });
  auto base_cmd = Watch::On<remote_base_command_t>(*bus_, "REMOTE_BASE_COMMAND",
                                                   [](const remote_base_command_t& m) { return !m.enable; });
  auto tracking = Watch::On<PS>(*bus_, "PLATFORM_STATE", [](const PS& m) { return (m.flags & PS::FLAG_TRACKING_STALE) != 0; });
  auto handle_hold = Watch::On<haptic_command_t>(*bus_, "HAPTIC_LEFT_COMMAND",
                                                 [](const haptic_command_t& m) { return !m.enable; });
  auto wheel_stale = Watch::On<PS>(*bus_, "PLATFORM_STATE", [](const PS& m) { return (m.flags & PS::FLAG_WHEEL_STALE) != 0; });
  left_cmd->Arm(0);
  WatchHeartbeats();
  ASSERT_NO_FATAL_FAILURE(StartStack(left_cmd.get()));
  std::this_thread::sleep_for(std::chrono::seconds(3));  // walking

  const std::vector<Victim> victims = {
      {"haptic-arm-left", "tp-haptic-arm-left", {"tp-haptic-arm", "--side left"}, left_cmd.get(), "remote left arm holds", 0.02, "tp-teleop-arm-left", "HAPTIC_STATE"},
      {"haptic-arm-right", "tp-haptic-arm-right", {"tp-haptic-arm", "--side right"}, right_cmd.get(), "remote right arm holds", 0.02, "tp-teleop-arm-right", "HAPTIC_STATE"},
      {"teleop-arm-left", "tp-teleop-arm-left", {"tp-teleop-arm", "--side left"}, arm_stale.get(), "remote sim stops the arm", 0.02, "tp-remote-sim", "REMOTE_LEFT_ARM_COMMAND"},
      {"teleop-base", "tp-teleop-base", {"tp-teleop-base", "--config"}, base_stale.get(), "remote sim stops the base", 0.1, "tp-remote-sim", "REMOTE_BASE_COMMAND"},
      {"remote-sim", "tp-remote-sim", {"tp-remote-sim", "--config"}, left_cmd.get(), "teleop arm disables (robot gone)", 0.05, "tp-teleop-arm-left", "REMOTE_STATE"},
      {"platform", "tp-platform", {"tp-platform", "--config"}, base_cmd.get(), "teleop base disables", 0.1, "tp-teleop-base", "PLATFORM_STATE"},
      {"tracking", "", {"tp-tracking", "--config"}, tracking.get(), "platform flags tracking stale (odometry only)", 0.1, "tp-platform", "TRACKING_PLATFORM"},
      {"master-sim", "tp-master-sim", {"tp-master-sim", "--config"}, handle_hold.get(), "haptic arm holds (sensor stale)", 0.02, "tp-haptic-arm-left", "HAPTIC_SENSOR"},
  };
  for (const Victim& v : victims) {
    SCOPED_TRACE(v.name);
    const std::vector<pid_t> pids = FindProcesses(stack_->pid(), v.match);
    ASSERT_EQ(pids.size(), 1u) << "process " << v.name << " not found exactly once";
    // Nothing is in its safe state before the kill (the loop is closed).
    ASSERT_TRUE(WaitFor([&] { return !v.watch->currently_safe(); }, 20.0)) << "not running before the kill";
    const double t_kill = MonotonicSeconds();
    v.watch->Arm(t_kill);
    wheel_stale->Arm(t_kill);
    if (!v.process.empty()) ForgetHeartbeat(v.process);
    ASSERT_EQ(kill(pids[0], SIGKILL), 0);
    ASSERT_TRUE(WaitFor([&] { return !std::isnan(v.watch->safe_at()); }, 5.0)) << v.safe_action << " never";
    const double react = v.watch->safe_at() - t_kill;
    std::optional<heartbeat_t> record;
    ASSERT_TRUE(WaitFor([&] {
      record = LastHeartbeat(v.consumer);
      return record && record->stale_input == v.input && record->stale_detected_s > t_kill;
    }, 5.0)) << v.consumer << " published no record of " << v.input << " going stale";
    ExpectReactedInTheFirstCycleAfterTheWatchdog(*record, v, t_kill);
    // Restarted by tp-launch (a new pid), and the consumer resumes.
    ASSERT_TRUE(WaitFor([&] { const auto p = FindProcesses(stack_->pid(), v.match); return p.size() == 1 && p[0] != pids[0]; }, 10.0))
        << "not restarted";
    // An actuator-side process comes back holding: it moves again only after an enable.
    if (!v.process.empty()) {
      ASSERT_TRUE(WaitFor([&] { return HeartbeatState(v.process) == heartbeat_t::HOLD; }, 20.0))
          << v.process << " did not come back holding (state " << HeartbeatState(v.process) << ")";
      ASSERT_TRUE(Station("enable"));
    }
    ASSERT_TRUE(WaitFor([&] { return !std::isnan(v.watch->resumed_at()); }, 30.0)) << "never resumed";
    const double resume = v.watch->resumed_at() - t_kill;
    std::cout << "[ measured ] kill -9 " << v.name << ": " << v.safe_action << " after " << react * 1e3
              << " ms seen from here (stale time " << v.stale_s * 1e3 << " ms); resumed " << resume << " s after the kill\n";
    if (v.name == "master-sim") {
      // The simulated wheel modules went with it: the platform stopped too.
      EXPECT_FALSE(std::isnan(wheel_stale->safe_at())) << "platform did not see the wheel modules go";
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
}

// The e-stop as a state: engaged, every actuator-side process stops; one killed meanwhile comes
// back stopped (ESTOPPED, not merely holding); a release alone moves nothing; an enable resumes.
TEST_F(StackTest, AnEstopHoldsThroughARestartAndAReleaseAloneMovesNothing) {
  const std::vector<std::string> actuators = {"tp-remote-sim", "tp-teleop-base", "tp-teleop-arm-left",
                                              "tp-teleop-arm-right", "tp-haptic-arm-left",
                                              "tp-haptic-arm-right", "tp-platform", "tp-master-sim"};
  auto all_in = [&](int state) {
    for (const std::string& p : actuators)
      if (HeartbeatState(p) != state) return false;
    return true;
  };
  auto state_list = [&] {  // for the failure messages
    std::string out;
    for (const std::string& p : actuators) out += " " + p + "=" + std::to_string(HeartbeatState(p));
    return out;
  };
  auto none_stopped = [&] {  // every process heard, none stopped by the e-stop
    for (const std::string& p : actuators) {
      const int s = HeartbeatState(p);
      if (s < 0 || s == heartbeat_t::ESTOPPED || s == heartbeat_t::HOLD) return false;
    }
    return true;
  };
  std::mutex m;
  std::vector<remote_state_t> states;
  Subscriber<remote_state_t> remote(*bus_, "REMOTE_STATE");
  remote.OnMessage([&](const Sample<remote_state_t>& s) {
    std::lock_guard<std::mutex> lock(m);
    states.push_back(s.msg);
  });
  auto left_cmd = Watch::On<remote_arm_command_t>(*bus_, "REMOTE_LEFT_ARM_COMMAND",
                                                  [](const remote_arm_command_t& c) { return !c.enable; });
  left_cmd->Arm(0);
  WatchHeartbeats();
  ASSERT_NO_FATAL_FAILURE(StartStack(left_cmd.get()));
  ASSERT_TRUE(WaitFor(none_stopped, 20.0)) << "the stack's start did not enable every process:" << state_list();

  ASSERT_TRUE(Station("engage fault test"));
  ASSERT_TRUE(WaitFor([&] { return all_in(heartbeat_t::ESTOPPED); }, 10.0)) << "not every process stopped:" << state_list();
  const std::vector<pid_t> pids = FindProcesses(stack_->pid(), {"tp-teleop-arm", "--side left"});
  ASSERT_EQ(pids.size(), 1u);
  ForgetHeartbeat("tp-teleop-arm-left");
  ASSERT_EQ(kill(pids[0], SIGKILL), 0);
  ASSERT_TRUE(WaitFor([&] {
    const auto p = FindProcesses(stack_->pid(), {"tp-teleop-arm", "--side left"});
    return p.size() == 1 && p[0] != pids[0] && HeartbeatState("tp-teleop-arm-left") == heartbeat_t::ESTOPPED;
  }, 20.0)) << "the restarted process did not come back stopped";

  // Released: every process holds; the remote robot does not move while it does.
  ASSERT_TRUE(Station("release"));
  ASSERT_TRUE(WaitFor([&] { return all_in(heartbeat_t::HOLD); }, 10.0)) << "not every process holds:" << state_list();
  size_t from;
  {
    std::lock_guard<std::mutex> lock(m);
    from = states.size();
  }
  ASSERT_TRUE(WaitFor([&] { std::lock_guard<std::mutex> lock(m); return states.size() > from + 500; }, 20.0));
  {
    std::lock_guard<std::mutex> lock(m);
    const remote_state_t& a = states[from];
    const remote_state_t& b = states.back();
    EXPECT_LT(std::hypot(b.base_x - a.base_x, b.base_y - a.base_y), 1e-3) << "the base moved while holding";
    for (int j = 0; j < 7; ++j) {
      EXPECT_NEAR(b.q_left[j], a.q_left[j], 1e-3) << "left joint " << j << " moved while holding";
      EXPECT_NEAR(b.q_right[j], a.q_right[j], 1e-3) << "right joint " << j << " moved while holding";
    }
    EXPECT_TRUE(b.flags & remote_state_t::FLAG_ESTOP);
  }
  EXPECT_TRUE(left_cmd->currently_safe()) << "the remote arm was commanded while holding";

  // Enabled: the loop closes again, from where everything stands.
  left_cmd->Arm(MonotonicSeconds());
  ASSERT_TRUE(Station("enable"));
  EXPECT_TRUE(WaitFor(none_stopped, 20.0)) << "not every process was enabled:" << state_list();
  EXPECT_TRUE(WaitFor([&] { return !left_cmd->currently_safe(); }, 20.0)) << "the remote arm does not follow again";
}

TEST_F(StackTest, CuttingTheMasterOffMidMotionStopsTheRemoteRobotWithinAStatedDistance) {
  std::mutex m;
  std::vector<std::pair<double, remote_state_t>> states;
  Subscriber<remote_state_t> remote(*bus_, "REMOTE_STATE");
  remote.OnMessage([&](const Sample<remote_state_t>& s) {
    std::lock_guard<std::mutex> lock(m);
    states.emplace_back(s.receive_time_s, s.msg);
  });
  auto left_cmd = Watch::On<remote_arm_command_t>(*bus_, "REMOTE_LEFT_ARM_COMMAND",
                                                  [](const remote_arm_command_t& c) { return !c.enable; });
  left_cmd->Arm(0);
  ASSERT_NO_FATAL_FAILURE(StartStack(left_cmd.get()));
  // Wait until the remote base moves (the operator walks the paper's path).
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard<std::mutex> lock(m);
    return !states.empty() && std::hypot(states.back().second.base_vx, states.back().second.base_vy) > 0.1;
  }, 40.0)) << "the remote base never moved";
  // Cut: every master-site process stops sending (as if the link went down).
  std::vector<pid_t> master;
  for (const char* p : {"tp-master-sim", "tp-haptic-arm", "tp-platform", "tp-tracking"})
    for (pid_t pid : FindProcesses(stack_->pid(), {p})) master.push_back(pid);
  ASSERT_GE(master.size(), 5u);
  double v_cut = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    v_cut = std::hypot(states.back().second.base_vx, states.back().second.base_vy);
  }
  const double t_cut = MonotonicSeconds();
  for (pid_t pid : master) kill(pid, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  for (pid_t pid : master) kill(pid, SIGCONT);
  std::lock_guard<std::mutex> lock(m);
  // Base and hands: how far they went after the cut, and when they came to rest.
  const remote_state_t* at_cut = nullptr;
  double base_travel = 0, hand_travel = 0, t_rest = NAN;
  for (const auto& [t, s] : states) {
    if (t < t_cut) continue;
    if (!at_cut) at_cut = &s;
    if (t > t_cut + 2.9) break;
    base_travel = std::max(base_travel, std::hypot(s.base_x - at_cut->base_x, s.base_y - at_cut->base_y));
    for (int i = 0; i < 3; ++i) {
      hand_travel = std::max(hand_travel, std::abs(s.p_WH_left[i] - at_cut->p_WH_left[i]));
      hand_travel = std::max(hand_travel, std::abs(s.p_WH_right[i] - at_cut->p_WH_right[i]));
    }
    const bool at_rest = std::hypot(s.base_vx, s.base_vy) < 1e-3;
    if (at_rest && std::isnan(t_rest)) t_rest = t;
    if (!at_rest) t_rest = NAN;
  }
  ASSERT_NE(at_cut, nullptr);
  // Stale time 0.1 s at the speed of the cut, then braking at 1 m/s^2 at least (the base brakes
  // at config/remote_robot.yaml base.max_accel_mps2, 2 m/s^2 since issue 20).
  const double bound = v_cut * 0.1 + v_cut * v_cut / (2 * 1.0);
  std::cout << "[ measured ] master cut off at base speed " << v_cut << " m/s: base travelled " << base_travel
            << " m after the cut (bound " << bound << " m + 5 cm), at rest "
            << (std::isnan(t_rest) ? -1.0 : t_rest - t_cut) << " s after the cut; hands moved at most "
            << hand_travel << " m\n";
  EXPECT_LT(base_travel, bound + 0.05);
  EXPECT_FALSE(std::isnan(t_rest)) << "the base never came to rest";
  // The hands ride on the base and their arms stop on their own (handle state stale after 20 ms,
  // then the joints brake at their limits): at most the base's bound plus 5 cm. (Measured: about
  // twice the base's own travel, as the arms were reaching after the walking operator.)
  EXPECT_LT(hand_travel, bound + 0.05);
}

TEST_F(StackTest, FloodsOfHostileAndUnrelatedTrafficAreRejectedAndNothingUnsafeIsCommanded) {
  auto left_cmd = Watch::On<remote_arm_command_t>(*bus_, "REMOTE_LEFT_ARM_COMMAND",
                                                  [](const remote_arm_command_t& c) { return !c.enable; });
  left_cmd->Arm(0);
  std::atomic<int64_t> bad_commands{0}, commands{0};
  Subscriber<remote_arm_command_t> cmd(*bus_, "REMOTE_LEFT_ARM_COMMAND");
  cmd.OnMessage([&](const Sample<remote_arm_command_t>& s) {
    ++commands;
    if (s.msg.q[1] == 50.0) return;  // the test's own hostile command
    for (int j = 0; j < 7; ++j)
      if (!std::isfinite(s.msg.q[j]) || !std::isfinite(s.msg.qd[j]) || std::abs(s.msg.qd[j]) > 20) ++bad_commands;
  });
  // The remote left arm's joint 2 (limits +-170 deg): the hostile command asks for 50 rad, which
  // the robot's own joint clamp would turn into 170 deg; the operator's hands keep it far below.
  std::atomic<double> q2_max{0};
  Subscriber<remote_state_t> robot(*bus_, "REMOTE_STATE");
  std::atomic<double> sim_time{NAN};  // the simulation's own clock, to see it keep running
  std::atomic<double> last_state_s{NAN}, state_gap_max_s{0};
  robot.OnMessage([&](const Sample<remote_state_t>& s) {
    if (s.msg.base_x > 1e3 || s.msg.sim_time_s <= 0) return;  // the test's own hostile state
    q2_max = std::max(q2_max.load(), std::abs(s.msg.q_left[1]));
    sim_time = s.msg.sim_time_s;
    if (!std::isnan(last_state_s.load()))
      state_gap_max_s = std::max(state_gap_max_s.load(), s.receive_time_s - last_state_s.load());
    last_state_s = s.receive_time_s;
  });
  std::mutex m;
  std::map<std::string, heartbeat_t> beats;
  Subscriber<heartbeat_t> hb(*bus_, "TP_HEARTBEAT", {}, Publishers::kMany);
  hb.OnMessage([&](const Sample<heartbeat_t>& s) {
    std::lock_guard<std::mutex> lock(m);
    beats[s.msg.process] = s.msg;
  });
  ASSERT_NO_FATAL_FAILURE(StartStack(left_cmd.get()));
  std::map<std::string, heartbeat_t> before;
  {
    std::lock_guard<std::mutex> lock(m);
    before = beats;
  }
  // Hostile traffic for 3 s: random bytes, truncated and oversized messages on our channels, valid
  // encodings with NaN and absurd values, and unrelated channels at a high rate.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  const double t_start = MonotonicSeconds(), sim_start = sim_time.load();
  const int64_t commands_start = commands.load();
  state_gap_max_s = 0;
  q2_max = 0;
  const double t_end = t_start + 3.0;
  int64_t sent = 0;
  haptic_state_t nan_state{};
  nan_state.p_WE_W[0] = NAN;
  nan_state.quat_WE[0] = 1;
  remote_state_t absurd{};
  absurd.base_x = 1e300;
  absurd.q_left[2] = INFINITY;
  std::vector<uint8_t> buf;
  while (MonotonicSeconds() < t_end) {
    for (const char* ch : {"HAPTIC_LEFT_STATE", "REMOTE_STATE", "PLATFORM_STATE", "REMOTE_LEFT_WRENCH",
                           "HAPTIC_LEFT_SENSOR", "TP_ESTOP", "CAN_PLATFORM_RX", "REMOTE_LEFT_ARM_COMMAND",
                           "REMOTE_BASE_COMMAND"}) {
      buf.resize(1 + byte(rng) * 4);
      for (auto& b : buf) b = static_cast<uint8_t>(byte(rng));
      bus_->Publish(ch, buf.data(), static_cast<int>(buf.size()));
      ++sent;
    }
    nan_state.seq = absurd.seq = sent;
    buf.resize(nan_state.getEncodedSize());
    nan_state.encode(buf.data(), 0, static_cast<int>(buf.size()));
    bus_->Publish("HAPTIC_LEFT_STATE", buf.data(), static_cast<int>(buf.size()));
    buf.resize(absurd.getEncodedSize());
    absurd.encode(buf.data(), 0, static_cast<int>(buf.size()));
    bus_->Publish("REMOTE_STATE", buf.data(), static_cast<int>(buf.size()));
    // A well-formed arm command that would throw the arm: joint 2 at 50 rad (far outside its
    // limits) at an absurd speed. The robot must reject it.
    remote_arm_command_t wild{};
    wild.seq = sent;
    wild.q[1] = 50.0;
    wild.qd[1] = 1e3;
    wild.enable = true;
    buf.resize(wild.getEncodedSize());
    wild.encode(buf.data(), 0, static_cast<int>(buf.size()));
    bus_->Publish("REMOTE_LEFT_ARM_COMMAND", buf.data(), static_cast<int>(buf.size()));
    buf.assign(1400, 0x55);
    for (int k = 0; k < 5; ++k) bus_->Publish("UNRELATED_BULK", buf.data(), static_cast<int>(buf.size()));
    sent += 8;
    // About 900 hostile messages/s on our channels and 500 unrelated 1.4 kB ones (0.7 MB/s): every
    // process of the stack receives all of them (one multicast group).
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const double real_time_factor = (sim_time.load() - sim_start) / (MonotonicSeconds() - t_start);
  const double state_gap_max = state_gap_max_s.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(bad_commands.load(), 0) << "a non-finite or absurd command was sent";
  // The arm controller kept publishing (3000 at its nominal 1 kHz; a stalled one sends none).
  EXPECT_GT(commands.load() - commands_start, 100);
  EXPECT_LT(q2_max.load(), 120.0 * M_PI / 180) << "the robot followed a hostile command";
  std::cout << "[ measured ] flood of " << sent << " hostile/unrelated messages in 3 s\n";
  for (const char* p : {"tp-teleop-arm-left", "tp-haptic-arm-left", "tp-platform", "tp-remote-sim"}) {
    SCOPED_TRACE(p);
    ASSERT_TRUE(beats.count(p) && before.count(p));
    const heartbeat_t& a = before[p];
    const heartbeat_t& b = beats[p];
    EXPECT_GT(b.rx_rejected, a.rx_rejected) << "rejections are counted in the heartbeat";
    EXPECT_NE(b.state, int8_t{heartbeat_t::FAULT});
    EXPECT_NE(b.state, int8_t{heartbeat_t::ESTOPPED}) << "random bytes must never decode into an e-stop";
    std::cout << "[ measured ] " << p << ": rejected " << b.rx_rejected - a.rx_rejected
              << ", loop period p99 " << b.period_p99_s * 1e3 << " ms (target " << b.period_target_s * 1e3
              << " ms), compute p50 " << b.compute_p50_s * 1e3 << " ms, overruns +" << b.overruns - a.overruns
              << "\n";
  }
  std::cout << "[ measured ] tp-remote-sim: real-time factor " << real_time_factor
            << " during the flood, REMOTE_STATE gap at most " << state_gap_max * 1e3 << " ms\n";
  // Loop periods, the state stream's gaps and the real-time factor depend on the machine's load:
  // they are printed here and measured in the benchmarks. What must hold is that the simulation
  // kept running.
  EXPECT_GT(sim_time.load(), sim_start) << "the remote simulation stalled";
  std::cout << "[ measured ] arm joint 2 at most " << q2_max.load() * 180 / M_PI << " deg during the flood\n";
}

}  // namespace
}  // namespace tp
