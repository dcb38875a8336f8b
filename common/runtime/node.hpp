#pragma once
// What every process shares: heartbeat publishing, the e-stop (estop.hpp), and stream staleness.
#include <atomic>
#include <functional>
#include <string>

#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/estop.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "tp/heartbeat_t.hpp"

namespace tp {

// Publishes TP_HEARTBEAT at a fixed rate from inside the loop.
class HeartbeatPublisher {
 public:
  HeartbeatPublisher(Bus& bus, std::string process, double rate_hz = 10.0);
  // Call every cycle; publishes when due. `rx` is the sum of the process' input counters.
  void Update(double now_s, int8_t state, const std::string& status, const LoopStats& stats,
              const RxCounters& rx, int64_t stale_events, int32_t flags);

 private:
  Publisher<heartbeat_t> pub_;
  heartbeat_t msg_;
  double period_s_;
  double next_s_ = 0;
};

// Tracks whether an input stream is fresh and counts transitions into staleness.
class StaleWatch {
 public:
  explicit StaleWatch(double max_age_s) : max_age_s_(max_age_s) {}
  // Returns true if fresh (age <= max_age). Counts fresh->stale transitions.
  bool Update(double age_s) {
    const bool fresh = age_s <= max_age_s_;
    if (was_fresh_ && !fresh) ++stale_events_;
    was_fresh_ = fresh;
    return fresh;
  }
  bool fresh() const { return was_fresh_; }
  int64_t stale_events() const { return stale_events_; }
  double max_age_s() const { return max_age_s_; }

 private:
  double max_age_s_;
  bool was_fresh_ = false;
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
