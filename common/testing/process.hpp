#pragma once
// Test helper: child processes with output to files, signals, and waits with deadlines.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace tp::testutil {

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Polls `condition` every 10 ms until it holds or timeout_s passes. Returns whether it held.
inline bool WaitFor(const std::function<bool()>& condition, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

class Child {
 public:
  // Starts argv[0] (looked up in PATH) with stdout and stderr appended to the given files
  // ("" = inherit).
  explicit Child(std::vector<std::string> argv, const std::string& out_path = "",
                 const std::string& err_path = "")
      : argv_(std::move(argv)), out_path_(out_path) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (!out_path.empty())
      posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (!err_path.empty())
      posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (auto& a : argv_) args.push_back(a.data());
    args.push_back(nullptr);
    const int rc = posix_spawnp(&pid_, args[0], &fa, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("cannot start " + argv_[0]);
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      Wait(5.0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  void Signal(int sig) { ::kill(pid_, sig); }
  // Exit code (or 128 + signal) once the child ended within timeout_s; nullopt if still running.
  std::optional<int> Wait(double timeout_s) {
    if (status_) return status_;
    WaitFor(
        [&] {
          int st = 0;
          if (waitpid(pid_, &st, WNOHANG) == pid_)
            status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
          return status_.has_value();
        },
        timeout_s);
    return status_;
  }
  std::string Output() const { return ReadFile(out_path_); }

 private:
  std::vector<std::string> argv_;
  std::string out_path_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// Runs a program to completion (at most timeout_s, then SIGKILL) and returns its stdout.
inline std::string RunAndCapture(const std::vector<std::string>& argv, const std::string& out_path,
                                 double timeout_s, int* exit_code = nullptr,
                                 const std::string& err_path = "") {
  Child c(argv, out_path, err_path);
  auto rc = c.Wait(timeout_s);
  if (!rc) {
    c.Signal(SIGKILL);
    rc = c.Wait(5.0);
  }
  if (exit_code) *exit_code = rc.value_or(-1);
  return c.Output();
}

}  // namespace tp::testutil
