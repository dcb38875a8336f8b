#pragma once
// Periodic real-time loop: absolute deadlines on CLOCK_MONOTONIC, optional SCHED_FIFO + mlockall,
// statistics of period, jitter, compute time and overruns.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace tp {

class Bus;

// Wakes an input-clocked loop (see LoopConfig::trigger): Notify() is called as an input message
// arrives, the loop's next cycle starts right then instead of at a timer slot.
//
// Two ways to deliver the messages. Without a pump, a BusThread dispatches them and Notify() wakes
// the loop thread through a condition variable. With a pump bus, the waiting loop thread
// dispatches that bus itself (Bus::Handle) until an input has arrived: the process then needs no
// BusThread, and a message reaches the control cycle with one thread wake-up fewer (LCM's receive
// thread -> the loop thread, instead of -> bus thread -> loop thread), which is most of what a hop
// costs on a loaded machine (BENCHMARKS.md, "Fewer wake-ups"); on lanes, which are read without
// LCM's receive thread, the message wakes the loop thread alone. Every subscription of the bus is
// then dispatched on the loop thread, between cycles; a flood on another channel holds the cycle
// up by at most one bounded batch (LcmBus dispatches at most 64 messages per lane per call).
class LoopTrigger {
 public:
  // pump: the bus the waiting thread dispatches; nullptr when another thread dispatches it. Not
  // owned; must outlive the trigger.
  explicit LoopTrigger(Bus* pump = nullptr) : pump_(pump) {}
  void Notify();
  // Waits until Notify() was called since the last wait, or until the monotonic time deadline_s
  // (with a pump, up to 1 ms past it: the bus waits in whole milliseconds). Returns true when
  // notified. With a pump, a bus error is logged once and the wait goes on until the deadline.
  bool WaitUntil(double deadline_s);

 private:
  bool TakePending();
  Bus* pump_ = nullptr;
  bool pump_error_logged_ = false;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;
};

struct LoopConfig {
  double period_s = 0.001;        // > 0
  int rt_priority = 0;            // 0: normal scheduling; 1..99: ask for SCHED_FIFO at this priority
  bool lock_memory = false;       // mlockall(MCL_CURRENT | MCL_FUTURE)
  int max_consecutive_overruns = 10;  // more than this many missed deadlines in a row is a fault
  int stats_window = 2000;        // cycles kept for percentiles
  // Input-clocked loop (like a robot whose controller is clocked by the device, libfranka-style):
  // when set, a cycle starts as soon as the trigger fires (an input arrived), but never sooner than
  // period_s / 8 after the previous one (a flood cannot spin the loop), and at the latest 2 *
  // period_s after it (a silent input still gets cycles: staleness is detected and acted on).
  // The period statistics then describe the input's arrival intervals. Not owned.
  LoopTrigger* trigger = nullptr;
  // Timer-clocked loop whose own thread dispatches the bus: Handle(0) at the start of every cycle,
  // before the body, instead of a BusThread. The body sees the same latest samples it would have
  // read from the mailboxes (they are only read at the cycle anyway), but a message costs one
  // wake-up (LCM's receive thread; none on a lane) instead of two, and receive times are those of the dispatch,
  // at most one period after the arrival. Not owned. Ignored when trigger is set (a trigger with
  // a pump dispatches while it waits).
  Bus* dispatch = nullptr;
  // Phase of a timer-clocked loop's slots on CLOCK_MONOTONIC: < 0, the slots count from the start
  // (their phase to another process' loop is then random per start); in [0, period_s), every slot
  // is at a whole multiple of period_s plus phase_s. Processes on one host then keep a fixed phase
  // to each other, like the sync shift of a fieldbus' distributed clocks: the loopback stack puts
  // tp-remote-sim's physics step after the arm commands of the master's sensor sample have come
  // (BENCHMARKS.md, "Phase-locked clocks"). Between hosts the clocks differ and the phase drifts.
  // Ignored by input-clocked loops (their input sets the phase).
  double phase_s = -1;
};

struct LoopStats {
  double period_target_s = 0;
  double period_p50_s = 0, period_p99_s = 0, period_p999_s = 0, period_max_s = 0;
  double jitter_p50_s = 0, jitter_p99_s = 0, jitter_p999_s = 0, jitter_max_s = 0;
  double compute_p50_s = 0, compute_max_s = 0;
  int64_t cycles = 0;
  int64_t overruns = 0;
  int consecutive_overruns = 0;
  bool overrun_fault = false;     // consecutive_overruns exceeded the configured maximum (latched)
  bool realtime = false;          // SCHED_FIFO granted
};

// What the body sees each cycle.
struct LoopTick {
  int64_t cycle = 0;
  double now_s = 0;       // monotonic time at wake-up
  double dt_s = 0;        // time since the previous wake-up (period_s on the first cycle)
  double scheduled_s = 0; // the slot this cycle was due at (timer loops; input-clocked: now_s)
};

class PeriodicLoop {
 public:
  explicit PeriodicLoop(LoopConfig config);
  // Runs body once per period until body returns false, Stop() is called, or a stop signal
  // (SIGINT/SIGTERM, see InstallStopSignalHandlers) arrives. Never throws from the loop itself.
  void Run(const std::function<bool(const LoopTick&)>& body);
  void Stop() { stop_.store(true); }
  // Statistics over the last window; safe to call from the loop body (no allocation).
  LoopStats Stats() const;
  // Stats() refreshed at most every 1/20 s worth of cycles (the first call computes): for a body
  // that hands statistics to a heartbeat every cycle. Stats() over 2000 cycles costs tens of µs,
  // too much for every cycle of a 1 kHz loop. No allocation.
  const LoopStats& RecentStats() const;
  const LoopConfig& config() const { return config_; }

 private:
  void Record(double period, double compute, bool overrun);
  LoopConfig config_;
  std::atomic<bool> stop_{false};
  std::vector<double> periods_, computes_;
  mutable std::vector<double> scratch_;
  size_t next_ = 0, filled_ = 0;
  LoopStats stats_;
  int64_t recent_every_ = 1;
  mutable LoopStats recent_;
  mutable int64_t recent_at_cycle_ = -1;
};

// Fixed simulation steps that follow a wall clock (tp-master-sim, tp-remote-sim): Take(now_s)
// returns how many steps of dt_s are owed by now_s (the first one at start_s) and counts them as
// taken, at most max_per_cycle. Steps owed beyond that stay owed up to max_backlog of them (taken
// over the next cycles, max_per_cycle at a time, so a short stall is caught up within a few
// cycles without one long burst); the rest are given up and counted in behind(). No allocation.
class FixedStepClock {
 public:
  FixedStepClock(double start_s, double dt_s, int max_per_cycle, int max_backlog = 0);
  // Started by the loop that drives it: the first Take(tick) starts the clock at that tick's slot
  // (LoopTick::scheduled_s), so the steps are due at the loop's slots.
  FixedStepClock(double dt_s, int max_per_cycle, int max_backlog = 0);
  int Take(double now_s);
  int Take(const LoopTick& tick);
  int64_t behind() const { return behind_; }  // steps given up so far
  int64_t owed() const { return owed_; }      // steps owed after the last Take

 private:
  double t0_, dt_;
  int max_, backlog_;
  bool started_ = true;
  int64_t taken_ = 0, behind_ = 0, owed_ = 0;
};

// The first time at or after now_s that is a whole multiple of period_s plus phase_s (phase_s in
// [0, period_s)).
double NextPhaseSlot(double now_s, double period_s, double phase_s);

// Installs SIGINT/SIGTERM handlers that set the process-wide stop flag.
void InstallStopSignalHandlers();
// True once SIGINT or SIGTERM arrived (or RequestStop() was called).
bool StopRequested();
void RequestStop();

// Asks for SCHED_FIFO at `priority` and locks memory; logs one warning and returns false if not
// permitted.
bool TryEnableRealtime(int priority, bool lock_memory);

// Percentile p in [0,1] of values (copied into scratch, which must have values.size() capacity).
double Percentile(const double* values, size_t n, double p, double* scratch);

}  // namespace tp
