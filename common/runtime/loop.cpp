#include "common/runtime/loop.hpp"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <spdlog/spdlog.h>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"

namespace tp {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int) { g_stop.store(true); }

timespec ToTimespec(double t) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(t));
  ts.tv_nsec = static_cast<long>((t - std::floor(t)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  return ts;
}

// Sleeps until the monotonic time t_s; a signal ends the sleep early only once a stop is requested.
void SleepUntil(double t_s) {
  const timespec ts = ToTimespec(t_s);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (StopRequested()) break;
  }
}

}  // namespace

FixedStepClock::FixedStepClock(double start_s, double dt_s, int max_per_cycle, int max_backlog)
    : t0_(start_s), dt_(dt_s), max_(std::max(1, max_per_cycle)), backlog_(std::max(0, max_backlog)) {}

FixedStepClock::FixedStepClock(double dt_s, int max_per_cycle, int max_backlog)
    : FixedStepClock(0.0, dt_s, max_per_cycle, max_backlog) {
  started_ = false;
}

int FixedStepClock::Take(const LoopTick& tick) {
  if (!started_) {
    t0_ = tick.scheduled_s;
    started_ = true;
  }
  return Take(tick.now_s);
}

int FixedStepClock::Take(double now_s) {
  int64_t due = static_cast<int64_t>(std::floor((now_s - t0_) / dt_)) + 1 - taken_;
  const int64_t give_up = due - max_ - backlog_;
  if (give_up > 0) {  // beyond the backlog: given up, the clock moves on without them
    behind_ += give_up;
    t0_ += static_cast<double>(give_up) * dt_;
    due -= give_up;
  }
  const int64_t take = std::clamp<int64_t>(due, 0, max_);  // < 0: woke a little early
  owed_ = due - take;
  taken_ += take;
  return static_cast<int>(take);
}

void InstallStopSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}
bool StopRequested() { return g_stop.load(); }
void RequestStop() { g_stop.store(true); }

bool TryEnableRealtime(int priority, bool lock_memory) {
  bool ok = true;
  if (priority > 0) {
    sched_param param{};
    param.sched_priority = priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err != 0) {
      spdlog::warn("SCHED_FIFO priority {} not permitted ({}); running with normal scheduling. "
                   "Grant it with `ulimit -r 99` or CAP_SYS_NICE.",
                   priority, strerror(err));
      ok = false;
    }
  }
  if (lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    spdlog::warn("mlockall not permitted ({}); memory may page. Raise `ulimit -l`.",
                 strerror(errno));
    ok = false;
  }
  return ok && priority > 0;
}

namespace {

// The one percentile rule of every figure (loop stats, heartbeats, benchmarks): nearest rank,
// the smallest value with at least p n values at or below it, sorted[ceil(p n) - 1] (p = 0: the
// minimum). Reorders v[0, n); n > 0.
double PercentileInPlace(double* v, size_t n, double p) {
  const size_t k = std::min(n - 1, static_cast<size_t>(std::ceil(p * static_cast<double>(n))) -
                                       (p > 0 ? 1 : 0));
  std::nth_element(v, v + k, v + n);
  return v[k];
}

}  // namespace

double Percentile(const double* values, size_t n, double p, double* scratch) {
  if (n == 0) return 0.0;
  std::copy(values, values + n, scratch);
  return PercentileInPlace(scratch, n, p);
}

void LoopTrigger::Notify() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = true;
  }
  cv_.notify_one();
}

bool LoopTrigger::TakePending() {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool was = pending_;
  pending_ = false;
  return was;
}

bool LoopTrigger::WaitUntil(double deadline_s) {
  if (pump_ != nullptr) {
    // Dispatch on this thread until a handler called Notify(). poll() waits in whole ms: round
    // up, so an input that arrives just before the deadline is not missed in a blind sleep.
    while (true) {
      if (TakePending()) return true;
      const double left_s = deadline_s - MonotonicSeconds();
      if (left_s <= 0) return false;
      const int timeout_ms = std::min(1000, static_cast<int>(std::ceil(left_s * 1e3)));
      if (pump_->Handle(timeout_ms) < 0) {
        if (!pump_error_logged_) {
          spdlog::error("input-clocked loop: dispatching the bus failed; cycles go on at the "
                        "watchdog period, inputs will go stale");
          pump_error_logged_ = true;
        }
        SleepUntil(deadline_s);
        return TakePending();
      }
    }
  }
  // std::chrono::steady_clock is CLOCK_MONOTONIC, the clock of MonotonicSeconds().
  const auto deadline = std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(deadline_s)));
  std::unique_lock<std::mutex> lock(mutex_);
  const bool notified = cv_.wait_until(lock, deadline, [this] { return pending_; });
  pending_ = false;
  return notified;
}

double NextPhaseSlot(double now_s, double period_s, double phase_s) {
  const double slot = std::ceil((now_s - phase_s) / period_s) * period_s + phase_s;
  return slot < now_s ? slot + period_s : slot;  // rounding
}

PeriodicLoop::PeriodicLoop(LoopConfig config) : config_(config) {
  if (!(config_.period_s > 0)) config_.period_s = 0.001;
  if (!(config_.phase_s < config_.period_s)) config_.phase_s = std::fmod(config_.phase_s, config_.period_s);
  const size_t w = static_cast<size_t>(std::max(10, config_.stats_window));
  periods_.assign(w, 0.0);
  computes_.assign(w, 0.0);
  scratch_.assign(w, 0.0);
  stats_.period_target_s = config_.period_s;
  recent_every_ = std::max<int64_t>(1, static_cast<int64_t>(1.0 / (20.0 * config_.period_s)));
}

void PeriodicLoop::Record(double period, double compute, bool overrun) {
  periods_[next_] = period;
  computes_[next_] = compute;
  next_ = (next_ + 1) % periods_.size();
  filled_ = std::min(filled_ + 1, periods_.size());
  ++stats_.cycles;
  if (overrun) {
    ++stats_.overruns;
    ++stats_.consecutive_overruns;
    if (stats_.consecutive_overruns > config_.max_consecutive_overruns) stats_.overrun_fault = true;
  } else {
    stats_.consecutive_overruns = 0;
  }
}

const LoopStats& PeriodicLoop::RecentStats() const {
  if (recent_at_cycle_ < 0 || stats_.cycles - recent_at_cycle_ >= recent_every_) {
    recent_ = Stats();
    recent_at_cycle_ = stats_.cycles;
  }
  return recent_;
}

LoopStats PeriodicLoop::Stats() const {
  LoopStats s = stats_;
  const size_t n = filled_;
  if (n == 0) return s;
  double* scratch = scratch_.data();
  s.period_p50_s = Percentile(periods_.data(), n, 0.50, scratch);
  s.period_p99_s = Percentile(periods_.data(), n, 0.99, scratch);
  s.period_p999_s = Percentile(periods_.data(), n, 0.999, scratch);
  s.period_max_s = *std::max_element(periods_.begin(), periods_.begin() + n);
  // jitter = |period - target|
  for (size_t i = 0; i < n; ++i) scratch[i] = std::abs(periods_[i] - config_.period_s);
  {
    double tmp_max = 0;
    for (size_t i = 0; i < n; ++i) tmp_max = std::max(tmp_max, scratch[i]);
    s.jitter_max_s = tmp_max;
    s.jitter_p50_s = PercentileInPlace(scratch, n, 0.50);
    s.jitter_p99_s = PercentileInPlace(scratch, n, 0.99);
    s.jitter_p999_s = PercentileInPlace(scratch, n, 0.999);
  }
  s.compute_p50_s = Percentile(computes_.data(), n, 0.50, scratch);
  s.compute_max_s = *std::max_element(computes_.begin(), computes_.begin() + n);
  return s;
}

void PeriodicLoop::Run(const std::function<bool(const LoopTick&)>& body) {
  stats_.realtime = TryEnableRealtime(config_.rt_priority, config_.lock_memory);
  const double period = config_.period_s;
  double deadline = MonotonicSeconds();
  if (config_.phase_s >= 0 && config_.trigger == nullptr) {
    deadline = NextPhaseSlot(deadline, period, config_.phase_s);
    SleepUntil(deadline);
  }
  double last_wake = deadline - period;
  // The slots are origin + slot * period, not a running sum of periods: a sum drifts by its
  // rounding (about 1e-11 s a cycle at a monotonic time of 1e5 s, tens of µs an hour), and two
  // phase-locked processes must keep their phase for as long as they run.
  const double origin = deadline;
  int64_t slot = 0;
  LoopTick tick;
  bool dispatch_error_logged = false;
  while (!stop_.load() && !StopRequested()) {
    if (config_.dispatch != nullptr && config_.trigger == nullptr && config_.dispatch->Handle(0) < 0 &&
        !dispatch_error_logged) {
      spdlog::error("timer loop: dispatching the bus failed; inputs will go stale");
      dispatch_error_logged = true;
    }
    const double wake = MonotonicSeconds();
    tick.now_s = wake;
    tick.scheduled_s = config_.trigger != nullptr ? wake : deadline;
    tick.dt_s = wake - last_wake;
    last_wake = wake;
    if (!body(tick)) break;
    const double done = MonotonicSeconds();
    if (config_.trigger != nullptr) {
      // Input-clocked: an overrun is a cycle that computed for longer than a period.
      Record(tick.dt_s, done - wake, done - wake > period);
      ++tick.cycle;
      config_.trigger->WaitUntil(wake + 2 * period);
      // Rate limit after the wait, not before it: an input that comes at its normal interval
      // costs no extra sleep (one context switch a cycle fewer); only a flood sleeps here.
      const double earliest_s = wake + period / 8;
      if (MonotonicSeconds() < earliest_s) SleepUntil(earliest_s);
      continue;
    }
    deadline = origin + static_cast<double>(++slot) * period;
    const bool overrun = done > deadline;
    Record(tick.dt_s, done - wake, overrun);
    if (overrun) {
      // Skip the missed slots instead of bursting to catch up.
      slot += static_cast<int64_t>(std::ceil((done - deadline) / period));
      deadline = origin + static_cast<double>(slot) * period;
    }
    ++tick.cycle;
    SleepUntil(deadline);
  }
}

}  // namespace tp
