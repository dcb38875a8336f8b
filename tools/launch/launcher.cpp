#include "tools/launch/launcher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <spdlog/spdlog.h>

#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"

namespace tp {

std::string ExpandVars(const std::string& text, const std::map<std::string, std::string>& vars,
                       const std::string& where) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '$' && i + 1 < text.size() && text[i + 1] == '{') {
      const size_t end = text.find('}', i + 2);
      if (end == std::string::npos) throw ConfigError(where + ": unterminated ${ in '" + text + "'");
      std::string name = text.substr(i + 2, end - i - 2);
      std::string fallback;
      bool has_fallback = false;
      if (const size_t dash = name.find(":-"); dash != std::string::npos) {
        fallback = name.substr(dash + 2);
        name = name.substr(0, dash);
        has_fallback = true;
      }
      if (auto it = vars.find(name); it != vars.end()) {
        out += it->second;
      } else if (const char* e = std::getenv(name.c_str())) {
        out += e;
      } else if (has_fallback) {
        out += fallback;
      } else {
        throw ConfigError(where + ": variable ${" + name + "} is not defined (pass --var " + name +
                          "=VALUE or set it in the environment)");
      }
      i = end + 1;
    } else {
      out += text[i++];
    }
  }
  return out;
}

StackSpec LoadStack(const std::string& path, const std::map<std::string, std::string>& vars_in) {
  auto root = ConfigNode::LoadFile(path);
  auto vars = vars_in;
  if (!vars.count("TP_ROOT")) {
    const char* r = std::getenv("TP_ROOT");
    vars["TP_ROOT"] = r ? r : ".";
  }
  const std::string base = root.Get<std::string>("extends", "");
  if (!base.empty()) {
    const std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/'));
    const std::string base_path = base[0] == '/' ? base : dir + "/" + base;
    // The extending file's vars win over the base's defaults.
    std::map<std::string, std::string> merged = vars;
    const ConfigNode own_vars = root.Child("vars");
    for (const auto& key : own_vars.Keys()) {
      if (!merged.count(key)) merged[key] = ExpandVars(own_vars.Get<std::string>(key, ""), merged, path + ": vars." + key);
    }
    StackSpec s = LoadStack(base_path, merged);
    s.file = path;
    s.name = root.Get<std::string>("name", s.name);
    if (root.Has("lcm_url")) s.lcm_url = ExpandVars(root.Get<std::string>("lcm_url", ""), merged, path + ": lcm_url");
    s.default_group = root.Get<std::string>("group", s.default_group);
    const ConfigNode env_section = root.Child("env");
    for (const auto& key : env_section.Keys()) {
      s.env[key] = ExpandVars(env_section.Get<std::string>(key, ""), merged, path + ": env." + key);
    }
    if (root.Has("processes")) root.Fail("processes", "a stack that extends another cannot add processes");
    root.CheckAllKeysUsed();
    return s;
  }
  StackSpec s;
  s.file = path;
  s.name = root.Get<std::string>("name", path);
  s.default_group = root.Get<std::string>("group", "");
  const ConfigNode var_section = root.Child("vars");
  for (const auto& key : var_section.Keys()) {
    const std::string value = var_section.Get<std::string>(key, "");
    if (!vars.count(key)) vars[key] = ExpandVars(value, vars, path + ": vars." + key);
  }
  s.lcm_url = ExpandVars(root.Get<std::string>("lcm_url", ""), vars, path + ": lcm_url");
  const ConfigNode env_section = root.Child("env");
  for (const auto& key : env_section.Keys()) {
    s.env[key] = ExpandVars(env_section.Get<std::string>(key, ""), vars, path + ": env." + key);
  }
  for (const auto& p : root.Children("processes")) {
    ProcessSpec ps;
    ps.name = p.Require<std::string>("name");
    ps.group = p.Get<std::string>("group", "");
    if (!p.Has("command")) p.Fail("command", "required key is missing; add e.g. [tp-platform, --config, FILE]");
    const YAML::Node cmd = p.yaml()["command"];
    if (!cmd.IsSequence() || cmd.size() == 0) {
      p.Fail("command", "expected a non-empty list like [tp-platform, --config, FILE]");
    }
    for (size_t i = 0; i < cmd.size(); ++i) {
      if (!cmd[i].IsScalar()) p.Fail("command", "every argument must be a string");
      ps.command.push_back(ExpandVars(cmd[i].Scalar(), vars, path + ": " + p.path("command")));
    }
    const std::string r = p.GetChoice("restart", "on-failure", {"never", "on-failure", "always"});
    ps.restart = r == "never" ? RestartPolicy::kNever
                 : r == "always" ? RestartPolicy::kAlways
                                 : RestartPolicy::kOnFailure;
    ps.max_restarts = p.Get("max_restarts", ps.max_restarts, Range{0, 1000});
    ps.backoff_initial_s = p.Get("backoff_initial_s", ps.backoff_initial_s, Range{0.0, 60});
    ps.backoff_max_s = p.Get("backoff_max_s", ps.backoff_max_s, Range{0.0, 600});
    ps.start_delay_s = p.Get("start_delay_s", ps.start_delay_s, Range{0.0, 60});
    ps.stop_timeout_s = p.Get("stop_timeout_s", ps.stop_timeout_s, Range{0.0, 60});
    ps.stop_stack_on_exit = p.Get("stop_stack_on_exit", false);
    for (const auto& existing : s.processes) {
      if (existing.name == ps.name) p.Fail("name", "duplicate process name '" + ps.name + "'");
    }
    s.processes.push_back(std::move(ps));
  }
  if (s.processes.empty()) throw ConfigError(path + ": key 'processes': the stack has no processes");
  root.CheckAllKeysUsed();
  return s;
}

struct Launcher::Child {
  ProcessSpec spec;
  pid_t pid = -1;
  int out_fd = -1;          // merged stdout+stderr of the child
  std::string partial;      // incomplete last line
  int restarts = 0;
  double backoff_s = 0;
  double started_at = 0;
  double restart_at = -1;   // >= 0: pending restart time
  bool done = false;        // ended for good
};

Launcher::Launcher(StackSpec stack, LaunchOptions options)
    : stack_(std::move(stack)), options_(std::move(options)) {
  if (options_.group.empty()) options_.group = stack_.default_group;
  for (const auto& p : stack_.processes) {
    if (!options_.group.empty() && !p.group.empty() && p.group != options_.group) continue;
    auto* c = new Child;
    c->spec = p;
    c->backoff_s = p.backoff_initial_s;
    children_.push_back(c);
  }
  if (children_.empty()) {
    throw ConfigError(stack_.file + ": no process belongs to group '" + options_.group + "'");
  }
}

Launcher::~Launcher() {
  StopAll();
  for (auto* c : children_) delete c;
}

void Launcher::Start(Child& c) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    spdlog::error("[{}] pipe failed: {}", c.spec.name, strerror(errno));
    return;
  }
  const pid_t launcher_pid = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    spdlog::error("[{}] fork failed: {}", c.spec.name, strerror(errno));
    close(fds[0]);
    close(fds[1]);
    return;
  }
  if (pid == 0) {
    // Child: own process group (so the whole subtree can be signalled), die with the launcher.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != launcher_pid) _exit(127);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    if (!stack_.lcm_url.empty()) setenv("TP_LCM_URL", stack_.lcm_url.c_str(), 1);
    for (const auto& [k, v] : stack_.env) setenv(k.c_str(), v.c_str(), 1);
    setenv("TP_PROCESS_NAME", c.spec.name.c_str(), 1);
    std::vector<char*> argv;
    for (auto& a : c.spec.command) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    fprintf(stderr, "tp-launch: cannot start '%s': %s\n", argv[0], strerror(errno));
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent, so there is no race with signalling
  close(fds[1]);
  c.pid = pid;
  c.out_fd = fds[0];
  c.started_at = MonotonicSeconds();
  c.restart_at = -1;
  spdlog::info("[{}] started (pid {})", c.spec.name, pid);
}

void Launcher::PumpOutput(int timeout_ms) {
  std::vector<pollfd> pfds;
  std::vector<Child*> owners;
  for (auto* c : children_) {
    if (c->out_fd >= 0) {
      pfds.push_back({c->out_fd, POLLIN, 0});
      owners.push_back(c);
    }
  }
  if (pfds.empty()) {
    usleep(timeout_ms * 1000);
    return;
  }
  if (poll(pfds.data(), pfds.size(), timeout_ms) <= 0) return;
  char buf[4096];
  for (size_t i = 0; i < pfds.size(); ++i) {
    if (!(pfds[i].revents & (POLLIN | POLLHUP))) continue;
    Child& c = *owners[i];
    const ssize_t n = read(c.out_fd, buf, sizeof(buf));
    if (n <= 0) {
      if (!c.partial.empty()) printf("[%s] %s\n", c.spec.name.c_str(), c.partial.c_str());
      c.partial.clear();
      close(c.out_fd);
      c.out_fd = -1;
      continue;
    }
    c.partial.append(buf, n);
    size_t nl;
    while ((nl = c.partial.find('\n')) != std::string::npos) {
      if (options_.prefix_output) {
        printf("[%s] %.*s\n", c.spec.name.c_str(), static_cast<int>(nl), c.partial.data());
      } else {
        printf("%.*s\n", static_cast<int>(nl), c.partial.data());
      }
      c.partial.erase(0, nl + 1);
    }
    fflush(stdout);
  }
}

void Launcher::Reap() {
  int status;
  pid_t pid;
  while ((pid = waitpid(-1, &status, WNOHANG)) > 0) {
    for (auto* c : children_) {
      if (c->pid != pid) continue;
      c->pid = -1;
      // Anything left in the child's process group (grandchildren) goes with it.
      kill(-pid, SIGKILL);
      const bool failed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
      const std::string how = WIFEXITED(status)
                                  ? "exited with code " + std::to_string(WEXITSTATUS(status))
                                  : std::string("killed by signal ") + strsignal(WTERMSIG(status));
      if (stop_) break;
      const bool want = c->spec.restart == RestartPolicy::kAlways ||
                        (c->spec.restart == RestartPolicy::kOnFailure && failed);
      const bool restart = want && c->restarts < c->spec.max_restarts;
      // A process that ends the stack does so when it finishes (or fails for good); a crash it
      // may be restarted from is restarted like any other.
      if (c->spec.stop_stack_on_exit && (!failed || !restart)) {
        spdlog::info("[{}] {}; stopping the stack", c->spec.name, how);
        if (failed) exit_code_ = 1;
        stop_ = true;
        break;
      }
      if (restart) {
        const double now = MonotonicSeconds();
        if (now - c->started_at > 10.0) c->backoff_s = c->spec.backoff_initial_s;  // ran stably
        c->restart_at = now + c->backoff_s;
        spdlog::warn("[{}] {}; restarting in {:.2f} s ({}/{})", c->spec.name, how, c->backoff_s,
                     c->restarts + 1, c->spec.max_restarts);
        c->backoff_s = std::min(c->spec.backoff_max_s, std::max(0.05, c->backoff_s * 2));
        ++c->restarts;
      } else {
        c->done = true;
        if (failed) {
          spdlog::error("[{}] {}; not restarting", c->spec.name, how);
          exit_code_ = 1;
        } else {
          spdlog::info("[{}] {}", c->spec.name, how);
        }
      }
    }
  }
}

void Launcher::StopAll() {
  // Reverse start order: consumers stop before producers.
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if ((*it)->pid > 0) kill(-(*it)->pid, SIGTERM);
  }
  double deadline = MonotonicSeconds();
  for (auto* c : children_) deadline = std::max(deadline, MonotonicSeconds() + c->spec.stop_timeout_s);
  while (MonotonicSeconds() < deadline) {
    bool any = false;
    for (auto* c : children_) {
      if (c->pid <= 0) continue;
      int status;
      if (waitpid(c->pid, &status, WNOHANG) == c->pid) {
        kill(-c->pid, SIGKILL);
        c->pid = -1;
      } else {
        any = true;
      }
    }
    PumpOutput(10);
    if (!any) break;
  }
  for (auto* c : children_) {
    if (c->pid > 0) {
      spdlog::warn("[{}] did not stop within {:.1f} s; killing", c->spec.name, c->spec.stop_timeout_s);
      kill(-c->pid, SIGKILL);
      waitpid(c->pid, nullptr, 0);
      c->pid = -1;
    }
    if (c->out_fd >= 0) {
      PumpOutput(0);
      if (c->out_fd >= 0) close(c->out_fd);
      c->out_fd = -1;
    }
  }
}

int Launcher::Run() {
  // If tp-launch itself dies (even by SIGKILL), children get SIGTERM via PR_SET_PDEATHSIG.
  for (auto* c : children_) {
    if (StopRequested()) break;
    Start(*c);
    const double until = MonotonicSeconds() + c->spec.start_delay_s;
    while (MonotonicSeconds() < until && !StopRequested()) {
      PumpOutput(10);
      Reap();
    }
  }
  while (!stop_ && !StopRequested()) {
    PumpOutput(20);
    Reap();
    const double now = MonotonicSeconds();
    bool all_done = true;
    for (auto* c : children_) {
      if (c->restart_at >= 0 && now >= c->restart_at && c->pid < 0) Start(*c);
      if (!c->done) all_done = false;
    }
    if (all_done) break;
  }
  spdlog::info("stopping stack '{}'", stack_.name);
  stop_ = true;
  StopAll();
  return exit_code_;
}

}  // namespace tp
