#pragma once
// What every process shares: heartbeat publishing, the e-stop (estop.hpp), and stream staleness.
#include <array>
#include <atomic>
#include <cmath>
#include <initializer_list>
#include <functional>
#include <string>

#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/estop.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "tp/heartbeat_t.hpp"

namespace tp {

class StaleWatch;

// Publishes TP_HEARTBEAT at a fixed rate from inside the loop.
class HeartbeatPublisher {
 public:
  HeartbeatPublisher(Bus& bus, std::string process, double rate_hz = 10.0);
  // Call every cycle; publishes when due. `rx` is the sum of the process' input counters.
  void Update(double now_s, int8_t state, const std::string& status, const LoopStats& stats,
              const RxCounters& rx, int64_t stale_events, int32_t flags);
  // Reports the latest stale transition among the watches given (at most kMaxWatches, kept by
  // pointer: they must outlive this publisher) in every heartbeat's stale_* fields.
  void Report(std::initializer_list<const StaleWatch*> watches);
  static constexpr int kMaxWatches = 8;
  // The next Update publishes whatever the time (a process' last heartbeat at shutdown).
  void PublishOnNextUpdate() { next_s_ = -1e300; }

 private:
  void FillStale();
  Publisher<heartbeat_t> pub_;
  std::array<const StaleWatch*, kMaxWatches> watches_{};
  heartbeat_t msg_;
  double period_s_;
  double next_s_ = 0;
};

// The last transition of one input into staleness, on the consumer's own monotonic clock: what a
// test or an operator needs to judge the watchdog where it decided (TP_HEARTBEAT stale_*).
struct StaleTransition {
  const char* input = "";        // the input's name (usually its channel)
  double max_age_s = 0;          // its watchdog
  double last_input_s = NAN;     // receive time of its last message (NaN: none, or age unknown)
  double detected_s = NAN;       // the cycle that found it stale (the safe action is taken there)
  double previous_cycle_s = NAN; // the cycle before, which still found it fresh
};

// Tracks whether an input stream is fresh, counts transitions into staleness and records the
// last one (StaleTransition).
class StaleWatch {
 public:
  StaleWatch(double max_age_s, const char* input) {
    last_.max_age_s = max_age_s;
    last_.input = input;
  }
  // Call once per cycle at monotonic time now_s with the input's age (INFINITY: none received).
  // Returns true if fresh (age <= max_age). Counts and records fresh->stale transitions.
  bool Update(double now_s, double age_s) {
    const bool fresh = age_s <= last_.max_age_s;
    if (was_fresh_ && !fresh) {
      ++stale_events_;
      last_.last_input_s = std::isfinite(age_s) ? now_s - age_s : NAN;
      last_.detected_s = now_s;
      last_.previous_cycle_s = previous_s_;
    }
    was_fresh_ = fresh;
    previous_s_ = now_s;
    return fresh;
  }
  bool fresh() const { return was_fresh_; }
  int64_t stale_events() const { return stale_events_; }
  double max_age_s() const { return last_.max_age_s; }
  const StaleTransition& last_transition() const { return last_; }

 private:
  StaleTransition last_;
  bool was_fresh_ = false;
  double previous_s_ = NAN;
  int64_t stale_events_ = 0;
};

inline RxCounters operator+(RxCounters a, const RxCounters& b) {
  a.accepted += b.accepted;
  a.rejected += b.rejected;
  a.lost += b.lost;
  a.reordered += b.reordered;
  return a;
}

}  // namespace tp
