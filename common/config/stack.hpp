#pragma once
// Stack files (config/stacks/*.yaml): the processes of one site or demo, their restart policy,
// the LCM URL and environment. Read by tp-launch, which runs them, and by tp-log, which records
// the files a stack's commands name.
#include <map>
#include <string>
#include <vector>

#include "common/config/config.hpp"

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

}  // namespace tp
