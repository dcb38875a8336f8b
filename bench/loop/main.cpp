// tp-bench-loop: period jitter of a 1 kHz tp::PeriodicLoop (our own, idle or under load), and/or
// of any running process from its TP_HEARTBEAT statistics. Writes one JSON document.
//
//   tp-bench-loop --duration 60                          own loop, idle
//   tp-bench-loop --duration 60 --load 2 --rt-priority 80    own loop, 2 CPU hogs, SCHED_FIFO
//   tp-bench-loop --spawn "tp-launch config/stacks/loopback.yaml" --settle 5 --heartbeat haptic-arm
//                                                         own loop and tp-haptic-arm under the stack
#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "bench/loop/background.hpp"
#include "bench/loop/jitter.hpp"
#include "bench/loop/report.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/node.hpp"

namespace {

struct Options {
  double duration_s = 10;
  double rate_hz = 1000;
  double warmup_s = 1.0;
  double settle_s = -1;  // <0: 0.5 s with background processes, else 0
  int busy = 0;
  std::vector<std::string> spawn;
  std::string heartbeat_regex;
  bool no_self = false;
  bool publish_heartbeat = true;
  std::string label;
  std::string out = "-";
};

// Sleeps until `until` (monotonic), returning early on a stop signal.
void SleepUntil(double until) {
  while (!tp::StopRequested() && tp::MonotonicSeconds() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

const char* PolicyName(int policy) {
  switch (policy) {
    case SCHED_FIFO: return "SCHED_FIFO";
    case SCHED_RR: return "SCHED_RR";
    case SCHED_OTHER: return "SCHED_OTHER";
    default: return "other";
  }
}

// --heartbeat as a regex; nothing when it is empty; throws naming the flag when it is invalid.
std::optional<std::regex> HeartbeatRegex(const Options& o) {
  if (o.heartbeat_regex.empty()) return std::nullopt;
  try {
    return std::regex(o.heartbeat_regex);
  } catch (const std::regex_error& e) {
    throw std::runtime_error("--heartbeat '" + o.heartbeat_regex + "' is not a valid regex: " +
                             e.what());
  }
}

// The benchmark's own loop: every cycle's deadline and wake time, its stats and its scheduler.
struct SelfRun {
  std::vector<tp::bench::CycleTimes> cycles;
  size_t first_measured = 0;
  tp::LoopStats loop_stats;
  std::string policy = "SCHED_OTHER";
};

// Runs a PeriodicLoop at --rate until end_s (warm-up cycles kept: they define the deadlines of the
// measured ones), publishing a heartbeat on `bus` if asked; back to normal scheduling afterwards.
SelfRun RunSelf(const Options& o, const tp::CommonOptions& common, tp::Bus* bus, double measure_from_s,
                double end_s) {
  SelfRun r;
  r.cycles.reserve(static_cast<size_t>((o.warmup_s + o.duration_s + 1.0) * o.rate_hz) + 1000);
  tp::LoopConfig config;
  config.period_s = 1.0 / o.rate_hz;
  config.rt_priority = common.rt_priority;
  config.lock_memory = common.rt_priority > 0;
  tp::PeriodicLoop loop(config);
  std::optional<tp::HeartbeatPublisher> heartbeat;
  if (o.publish_heartbeat) heartbeat.emplace(*bus, "tp-bench-loop", 10.0);
  double next_heartbeat_s = 0;
  const tp::RxCounters no_rx;
  auto& cycles = r.cycles;
  loop.Run([&](const tp::LoopTick& tick) {
    if (tick.now_s < measure_from_s) r.first_measured = cycles.size() + 1;
    if (heartbeat && tick.now_s >= next_heartbeat_s) {
      next_heartbeat_s = tick.now_s + 0.1;
      heartbeat->Update(tick.now_s, tp::heartbeat_t::RUNNING, "", loop.Stats(), no_rx, 0, 0);
    }
    if (cycles.size() == cycles.capacity()) return false;  // never reallocate in the loop
    cycles.push_back({tick.now_s, tp::MonotonicSeconds()});
    return tick.now_s < end_s;
  });
  r.loop_stats = loop.Stats();
  int p = 0;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &p, &param);
  r.policy = PolicyName(p);
  param.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
  return r;
}

// Heartbeats received within [from_s, to_s] (receive time), drained from the queue.
std::vector<tp::bench::ReceivedHeartbeat> HeartbeatsWithin(tp::QueueSubscriber<tp::heartbeat_t>& sub,
                                                           double from_s, double to_s) {
  std::vector<tp::bench::ReceivedHeartbeat> beats;
  std::vector<tp::Sample<tp::heartbeat_t>> samples;
  sub.Drain(&samples);
  for (auto& s : samples) {
    if (s.receive_time_s >= from_s && s.receive_time_s <= to_s) {
      beats.push_back({std::move(s.msg), s.receive_time_s});
    }
  }
  return beats;
}

// The run's settings and background load (each command and whether it was alive at the end).
void JsonSettings(const Options& o, const tp::CommonOptions& common, double settle_s,
                  const tp::bench::Background& background, const std::vector<bool>& alive,
                  tp::bench::JsonWriter& json) {
  json.Field("benchmark", "loop");
  json.Field("label", o.label);
  json.Field("rate_hz", o.rate_hz);
  json.Field("duration_s", o.duration_s);
  json.Field("warmup_s", o.warmup_s);
  json.Field("settle_s", settle_s);
  json.Field("rt_priority_requested", common.rt_priority);
  json.Key("load").BeginObject();
  json.Field("busy_processes", o.busy);
  json.Key("commands").BeginArray();
  for (size_t i = 0; i < background.commands().size(); ++i) {
    json.BeginObject().Field("command", background.commands()[i]).Field("alive_at_end", bool(alive[i]));
    json.EndObject();
  }
  json.EndArray().EndObject();
}

// "self": the own loop's wake analysis, or why it was not measured.
void JsonSelf(const Options& o, const std::optional<SelfRun>& self, tp::bench::JsonWriter& json) {
  json.Key("self");
  if (!self) {
    json.Value(std::string("not measured (--no-self)"));
    return;
  }
  json.BeginObject();
  json.Field("realtime_granted", self->loop_stats.realtime);
  json.Field("scheduler", self->policy);
  json.Field("overruns", self->loop_stats.overruns);
  json.Field("overrun_fault", self->loop_stats.overrun_fault);
  tp::bench::WriteWakeAnalysis(
      json, tp::bench::AnalyzeCycles(self->cycles, 1.0 / o.rate_hz, self->first_measured));
  json.EndObject();
}

// "heartbeat": per process matching the regex, its heartbeat statistics.
void JsonHeartbeats(const Options& o, const tp::CommonOptions& common, const std::regex& regex,
                    const std::vector<tp::bench::ReceivedHeartbeat>& beats, tp::bench::JsonWriter& json) {
  json.Key("heartbeat").BeginObject();
  json.Field("regex", o.heartbeat_regex);
  json.Field("lcm_url", common.lcm_url);
  json.Field("heartbeats_received", static_cast<int64_t>(beats.size()));
  json.Key("processes").BeginArray();
  for (const auto& a : tp::bench::AnalyzeHeartbeats(beats, regex)) {
    json.BeginObject();
    tp::bench::WriteHeartbeatAnalysis(json, a);
    json.EndObject();
  }
  json.EndArray().EndObject();
}

int Run(const Options& o, const tp::CommonOptions& common) {
  const bool self = !o.no_self;
  const std::optional<std::regex> regex = HeartbeatRegex(o);
  const bool listen = regex.has_value();

  // Background first (fork before any thread exists), at normal scheduling.
  tp::bench::Background background;
  background.StartBusy(o.busy);
  for (const auto& cmd : o.spawn) background.StartCommand(cmd);
  const double settle_s = o.settle_s >= 0 ? o.settle_s : (o.busy > 0 || !o.spawn.empty() ? 0.5 : 0);

  std::unique_ptr<tp::Bus> bus;
  if (listen || (self && o.publish_heartbeat)) bus = tp::MakeLcmBus(common.lcm_url, listen);
  std::unique_ptr<tp::QueueSubscriber<tp::heartbeat_t>> beats_sub;
  std::unique_ptr<tp::BusThread> bus_thread;
  if (listen) {
    beats_sub = std::make_unique<tp::QueueSubscriber<tp::heartbeat_t>>(
        *bus, tp::channels::kHeartbeat, 1 << 16, tp::Validator<tp::heartbeat_t>{}, tp::Publishers::kMany);
    bus_thread = std::make_unique<tp::BusThread>(*bus);
  }
  SleepUntil(tp::MonotonicSeconds() + settle_s);

  const double start_s = tp::MonotonicSeconds();
  const double measure_from_s = start_s + o.warmup_s;
  const double end_s = measure_from_s + o.duration_s;
  std::optional<SelfRun> self_run;
  if (self) {
    self_run = RunSelf(o, common, bus.get(), measure_from_s, end_s);
  } else {
    SleepUntil(end_s);
  }

  std::vector<bool> alive;
  for (size_t i = 0; i < background.commands().size(); ++i) alive.push_back(background.CommandAlive(i));
  std::vector<tp::bench::ReceivedHeartbeat> beats;
  if (listen) {
    bus_thread->Stop();
    beats = HeartbeatsWithin(*beats_sub, measure_from_s, end_s);
  }
  background.StopAll();
  if (tp::StopRequested()) spdlog::warn("stopped early by a signal; the figures cover a shorter run");

  tp::bench::JsonWriter json;
  json.BeginObject();
  JsonSettings(o, common, settle_s, background, alive, json);
  JsonSelf(o, self_run, json);
  if (listen) JsonHeartbeats(o, common, *regex, beats, json);
  json.EndObject();
  tp::bench::WriteTextFile(o.out, json.str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Period jitter of a 1 kHz PeriodicLoop, idle or under load, and of running processes "
               "from their TP_HEARTBEAT statistics; writes JSON"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  Options o;
  app.add_option("--duration", o.duration_s, "measured seconds (after settle and warm-up)")
      ->check(CLI::Range(0.05, 86400.0));
  app.add_option("--rate", o.rate_hz, "loop rate [Hz]")->check(CLI::Range(1.0, 100000.0));
  app.add_option("--warmup", o.warmup_s, "seconds run but not measured")->check(CLI::Range(0.0, 600.0));
  app.add_option("--settle", o.settle_s,
                 "seconds to wait after starting background processes (default 0.5 with any)")
      ->check(CLI::Range(0.0, 600.0));
  app.add_option("--load", o.busy, "number of busy background processes")->check(CLI::Range(0, 256));
  app.add_option("--spawn", o.spawn,
                 "command started in the background with sh -c, stopped (SIGTERM to its group) at "
                 "the end; repeatable (e.g. \"tp-launch config/stacks/loopback.yaml\")");
  app.add_option("--heartbeat", o.heartbeat_regex,
                 "also measure processes whose TP_HEARTBEAT name matches this regex");
  app.add_flag("--no-self", o.no_self, "do not run our own loop (heartbeat measurement only)");
  app.add_flag("!--no-publish-heartbeat", o.publish_heartbeat,
               "do not publish TP_HEARTBEAT (as tp-bench-loop) from our own loop");
  app.add_option("--label", o.label, "label copied into the JSON");
  app.add_option("--out", o.out, "output JSON file ('-': stdout)");
  return tp::RunMain(app, argc, argv, &common, [&] {
    if (o.no_self && o.heartbeat_regex.empty()) {
      throw std::runtime_error("--no-self needs --heartbeat REGEX: nothing to measure otherwise");
    }
    return Run(o, common);
  });
}
