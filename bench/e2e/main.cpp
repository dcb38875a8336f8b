// tp-bench-e2e: the haptic round trip of a running loopback stack, from the receive times of the
// chain's messages at this one subscriber (method in bench/e2e/trace.hpp and BENCHMARKS.md).
//
//   tp-bench-e2e --spawn "tp-launch config/stacks/loopback.yaml --var SCENARIO=.../stand_still.yaml"
//                --settle 6 --duration 10 --lcm-url udpm://239.255.76.67:7803?ttl=0 --out e2e.json
#include <algorithm>
#include <chrono>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "bench/e2e/trace.hpp"
#include "bench/loop/background.hpp"
#include "bench/loop/report.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/node.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace {

struct Options {
  std::string side = "LEFT";
  double duration_s = 10;
  double settle_s = 0;
  double max_wait_s = 0.05;
  std::vector<std::string> spawn;
  std::string out = "-";
};

template <class Msg>
bool Decode(const void* data, int size, Msg* msg) {
  return msg->decode(data, 0, size) == size;
}

void WriteSamples(tp::bench::JsonWriter& json, const std::string& key,
                  const tp::bench::Samples& s, const std::string& method) {
  json.Key(key).BeginObject();
  json.Field("method", method);
  json.Field("unmatched", s.unmatched);
  json.Field("ambiguous", s.ambiguous);
  json.SummaryObject("latency_us", tp::bench::Summarize(s.latency_s), 1e6);
  json.EndObject();
}

// What the subscriber heard: the five channels' receive times, and the messages it could not decode.
struct Recording {
  tp::bench::ChainRecord rec;
  int64_t undecodable = 0;
  double from_s = 0, to_s = 0;  // the measured window (after --settle)
};

// Subscribes to the chain of o.side and records it until the window plus --max-wait has passed
// (or a stop signal).
Recording RecordChain(const Options& o, const tp::CommonOptions& common) {
  const std::string sensor = tp::channels::HapticSensor(o.side), state = tp::channels::HapticState(o.side),
                    command = tp::channels::RemoteArmCommand(o.side),
                    wrench = tp::channels::RemoteWrench(o.side), remote = tp::channels::kRemoteState;
  std::unique_ptr<tp::Bus> bus = tp::MakeLcmBus(common.lcm_url, true);
  Recording out;
  tp::bench::ChainRecord& rec = out.rec;
  const size_t reserve = static_cast<size_t>((o.settle_s + o.duration_s + 2) * 1200);
  for (auto* v : {&rec.sensor, &rec.state, &rec.command, &rec.remote, &rec.wrench}) v->reserve(reserve);
  std::mutex mutex;  // the record is written by the bus thread and read after it stopped
  auto on = [&](const std::string& ch, const void* data, int size, double t) {
    std::lock_guard lock(mutex);
    tp::bench::Received r{t, {}};
    if (ch == state) {
      tp::haptic_state_t m;
      if (!Decode(data, size, &m)) return void(++out.undecodable);
      for (int i = 0; i < 3; ++i) r.force[i] = m.f_environment_W[i];
      rec.state.push_back(r);
    } else if (ch == wrench) {
      tp::wrench_t m;
      if (!Decode(data, size, &m)) return void(++out.undecodable);
      for (int i = 0; i < 3; ++i) r.force[i] = m.force[i];
      rec.wrench.push_back(r);
    } else if (ch == sensor) {
      rec.sensor.push_back(r);
    } else if (ch == command) {
      rec.command.push_back(r);
    } else if (ch == remote) {
      rec.remote.push_back(r);
    }
  };
  // By name, not as one pattern: the bus' socket filter then admits only these five channels
  // (a pattern would make the recorder read all of the stack's traffic).
  for (const std::string& channel : {sensor, state, command, wrench, remote}) bus->Subscribe(channel, on);
  const double start_s = tp::MonotonicSeconds();
  out.from_s = start_s + o.settle_s;
  out.to_s = out.from_s + o.duration_s;
  {
    tp::BusThread thread(*bus);
    while (!tp::StopRequested() && tp::MonotonicSeconds() < out.to_s + o.max_wait_s) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  return out;
}

// "received": how many messages of each channel arrived within the window.
void JsonReceived(const Recording& r, tp::bench::JsonWriter& json) {
  namespace b = tp::bench;
  json.Key("received").BeginObject();
  auto in_window = [&](const std::vector<b::Received>& v) {
    return static_cast<int64_t>(std::count_if(
        v.begin(), v.end(), [&](const b::Received& x) { return x.t >= r.from_s && x.t <= r.to_s; }));
  };
  json.Field("sensor", in_window(r.rec.sensor)).Field("state", in_window(r.rec.state));
  json.Field("command", in_window(r.rec.command)).Field("remote", in_window(r.rec.remote));
  json.Field("wrench", in_window(r.rec.wrench)).Field("undecodable", r.undecodable);
  json.EndObject();
}

// "hops" (each hop's next-output and latest-input latency) and the chain latencies.
void JsonLatencies(const Options& o, const Recording& r, tp::bench::JsonWriter& json) {
  namespace b = tp::bench;
  const double w = o.max_wait_s, from_s = r.from_s, to_s = r.to_s;
  const b::ChainRecord& rec = r.rec;
  const std::string next = "next output after the input", latest = "output minus latest input before it";
  struct Hop {
    const char* name;
    const std::vector<b::Received>& in;
    const std::vector<b::Received>& out;
  };
  const Hop hops[] = {{"sensor_to_state", rec.sensor, rec.state},
                      {"state_to_command", rec.state, rec.command},
                      {"command_to_remote", rec.command, rec.remote},
                      {"remote_to_wrench", rec.remote, rec.wrench},
                      {"wrench_to_state", rec.wrench, rec.state}};
  json.Key("hops").BeginObject();
  for (const Hop& h : hops) {
    json.Key(h.name).BeginObject();
    WriteSamples(json, "next_output", b::NextOutputLatency(h.in, h.out, from_s, to_s, w), next);
    WriteSamples(json, "latest_input", b::LatestInputLatency(h.in, h.out, from_s, to_s), latest);
    json.EndObject();
  }
  json.EndObject();
  WriteSamples(json, "wrench_to_rendered", b::RenderedLatency(rec.wrench, rec.state, from_s, to_s, w),
               "first haptic state with f_environment_W == -wrench.force");
  WriteSamples(json, "forward", b::ForwardLatency(rec, from_s, to_s, w),
               "sensor -> next state -> next command -> next remote state");
  WriteSamples(json, "return", b::ReturnLatency(rec, from_s, to_s, w),
               "remote state -> next wrench -> state rendering it (by value)");
  WriteSamples(json, "round_trip", b::RoundTripLatency(rec, from_s, to_s, w), "forward, then return");
}

int Run(const Options& o, const tp::CommonOptions& common) {
  tp::bench::Background background;  // fork before any thread exists
  for (const auto& cmd : o.spawn) background.StartCommand(cmd);
  const Recording recording = RecordChain(o, common);
  std::vector<bool> alive;
  for (size_t i = 0; i < background.commands().size(); ++i) alive.push_back(background.CommandAlive(i));
  background.StopAll();
  if (tp::StopRequested()) spdlog::warn("stopped early by a signal; the figures cover a shorter run");

  tp::bench::JsonWriter json;
  json.BeginObject();
  json.Field("benchmark", "e2e");
  json.Field("side", o.side);
  json.Field("lcm_url", common.lcm_url);
  json.Field("duration_s", o.duration_s);
  json.Field("settle_s", o.settle_s);
  json.Field("max_wait_s", o.max_wait_s);
  json.Key("commands").BeginArray();
  for (size_t i = 0; i < background.commands().size(); ++i) {
    json.BeginObject().Field("command", background.commands()[i]).Field("alive_at_end", bool(alive[i]));
    json.EndObject();
  }
  json.EndArray();
  JsonReceived(recording, json);
  JsonLatencies(o, recording, json);
  json.EndObject();
  tp::bench::WriteTextFile(o.out, json.str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Haptic round trip of a running stack from the receive times of the chain's "
               "messages (operator force -> remote hand -> rendered force); writes JSON"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  Options o;
  app.add_option("--side", o.side, "arm whose chain is followed")
      ->transform(CLI::IsMember({"LEFT", "RIGHT"}, CLI::ignore_case));
  app.add_option("--duration", o.duration_s, "measured seconds (after settle)")
      ->check(CLI::Range(0.05, 86400.0));
  app.add_option("--settle", o.settle_s, "seconds recorded but not measured (stack start-up)")
      ->check(CLI::Range(0.0, 600.0));
  app.add_option("--max-wait", o.max_wait_s, "longest time an output may follow its input [s]")
      ->check(CLI::Range(0.001, 10.0));
  app.add_option("--spawn", o.spawn,
                 "command started in the background with sh -c and stopped (SIGTERM to its group) "
                 "at the end; repeatable (e.g. the loopback stack under tp-launch)");
  app.add_option("--out", o.out, "output JSON file ('-': stdout)");
  return tp::RunMain(app, argc, argv, &common, [&] { return Run(o, common); });
}
