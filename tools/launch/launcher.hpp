#pragma once
// tp-launch: starts the processes of a stack in order, prefixes their output, restarts crashed
// processes according to their policy (with backoff), and stops all of them on request.
#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

#include "common/runtime/config.hpp"

namespace tp {

enum class RestartPolicy { kNever, kOnFailure, kAlways };

struct ProcessSpec {
  std::string name;
  std::string group;                  // "master", "teleoperator", ... ("" = every group)
  std::vector<std::string> command;   // argv, after ${VAR} expansion
  RestartPolicy restart = RestartPolicy::kOnFailure;
  int max_restarts = 10;              // restarts allowed within the stack's lifetime
  double backoff_initial_s = 0.2;     // first restart delay; doubles up to backoff_max_s
  double backoff_max_s = 5.0;
  double start_delay_s = 0.0;         // wait after starting this process before the next one
  double stop_timeout_s = 3.0;        // SIGTERM -> SIGKILL grace time
  bool stop_stack_on_exit = false;    // when this process finishes (or fails without a restart left),
                                      // stop the whole stack; a crash is restarted per `restart`
};

struct StackSpec {
  std::string name;
  std::string file;
  std::string lcm_url;                // exported to children as TP_LCM_URL
  std::string default_group;          // group started when --group is not given ("" = all)
  std::map<std::string, std::string> env;
  std::vector<ProcessSpec> processes;
};

// Loads a stack file. A stack may `extends: OTHER.yaml` (relative to its own folder): it takes the
// other stack's processes and overrides name, lcm_url, vars, env and `group` (the default group).
// `vars` extend the environment for ${VAR} expansion in commands (TP_ROOT is
// always defined). Throws ConfigError naming the file and key.
StackSpec LoadStack(const std::string& path, const std::map<std::string, std::string>& vars);

// Expands ${NAME} from vars, then the environment; unknown names are an error naming `where`.
std::string ExpandVars(const std::string& text, const std::map<std::string, std::string>& vars,
                       const std::string& where);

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
