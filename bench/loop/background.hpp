#pragma once
// Background processes for the loop benchmark: CPU hogs and arbitrary commands (a stack under
// tp-launch, or the process whose heartbeat is measured). All are stopped by pid on destruction.
#include <sys/types.h>

#include <string>
#include <vector>

namespace tp::bench {

class Background {
 public:
  Background() = default;
  ~Background();
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  // Forks n processes that spin on arithmetic over a 4 MiB buffer (CPU and cache load) at normal
  // scheduling. They die with this process (PR_SET_PDEATHSIG). Throws std::runtime_error if fork fails.
  void StartBusy(int n);
  // Starts `command` with /bin/sh -c in its own process group. Throws if fork fails.
  void StartCommand(const std::string& command);
  // True while the i-th command (in StartCommand order) has not exited.
  bool CommandAlive(size_t i);
  // SIGTERM to every process group, waits up to grace_s for them to exit, then SIGKILL.
  void StopAll(double grace_s = 5.0);

  int busy_count() const { return static_cast<int>(busy_.size()); }
  const std::vector<std::string>& commands() const { return commands_; }

 private:
  std::vector<pid_t> busy_;
  std::vector<pid_t> command_pids_;
  std::vector<bool> command_exited_;
  std::vector<bool> command_stopped_;
  std::vector<std::string> commands_;
};

}  // namespace tp::bench
