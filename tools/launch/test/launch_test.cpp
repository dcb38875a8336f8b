// Multi-process tests of tp-launch: start order, output prefixes, restart after kill -9,
// clean shutdown with no orphans, groups, stack file errors.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/runtime/clock.hpp"
#include "tools/launch/launcher.hpp"

namespace fs = std::filesystem;

namespace tp {
namespace {

class LaunchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tp_launch_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    fs::remove_all(dir_);
  }
  std::string Write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // Starts tp-launch with the stack; output goes to dir_/out.txt.
  void Launch(const std::string& stack, const std::vector<std::string>& extra = {}) {
    const std::string out = (dir_ / "out.txt").string();
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      FILE* f = freopen(out.c_str(), "w", stdout);
      (void)f;
      dup2(STDOUT_FILENO, STDERR_FILENO);
      std::vector<std::string> args = {"tp-launch", stack};
      args.insert(args.end(), extra.begin(), extra.end());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execvp("tp-launch", argv.data());
      _exit(127);
    }
  }
  std::string Output() const {
    std::ifstream in(dir_ / "out.txt");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::vector<pid_t> Pids(const std::string& file) const {
    std::ifstream in(dir_ / file);
    std::vector<pid_t> pids;
    for (pid_t p; in >> p;) pids.push_back(p);
    return pids;
  }
  static bool WaitFor(const std::function<bool()>& cond, double timeout_s = 10.0) {
    const double deadline = MonotonicSeconds() + timeout_s;
    while (MonotonicSeconds() < deadline) {
      if (cond()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return cond();
  }
  static bool Alive(pid_t pid) {
    if (kill(pid, 0) != 0) return false;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string s;
    std::getline(stat, s);
    const auto close = s.rfind(')');
    return close == std::string::npos || s.substr(close + 2, 1) != "Z";  // zombies are dead
  }
  // Waits for tp-launch to exit; returns its exit code (or -1 on timeout).
  int WaitExit(double timeout_s = 10.0) {
    int status = 0;
    const bool done = WaitFor([&] { return waitpid(pid_, &status, WNOHANG) == pid_; }, timeout_s);
    if (!done) return -1;
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string D() const { return dir_.string(); }

  fs::path dir_;
  pid_t pid_ = -1;
};

TEST_F(LaunchTest, StartsProcessesInOrderAndPrefixesTheirOutput) {
  const auto stack = Write("s.yaml", R"(
name: order
processes:
  - {name: first, command: [sh, -c, "echo hello from first"], restart: never, start_delay_s: 0.2}
  - {name: second, command: [sh, -c, "echo hello from second; echo bye >&2"], restart: never}
)");
  Launch(stack);
  EXPECT_EQ(WaitExit(), 0);
  const auto out = Output();
  const auto a = out.find("[first] hello from first");
  const auto b = out.find("[second] hello from second");
  ASSERT_NE(a, std::string::npos) << out;
  ASSERT_NE(b, std::string::npos) << out;
  EXPECT_LT(a, b);
  EXPECT_NE(out.find("[second] bye"), std::string::npos) << out;
}

TEST_F(LaunchTest, RestartsAProcessKilledWithSigkillAndStopsCleanly) {
  const auto stack = Write("s.yaml", R"(
name: restart
processes:
  - name: worker
    command: [sh, -c, "echo $$ >> )" + D() + R"(/pids; exec sleep 1000"]
    restart: on-failure
    backoff_initial_s: 0.1
)");
  Launch(stack);
  ASSERT_TRUE(WaitFor([&] { return Pids("pids").size() == 1; }));
  const pid_t first = Pids("pids")[0];
  ASSERT_EQ(kill(first, SIGKILL), 0);
  ASSERT_TRUE(WaitFor([&] { return Pids("pids").size() == 2; })) << Output();
  const pid_t second = Pids("pids")[1];
  EXPECT_NE(first, second);
  EXPECT_TRUE(Alive(second));
  EXPECT_NE(Output().find("[worker]"), std::string::npos);
  kill(pid_, SIGTERM);
  EXPECT_EQ(WaitExit(), 0);
  EXPECT_FALSE(Alive(second));
}

TEST_F(LaunchTest, SigtermLeavesNoOrphansIncludingGrandchildren) {
  const auto stack = Write("s.yaml", R"(
name: orphans
processes:
  - name: parent
    command: [sh, -c, "sleep 1000 & echo $! >> )" + D() + R"(/gpids; echo $$ >> )" + D() + R"(/pids; wait"]
  - name: direct
    command: [sh, -c, "echo $$ >> )" + D() + R"(/pids; exec sleep 1000"]
)");
  Launch(stack);
  ASSERT_TRUE(WaitFor([&] { return Pids("pids").size() == 2 && Pids("gpids").size() == 1; }));
  std::vector<pid_t> all = Pids("pids");
  all.push_back(Pids("gpids")[0]);
  for (pid_t p : all) EXPECT_TRUE(Alive(p)) << p;
  kill(pid_, SIGTERM);
  EXPECT_EQ(WaitExit(), 0);
  for (pid_t p : all) EXPECT_TRUE(WaitFor([&] { return !Alive(p); }, 2.0)) << "orphan " << p;
}

TEST_F(LaunchTest, ChildrenDieWhenTheLauncherIsKilled) {
  const auto stack = Write("s.yaml", R"(
processes:
  - name: direct
    command: [sh, -c, "echo $$ >> )" + D() + R"(/pids; exec sleep 1000"]
)");
  Launch(stack);
  ASSERT_TRUE(WaitFor([&] { return Pids("pids").size() == 1; }));
  const pid_t child = Pids("pids")[0];
  kill(pid_, SIGKILL);
  WaitExit();
  EXPECT_TRUE(WaitFor([&] { return !Alive(child); }, 5.0));
}

TEST_F(LaunchTest, StopStackOnExitEndsEverything) {
  const auto stack = Write("s.yaml", R"(
processes:
  - name: server
    command: [sh, -c, "echo $$ >> )" + D() + R"(/pids; exec sleep 1000"]
  - name: scenario
    command: [sh, -c, "sleep 0.3; exit 0"]
    stop_stack_on_exit: true
)");
  Launch(stack);
  EXPECT_EQ(WaitExit(), 0);
  ASSERT_EQ(Pids("pids").size(), 1u);
  EXPECT_TRUE(WaitFor([&] { return !Alive(Pids("pids")[0]); }, 2.0));
}

TEST_F(LaunchTest, ACrashedStopStackProcessIsRestartedAndEndsTheStackWhenItFinishes) {
  // First run crashes (no marker yet), the restart finishes cleanly and ends the stack.
  const auto stack = Write("s.yaml", R"(
processes:
  - name: server
    command: [sh, -c, "exec sleep 1000"]
  - name: scenario
    command: [sh, -c, "echo run >> )" + D() + R"(/runs; if [ -f )" + D() + R"(/crashed ]; then exit 0; fi; touch )" + D() + R"(/crashed; kill -9 $$"]
    stop_stack_on_exit: true
)");
  Launch(stack);
  EXPECT_EQ(WaitExit(), 0);
  std::ifstream runs(D() + "/runs");
  std::stringstream text;
  text << runs.rdbuf();
  EXPECT_EQ(text.str(), "run\nrun\n");
}

TEST_F(LaunchTest, GroupsSelectTheHalfOfTheStackToStart) {
  const auto stack = Write("s.yaml", R"(
processes:
  - {name: m, group: master, command: [sh, -c, "echo master-side"], restart: never}
  - {name: t, group: teleoperator, command: [sh, -c, "echo remote-side"], restart: never}
  - {name: both, command: [sh, -c, "echo everywhere"], restart: never}
)");
  Launch(stack, {"--group", "teleoperator"});
  EXPECT_EQ(WaitExit(), 0);
  const auto out = Output();
  EXPECT_EQ(out.find("master-side"), std::string::npos) << out;
  EXPECT_NE(out.find("remote-side"), std::string::npos) << out;
  EXPECT_NE(out.find("everywhere"), std::string::npos) << out;
}

TEST_F(LaunchTest, GivesUpAfterMaxRestartsAndFails) {
  const auto stack = Write("s.yaml", R"(
processes:
  - {name: crash, command: [sh, -c, "exit 3"], max_restarts: 2, backoff_initial_s: 0.01}
)");
  Launch(stack);
  EXPECT_EQ(WaitExit(), 1);
  const auto out = Output();
  EXPECT_NE(out.find("restarting in"), std::string::npos) << out;
  EXPECT_NE(out.find("not restarting"), std::string::npos) << out;
}

TEST_F(LaunchTest, StackFileErrorsNameFileAndKey) {
  auto err = [&](const std::string& text) {
    const auto f = Write("bad.yaml", text);
    try {
      LoadStack(f, {});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("processes:\n  - {name: a}\n").find("processes[0].command"), std::string::npos);
  EXPECT_NE(err("processes:\n  - {name: a, command: [x], restart: sometimes}\n").find("restart"),
            std::string::npos);
  EXPECT_NE(err("processes:\n  - {name: a, command: [x], colour: red}\n").find("processes[0].colour"),
            std::string::npos);
  EXPECT_NE(err("processes:\n  - {name: a, command: [\"${NOPE_NOT_SET}\"]}\n").find("NOPE_NOT_SET"),
            std::string::npos);
  EXPECT_NE(err("name: x\n").find("no processes"), std::string::npos);
  EXPECT_NE(err("processes:\n  - {name: a, command: [x]}\n  - {name: a, command: [y]}\n")
                .find("duplicate"),
            std::string::npos);
}

TEST(ExpandVars, UsesVarsThenEnvironmentThenDefaults) {
  setenv("TP_TEST_VAR", "env", 1);
  EXPECT_EQ(ExpandVars("${A}/${TP_TEST_VAR}/${B:-dflt}", {{"A", "var"}}, "here"), "var/env/dflt");
}

}  // namespace
}  // namespace tp

namespace tp {
namespace {

TEST(LoadStack, ExtendsAnotherStackWithItsOwnGroupUrlAndVars) {
  const auto dir = std::filesystem::temp_directory_path() / ("tp_extends_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "base.yaml") << R"(
name: base
lcm_url: "udpm://239.255.76.67:7667?ttl=0"
vars: {WHO: base}
processes:
  - {name: a, group: master, command: [echo, "${WHO}"]}
  - {name: b, group: teleoperator, command: [echo, b]}
)";
  std::ofstream(dir / "site.yaml") << R"(
name: site
extends: base.yaml
group: master
lcm_url: "udpm://239.255.76.67:7667?ttl=1"
vars: {WHO: site}
)";
  const StackSpec s = LoadStack((dir / "site.yaml").string(), {});
  EXPECT_EQ(s.name, "site");
  EXPECT_EQ(s.default_group, "master");
  EXPECT_EQ(s.lcm_url, "udpm://239.255.76.67:7667?ttl=1");
  ASSERT_EQ(s.processes.size(), 2u);
  EXPECT_EQ(s.processes[0].command[1], "site");
  std::filesystem::remove_all(dir);
}

TEST(LoadStack, TheShippedStacksLoad) {
  const std::string root = std::getenv("TP_ROOT") ? std::getenv("TP_ROOT") : ".";
  for (const char* name : {"loopback", "master", "teleoperator"}) {
    const StackSpec s = LoadStack(root + "/config/stacks/" + name + ".yaml", {{"TP_ROOT", root}});
    EXPECT_GE(s.processes.size(), 9u) << name;
  }
  EXPECT_EQ(LoadStack(root + "/config/stacks/master.yaml", {}).default_group, "master");
  EXPECT_EQ(LoadStack(root + "/config/stacks/teleoperator.yaml", {}).default_group, "teleoperator");
}

}  // namespace
}  // namespace tp
