// bench_codec: LCM encode and decode of every project message type at realistic contents, and
// the typed tp::Publisher -> tp::MemoryBus -> tp::Subscriber path beside a raw encode + decode.
#include <benchmark/benchmark.h>

#include <stdexcept>
#include <vector>

#include "bench/codec/sample_messages.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/messages.hpp"

namespace tp::bench {
namespace {

template <class Msg>
std::vector<uint8_t> Encoded(const Msg& m) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  if (m.encode(buf.data(), 0, static_cast<int>(buf.size())) != static_cast<int>(buf.size())) {
    throw std::runtime_error("encode failed for " + MessageName<Msg>());
  }
  return buf;
}

// getEncodedSize + encode into a reused buffer (what Publisher and lcm::LCM::publish do).
template <class Msg>
void Encode(benchmark::State& state) {
  const Msg m = Realistic<Msg>();
  std::vector<uint8_t> buf(m.getEncodedSize());
  for (auto _ : state) {
    const int n = m.getEncodedSize();
    benchmark::DoNotOptimize(m.encode(buf.data(), 0, n));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(buf.size()));
  state.counters["bytes"] = static_cast<double>(buf.size());
}

// Decode into a fresh message (what Subscriber and lcm's typed handlers do per message).
template <class Msg>
void Decode(benchmark::State& state) {
  const std::vector<uint8_t> buf = Encoded(Realistic<Msg>());
  const int n = static_cast<int>(buf.size());
  for (auto _ : state) {
    Msg m;
    if (m.decode(buf.data(), 0, n) != n) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(m);
  }
  state.SetBytesProcessed(state.iterations() * n);
}

// The raw baseline of one hop: encode + decode, no bus.
template <class Msg>
void RawRoundTrip(benchmark::State& state) {
  Msg m = Realistic<Msg>();
  std::vector<uint8_t> buf(m.getEncodedSize());
  for (auto _ : state) {
    ++m.seq;
    const int n = m.getEncodedSize();
    if (static_cast<int>(buf.size()) < n) buf.resize(n);
    m.encode(buf.data(), 0, n);
    Msg out;
    if (out.decode(buf.data(), 0, n) != n) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(out);
  }
}

// MemoryBus with raw bytes: the in-memory transport alone (copy, regex match, dispatch).
template <class Msg>
void MemoryBusRaw(benchmark::State& state) {
  const std::vector<uint8_t> buf = Encoded(Realistic<Msg>());
  MemoryBus bus;
  int64_t received = 0;
  bus.Subscribe("BENCH", [&](const std::string&, const void*, int, double) { ++received; });
  for (auto _ : state) {
    bus.Publish("BENCH", buf.data(), static_cast<int>(buf.size()));
    bus.HandleAll();
  }
  if (received != state.iterations()) state.SkipWithError("messages lost on MemoryBus");
}

// Our typed layer end to end in memory: Publisher (stamp, encode) -> MemoryBus -> Subscriber
// (decode, seq bookkeeping, store latest) -> Get() copy, as a control loop reads it.
template <class Msg>
void PubSubMemoryBus(benchmark::State& state) {
  Msg m = Realistic<Msg>();
  MemoryBus bus;
  Publisher<Msg> pub(bus, "BENCH");
  Subscriber<Msg> sub(bus, "BENCH");
  Sample<Msg> sample;
  for (auto _ : state) {
    pub.Publish(m);
    bus.HandleAll();
    if (!sub.Get(&sample)) state.SkipWithError("nothing received");
    benchmark::DoNotOptimize(sample);
  }
  const RxCounters c = sub.counters();
  if (c.accepted != state.iterations() || c.lost != 0 || c.rejected != 0) {
    state.SkipWithError("subscriber counters do not match the messages sent");
  }
}

void RegisterAll() {
  ForEachMessageType([](auto tag) {
    using Msg = decltype(tag);
    const std::string name = MessageName<Msg>();
    benchmark::RegisterBenchmark(("Encode/" + name).c_str(), Encode<Msg>);
    benchmark::RegisterBenchmark(("Decode/" + name).c_str(), Decode<Msg>);
    benchmark::RegisterBenchmark(("RawRoundTrip/" + name).c_str(), RawRoundTrip<Msg>);
    benchmark::RegisterBenchmark(("MemoryBusRaw/" + name).c_str(), MemoryBusRaw<Msg>);
    benchmark::RegisterBenchmark(("PubSubMemoryBus/" + name).c_str(), PubSubMemoryBus<Msg>);
  });
}

}  // namespace
}  // namespace tp::bench

int main(int argc, char** argv) {
  tp::bench::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
