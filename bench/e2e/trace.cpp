#include "bench/e2e/trace.hpp"

#include <algorithm>
#include <optional>

namespace tp::bench {
namespace {

bool Window(double t, double from_s, double to_s) { return t >= from_s && t <= to_s; }

// Receive time of the first event after `after` within max_wait_s, if any.
std::optional<double> Next(const std::vector<Received>& events, double after, double max_wait_s) {
  const size_t i = NextAfter(events, after);
  if (i == events.size() || events[i].t - after > max_wait_s) return std::nullopt;
  return events[i].t;
}

// Return path from a remote state received at t_remote: time the force is rendered.
std::optional<double> Rendered(const ChainRecord& r, double t_remote, double max_wait_s) {
  const size_t w = NextAfter(r.wrench, t_remote);
  if (w == r.wrench.size() || r.wrench[w].t - t_remote > max_wait_s) return std::nullopt;
  const size_t s = RenderedAfter(r.state, r.wrench[w], max_wait_s);
  if (s == r.state.size()) return std::nullopt;
  return r.state[s].t;
}

std::optional<double> Forward(const ChainRecord& r, double t_sensor, double max_wait_s) {
  std::optional<double> t = Next(r.state, t_sensor, max_wait_s);
  if (t) t = Next(r.command, *t, max_wait_s);
  if (t) t = Next(r.remote, *t, max_wait_s);
  return t;
}

template <class F>
Samples FromEach(const std::vector<Received>& inputs, double from_s, double to_s, F end_time) {
  Samples s;
  for (const Received& in : inputs) {
    if (!Window(in.t, from_s, to_s)) continue;
    const std::optional<double> t = end_time(in.t);
    if (t) {
      s.latency_s.push_back(*t - in.t);
    } else {
      ++s.unmatched;
    }
  }
  return s;
}

}  // namespace

size_t NextAfter(const std::vector<Received>& events, double after) {
  return static_cast<size_t>(
      std::upper_bound(events.begin(), events.end(), after,
                       [](double t, const Received& e) { return t < e.t; }) -
      events.begin());
}

size_t RenderedAfter(const std::vector<Received>& states, const Received& w, double max_wait_s) {
  for (size_t i = NextAfter(states, w.t); i < states.size() && states[i].t - w.t <= max_wait_s;
       ++i) {
    const auto& f = states[i].force;
    if (f[0] == -w.force[0] && f[1] == -w.force[1] && f[2] == -w.force[2]) return i;
  }
  return states.size();
}

Samples NextOutputLatency(const std::vector<Received>& in, const std::vector<Received>& out,
                          double from_s, double to_s, double max_wait_s) {
  return FromEach(in, from_s, to_s, [&](double t) { return Next(out, t, max_wait_s); });
}

Samples LatestInputLatency(const std::vector<Received>& in, const std::vector<Received>& out,
                           double from_s, double to_s) {
  Samples s;
  for (const Received& o : out) {
    if (!Window(o.t, from_s, to_s)) continue;
    const size_t next = NextAfter(in, o.t);  // inputs [0, next) arrived at or before o
    // An input received at the same instant cannot have been used: take the one before.
    size_t i = next;
    while (i > 0 && in[i - 1].t >= o.t) --i;
    if (i == 0) {
      ++s.unmatched;
    } else {
      s.latency_s.push_back(o.t - in[i - 1].t);
    }
  }
  return s;
}

Samples RenderedLatency(const std::vector<Received>& wrench, const std::vector<Received>& state,
                        double from_s, double to_s, double max_wait_s) {
  Samples s;
  for (size_t k = 0; k < wrench.size(); ++k) {
    const Received& w = wrench[k];
    if (!Window(w.t, from_s, to_s)) continue;
    if (k > 0 && wrench[k - 1].force == w.force) {
      ++s.ambiguous;
      continue;
    }
    const size_t i = RenderedAfter(state, w, max_wait_s);
    if (i == state.size()) {
      ++s.unmatched;
    } else {
      s.latency_s.push_back(state[i].t - w.t);
    }
  }
  return s;
}

Samples ForwardLatency(const ChainRecord& r, double from_s, double to_s, double max_wait_s) {
  return FromEach(r.sensor, from_s, to_s, [&](double t) { return Forward(r, t, max_wait_s); });
}

Samples ReturnLatency(const ChainRecord& r, double from_s, double to_s, double max_wait_s) {
  return FromEach(r.remote, from_s, to_s, [&](double t) { return Rendered(r, t, max_wait_s); });
}

Samples RoundTripLatency(const ChainRecord& r, double from_s, double to_s, double max_wait_s) {
  return FromEach(r.sensor, from_s, to_s, [&](double t) -> std::optional<double> {
    const std::optional<double> t_remote = Forward(r, t, max_wait_s);
    if (!t_remote) return std::nullopt;
    return Rendered(r, *t_remote, max_wait_s);
  });
}

}  // namespace tp::bench
