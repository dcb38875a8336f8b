#include "bench/messaging/latency.hpp"

#include <cmath>

namespace tp::bench {

StreamResult MatchArrivals(const std::vector<double>& send_t_s, const std::vector<Arrival>& arrivals) {
  StreamResult r;
  for (double t : send_t_s) r.sent += std::isfinite(t) ? 1 : 0;
  std::vector<bool> seen(send_t_s.size(), false);
  std::vector<double> latency;
  latency.reserve(static_cast<size_t>(r.sent));
  for (const Arrival& a : arrivals) {
    if (a.seq < 0 || a.seq >= static_cast<int64_t>(send_t_s.size())) {
      ++r.unexpected;
      continue;
    }
    const double sent_at = send_t_s[static_cast<size_t>(a.seq)];
    if (!std::isfinite(sent_at)) continue;
    if (seen[static_cast<size_t>(a.seq)]) {
      ++r.duplicates;
      continue;
    }
    seen[static_cast<size_t>(a.seq)] = true;
    latency.push_back(a.t_s - sent_at);
  }
  r.received = static_cast<int64_t>(latency.size());
  r.lost = r.sent - r.received;
  r.latency_s = Summarize(std::move(latency));
  return r;
}

}  // namespace tp::bench
