#pragma once
// One-way latency from send and arrival times taken on one machine's CLOCK_MONOTONIC: the sender
// logs when it handed message `seq` to the transport, the receiver logs when the message reached
// the application. No clock synchronisation is involved: both processes read the same clock.
#include <cstdint>
#include <vector>

#include "bench/loop/report.hpp"

namespace tp::bench {

// One received message of one stream (a transport x message type pair).
struct Arrival {
  int32_t stream = 0;
  int64_t seq = 0;
  double t_s = 0;   // monotonic receive time
};

struct StreamResult {
  int64_t sent = 0;        // measured messages handed to the transport
  int64_t received = 0;    // distinct measured messages that arrived
  int64_t lost = 0;        // sent - received
  int64_t duplicates = 0;  // arrivals of a seq already seen
  int64_t unexpected = 0;  // arrivals whose seq was never sent
  Summary latency_s;       // arrival - send, over the received messages
};

// send_t_s[seq] is the monotonic send time of message seq, NaN for a seq that is not measured
// (warm-up, or the transport refused it); arrivals of unmeasured seqs are ignored.
StreamResult MatchArrivals(const std::vector<double>& send_t_s, const std::vector<Arrival>& arrivals);

}  // namespace tp::bench
