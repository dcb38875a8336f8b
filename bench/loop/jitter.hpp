#pragma once
// Analysis of a periodic loop's timing: from the wake-up times of our own loop, or from the
// TP_HEARTBEAT statistics any running process publishes.
#include <regex>
#include <string>
#include <vector>

#include "bench/loop/report.hpp"
#include "tp/heartbeat_t.hpp"

namespace tp::bench {

struct WakeAnalysis {
  int64_t cycles = 0;         // cycles analysed
  int64_t missed_slots = 0;   // deadlines skipped after overruns
  Summary period_s;           // w[k] - w[k-1]
  Summary jitter_s;           // |w[k] - w[k-1] - period| (what PeriodicLoop and the heartbeat call jitter)
  Summary wake_latency_s;     // w[k] - deadline[k] (what cyclictest calls latency)
};

// One cycle of a loop: when it woke up and when its body finished (monotonic seconds).
struct CycleTimes {
  double wake_s = 0;
  double done_s = 0;
};

// Analyses the cycles of a loop that sleeps to absolute deadlines with tp::PeriodicLoop's rule:
// deadline[0] = wake[0]; deadline[k] = deadline[k-1] + period, moved on by whole periods past
// done[k-1] when the body overran it (those are the missed slots). Statistics cover the cycles
// from `first` on (earlier ones are warm-up but still define the deadlines); periods need the
// previous cycle. Wake-ups a nanosecond early (deadline rounding) count as latency 0.
WakeAnalysis AnalyzeCycles(const std::vector<CycleTimes>& cycles, double period_s, size_t first = 0);

// One heartbeat as received.
struct ReceivedHeartbeat {
  heartbeat_t msg;
  double receive_time_s = 0;  // monotonic
};

// Loop statistics of one process over a run, from its heartbeats. Every heartbeat carries
// percentiles over the process' last stats window (PeriodicLoop: 2000 cycles = 2 s at 1 kHz);
// the summaries below are over those per-window values.
struct HeartbeatAnalysis {
  std::string process;
  int64_t heartbeats = 0;
  int64_t heartbeats_lost = 0;   // seq gaps
  double elapsed_s = 0;          // first to last heartbeat, by the publisher's utime
  int64_t cycles = 0;            // loop cycles between the first and last heartbeat
  double rate_hz = 0;            // cycles / elapsed_s
  int64_t overruns = 0;          // missed deadlines between the first and last heartbeat
  double period_target_s = 0;
  Summary period_p50_s, period_p99_s, period_p999_s, period_max_s, jitter_p99_s;
  Summary compute_p50_s, compute_max_s;
  int64_t not_running = 0;       // heartbeats whose state was not RUNNING
};

// Groups heartbeats by process name, keeps those whose name matches `process_regex` (search, not
// full match), and analyses each. Processes sorted by name.
std::vector<HeartbeatAnalysis> AnalyzeHeartbeats(const std::vector<ReceivedHeartbeat>& beats,
                                                 const std::regex& process_regex);

// Writes the analyses as JSON fields of the current object (times in microseconds).
void WriteWakeAnalysis(JsonWriter& json, const WakeAnalysis& a);
void WriteHeartbeatAnalysis(JsonWriter& json, const HeartbeatAnalysis& a);

}  // namespace tp::bench
