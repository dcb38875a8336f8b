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
