#pragma once
// Analysis of the haptic round trip from the receive times, at one subscriber, of every message of
// the chain (see BENCHMARKS.md, "End to end"):
//   HAPTIC_<S>_SENSOR -> HAPTIC_<S>_STATE -> REMOTE_<S>_ARM_COMMAND -> REMOTE_STATE      (forward)
//   REMOTE_STATE -> REMOTE_<S>_WRENCH -> HAPTIC_<S>_STATE.f_environment_W                (return)
// The processes are not modified, and their messages carry no reference to the input they were
// computed from, so a hop is followed by time: an input's effect is taken to be the first output
// of the next process received after the input ("next output"). Where the content identifies the
// input exactly (the haptic arm renders f_environment_W = -force of the wrench it used), the
// return path's last hop is matched by value instead, and both are reported so the error of the
// timing rule can be seen.
#include <array>
#include <cstdint>
#include <vector>

#include "bench/loop/report.hpp"

namespace tp::bench {

struct Received {
  double t = 0;                      // receive time at the recorder [s], monotonic
  std::array<double, 3> force{};     // wrench: force; haptic state: f_environment_W[0..2]
};

struct ChainRecord {
  std::vector<Received> sensor, state, command, remote, wrench;  // each in receive order
};

// Index of the first event with t > after (events.size() if none).
size_t NextAfter(const std::vector<Received>& events, double after);

// Index of the first haptic state after the wrench w whose rendered force is exactly -w.force
// (states.size() if none within max_wait_s).
size_t RenderedAfter(const std::vector<Received>& states, const Received& w, double max_wait_s);

struct Samples {
  std::vector<double> latency_s;
  int64_t unmatched = 0;  // inputs in the window whose output never came (within max_wait_s)
  int64_t ambiguous = 0;  // inputs skipped because their content did not identify them
};

// Per hop, "next output": t(first output after the input) - t(input), for inputs in [from, to].
Samples NextOutputLatency(const std::vector<Received>& in, const std::vector<Received>& out,
                          double from_s, double to_s, double max_wait_s);
// Per hop, "latest input": t(output) - t(latest input received before it), outputs in [from, to].
Samples LatestInputLatency(const std::vector<Received>& in, const std::vector<Received>& out,
                           double from_s, double to_s);
// Wrench -> rendered haptic state matched by value, for wrenches in [from, to] whose force differs
// from the previous wrench's (else the match would be ambiguous).
Samples RenderedLatency(const std::vector<Received>& wrench, const std::vector<Received>& state,
                        double from_s, double to_s, double max_wait_s);

// (a) operator force -> remote hand motion: sensor -> next state -> next command -> next remote.
Samples ForwardLatency(const ChainRecord& r, double from_s, double to_s, double max_wait_s);
// (b) remote contact wrench -> rendered force: remote -> next wrench -> state rendering it.
Samples ReturnLatency(const ChainRecord& r, double from_s, double to_s, double max_wait_s);
// (a) then (b) from the remote state (a) ended at: sensor -> ... -> rendered force.
Samples RoundTripLatency(const ChainRecord& r, double from_s, double to_s, double max_wait_s);

}  // namespace tp::bench
