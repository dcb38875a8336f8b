#include "bench/loop/jitter.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace tp::bench {

WakeAnalysis AnalyzeCycles(const std::vector<CycleTimes>& cycles, double period_s, size_t first) {
  WakeAnalysis a;
  if (cycles.empty() || !(period_s > 0) || first >= cycles.size()) return a;
  const size_t n = cycles.size();
  std::vector<double> periods, jitter, latency;
  periods.reserve(n - first);
  jitter.reserve(n - first);
  latency.reserve(n - first);
  double deadline = cycles[0].wake_s;
  for (size_t k = 0; k < n; ++k) {
    if (k > 0) {
      deadline += period_s;
      const double done = cycles[k - 1].done_s;
      int64_t skipped = 0;
      if (done > deadline) {
        skipped = static_cast<int64_t>(std::ceil((done - deadline) / period_s));
        deadline += static_cast<double>(skipped) * period_s;
      }
      if (k >= first) a.missed_slots += skipped;
    }
    if (k < first) continue;
    latency.push_back(std::max(0.0, cycles[k].wake_s - deadline));
    if (k > 0) {
      const double dt = cycles[k].wake_s - cycles[k - 1].wake_s;
      periods.push_back(dt);
      jitter.push_back(std::abs(dt - period_s));
    }
  }
  a.cycles = static_cast<int64_t>(n - first);
  a.period_s = Summarize(std::move(periods));
  a.jitter_s = Summarize(std::move(jitter));
  a.wake_latency_s = Summarize(std::move(latency));
  return a;
}

std::vector<HeartbeatAnalysis> AnalyzeHeartbeats(const std::vector<ReceivedHeartbeat>& beats,
                                                 const std::regex& process_regex) {
  std::map<std::string, std::vector<const heartbeat_t*>> by_process;
  for (const auto& b : beats) {
    if (std::regex_search(b.msg.process, process_regex)) by_process[b.msg.process].push_back(&b.msg);
  }
  std::vector<HeartbeatAnalysis> out;
  for (auto& [name, list] : by_process) {
    HeartbeatAnalysis a;
    a.process = name;
    a.heartbeats = static_cast<int64_t>(list.size());
    std::vector<double> p50, p99, p999, pmax, j99, c50, cmax;
    for (size_t i = 0; i < list.size(); ++i) {
      const heartbeat_t& m = *list[i];
      if (i > 0 && m.seq > list[i - 1]->seq + 1) a.heartbeats_lost += m.seq - list[i - 1]->seq - 1;
      if (m.state != heartbeat_t::RUNNING) ++a.not_running;
      p50.push_back(m.period_p50_s);
      p99.push_back(m.period_p99_s);
      p999.push_back(m.period_p999_s);
      pmax.push_back(m.period_max_s);
      j99.push_back(m.jitter_p99_s);
      c50.push_back(m.compute_p50_s);
      cmax.push_back(m.compute_max_s);
    }
    const heartbeat_t& first = *list.front();
    const heartbeat_t& last = *list.back();
    a.period_target_s = last.period_target_s;
    a.elapsed_s = 1e-6 * static_cast<double>(last.utime - first.utime);
    a.cycles = last.cycles - first.cycles;
    a.overruns = last.overruns - first.overruns;
    a.rate_hz = a.elapsed_s > 0 ? static_cast<double>(a.cycles) / a.elapsed_s : 0.0;
    a.period_p50_s = Summarize(std::move(p50));
    a.period_p99_s = Summarize(std::move(p99));
    a.period_p999_s = Summarize(std::move(p999));
    a.period_max_s = Summarize(std::move(pmax));
    a.jitter_p99_s = Summarize(std::move(j99));
    a.compute_p50_s = Summarize(std::move(c50));
    a.compute_max_s = Summarize(std::move(cmax));
    out.push_back(std::move(a));
  }
  return out;
}

void WriteWakeAnalysis(JsonWriter& json, const WakeAnalysis& a) {
  json.Field("cycles", a.cycles);
  json.Field("missed_slots", a.missed_slots);
  json.SummaryObject("period_us", a.period_s, 1e6);
  json.SummaryObject("jitter_us", a.jitter_s, 1e6);
  json.SummaryObject("wake_latency_us", a.wake_latency_s, 1e6);
}

void WriteHeartbeatAnalysis(JsonWriter& json, const HeartbeatAnalysis& a) {
  json.Field("process", a.process);
  json.Field("heartbeats", a.heartbeats);
  json.Field("heartbeats_lost", a.heartbeats_lost);
  json.Field("not_running", a.not_running);
  json.Field("elapsed_s", a.elapsed_s);
  json.Field("cycles", a.cycles);
  json.Field("rate_hz", a.rate_hz);
  json.Field("overruns", a.overruns);
  json.Field("period_target_us", a.period_target_s * 1e6);
  // Each summary is over the per-window values the heartbeats carried.
  json.SummaryObject("window_period_p50_us", a.period_p50_s, 1e6);
  json.SummaryObject("window_period_p99_us", a.period_p99_s, 1e6);
  json.SummaryObject("window_period_p999_us", a.period_p999_s, 1e6);
  json.SummaryObject("window_period_max_us", a.period_max_s, 1e6);
  json.SummaryObject("window_jitter_p99_us", a.jitter_p99_s, 1e6);
  json.SummaryObject("window_compute_p50_us", a.compute_p50_s, 1e6);
  json.SummaryObject("window_compute_max_us", a.compute_max_s, 1e6);
}

}  // namespace tp::bench
