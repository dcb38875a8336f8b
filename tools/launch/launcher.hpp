#pragma once
// tp-launch: starts the processes of a stack in order, prefixes their output, restarts crashed
// processes according to their policy (with backoff), and stops all of them on request. The
// stack file itself is read by common/config/stack.hpp.
#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

#include "common/config/stack.hpp"

namespace tp {

struct LaunchOptions {
  std::string group;                  // only processes of this group (and group-less ones)
  bool prefix_output = true;
};

class Launcher {
 public:
  Launcher(StackSpec stack, LaunchOptions options);
  ~Launcher();
  // Runs until a stop signal arrives, a stop_stack_on_exit process exits, or every process has
  // ended for good. Returns the exit code for tp-launch (0 clean; 1 if a process failed for good).
  int Run();

 private:
  struct Child;
  void Start(Child& c);
  void PumpOutput(int timeout_ms);
  void Reap();
  void StopAll();
  StackSpec stack_;
  LaunchOptions options_;
  std::vector<Child*> children_;
  bool stop_ = false;
  int exit_code_ = 0;
};

}  // namespace tp
