#include "bench/loop/background.hpp"

#include <errno.h>
#include <signal.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/runtime/clock.hpp"

namespace tp::bench {
namespace {

[[noreturn]] void Spin() {
  std::vector<uint64_t> buffer(4 * 1024 * 1024 / sizeof(uint64_t), 1);
  volatile uint64_t sink = 0;
  uint64_t x = 88172645463325252ull;
  for (;;) {
    for (auto& v : buffer) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      v += x;
    }
    sink = sink + buffer[x % buffer.size()];
  }
}

pid_t ForkOrThrow() {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + strerror(errno));
  return pid;
}

// Waits for pid without blocking; true once it has exited (and was reaped).
bool Reaped(pid_t pid) {
  int status = 0;
  const pid_t r = waitpid(pid, &status, WNOHANG);
  return r == pid || (r < 0 && errno == ECHILD);
}

}  // namespace

Background::~Background() { StopAll(); }

void Background::StartBusy(int n) {
  for (int i = 0; i < n; ++i) {
    const pid_t pid = ForkOrThrow();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      signal(SIGTERM, SIG_DFL);
      signal(SIGINT, SIG_DFL);
      Spin();
    }
    busy_.push_back(pid);
  }
}

void Background::StartCommand(const std::string& command) {
  const pid_t pid = ForkOrThrow();
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    signal(SIGTERM, SIG_DFL);
    signal(SIGINT, SIG_DFL);
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent, so signalling the group cannot race the child
  command_pids_.push_back(pid);
  command_exited_.push_back(false);
  command_stopped_.push_back(false);
  commands_.push_back(command);
}

bool Background::CommandAlive(size_t i) {
  if (i >= command_pids_.size()) return false;
  if (!command_exited_[i] && Reaped(command_pids_[i])) command_exited_[i] = true;
  return !command_exited_[i];
}

void Background::StopAll(double grace_s) {
  for (pid_t pid : busy_) kill(pid, SIGKILL);  // stateless hogs: no clean stop needed
  for (pid_t pid : busy_) waitpid(pid, nullptr, 0);
  busy_.clear();
  // The whole group, even when its leader (the shell) already exited: members may remain.
  for (size_t i = 0; i < command_pids_.size(); ++i) {
    if (!command_stopped_[i]) kill(-command_pids_[i], SIGTERM);
  }
  const double deadline = MonotonicSeconds() + grace_s;
  for (size_t i = 0; i < command_pids_.size(); ++i) {
    while (CommandAlive(i) && MonotonicSeconds() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (CommandAlive(i)) {
      kill(-command_pids_[i], SIGKILL);
      waitpid(command_pids_[i], nullptr, 0);
      command_exited_[i] = true;
    }
    command_stopped_[i] = true;
  }
}

}  // namespace tp::bench
