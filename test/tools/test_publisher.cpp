// tp-test-publisher: publishes test_messages.hpp messages at exact rates for the tools tests.
//   tp-test-publisher --stream HAPTIC_LEFT_STATE:haptic_state:1000 --stream X:wrench:100:10 ...
// A stream is CHANNEL:KIND:RATE_HZ[:DROP_EVERY]; with DROP_EVERY = N every N-th seq (seq % N ==
// N - 1) is skipped (counted in seq, not sent) so receivers see known losses. Kinds: haptic_state,
// platform_state, remote_state, heartbeat, wrench, unknown (a fingerprint no type has), garbage
// (a wrench_t fingerprint on a truncated body). Deadlines are absolute (CLOCK_MONOTONIC); a late
// wake-up publishes every message that fell due, so the average rate is exact.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "test/tools/test_messages.hpp"

namespace {

struct Stream {
  std::string channel, kind;
  double rate_hz = 0;
  int64_t drop_every = 0;
  int64_t seq = 0;
  double next_s = 0;
  int64_t sent = 0;
};

Stream ParseStream(const std::string& spec) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t c = spec.find(':', start);
    parts.push_back(spec.substr(start, c == std::string::npos ? c : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  if (parts.size() < 3 || parts.size() > 4)
    throw std::runtime_error("--stream " + spec + ": expected CHANNEL:KIND:RATE_HZ[:DROP_EVERY]");
  Stream s;
  s.channel = parts[0];
  s.kind = parts[1];
  s.rate_hz = std::stod(parts[2]);
  if (!(s.rate_hz > 0 && s.rate_hz <= 20000))
    throw std::runtime_error("--stream " + spec + ": rate must be in (0, 20000] Hz");
  if (parts.size() == 4) s.drop_every = std::stoll(parts[3]);
  static const char* kKinds[] = {"haptic_state", "platform_state", "remote_state", "heartbeat",
                                 "wrench", "unknown", "garbage"};
  bool ok = false;
  for (const char* k : kKinds) ok |= s.kind == k;
  if (!ok) throw std::runtime_error("--stream " + spec + ": unknown kind '" + s.kind + "'");
  return s;
}

template <class Msg, class Fill>
bool Send(tp::Bus& bus, const std::string& channel, int64_t seq, Fill fill) {
  Msg m{};
  fill(seq, &m);
  m.utime = tp::NowUtime();
  m.seq = seq;
  tp::Publisher<Msg> pub(bus, channel);
  return pub.PublishAsIs(m);
}

bool Publish(tp::Bus& bus, const Stream& s) {
  if (s.kind == "haptic_state")
    return Send<tp::haptic_state_t>(bus, s.channel, s.seq, tp::testing::FillHapticState);
  if (s.kind == "platform_state")
    return Send<tp::platform_state_t>(bus, s.channel, s.seq, tp::testing::FillPlatformState);
  if (s.kind == "remote_state")
    return Send<tp::remote_state_t>(bus, s.channel, s.seq, tp::testing::FillRemoteState);
  if (s.kind == "heartbeat")
    return Send<tp::heartbeat_t>(bus, s.channel, s.seq, tp::testing::FillHeartbeat);
  if (s.kind == "wrench") return Send<tp::wrench_t>(bus, s.channel, s.seq, tp::testing::FillWrench);
  if (s.kind == "unknown") {
    uint8_t b[16] = {0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef};
    for (int k = 0; k < 8; ++k) b[8 + k] = static_cast<uint8_t>(s.seq >> (56 - 8 * k));
    return bus.Publish(s.channel, b, sizeof(b));
  }
  // garbage: a valid wrench_t cut short
  tp::wrench_t w{};
  w.seq = s.seq;
  std::vector<uint8_t> b(w.getEncodedSize());
  w.encode(b.data(), 0, static_cast<int>(b.size()));
  return bus.Publish(s.channel, b.data(), static_cast<int>(b.size()) - 5);
}

void SleepUntil(double t_s) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t_s);
  ts.tv_nsec = static_cast<long>((t_s - static_cast<double>(ts.tv_sec)) * 1e9);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tp-test-publisher: messages with known content at exact rates (tools tests)"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  std::vector<std::string> specs;
  double duration_s = 0;
  int64_t count = 0;
  app.add_option("--stream", specs, "CHANNEL:KIND:RATE_HZ[:DROP_EVERY] (repeatable)")->required();
  app.add_option("--duration", duration_s, "stop after this many seconds (0: until a stop signal)");
  app.add_option("--count", count, "each stream stops after this many seq values (0: no limit)");
  return tp::RunMain(app, argc, argv, &common, [&] {
    std::vector<Stream> streams;
    for (const auto& s : specs) streams.push_back(ParseStream(s));
    auto bus = tp::MakeLcmBus(common.lcm_url);
    const double start = tp::MonotonicSeconds();
    for (auto& s : streams) s.next_s = start;
    std::printf("publishing %zu stream(s) on %s\n", streams.size(), bus->url().c_str());
    std::fflush(stdout);
    while (!tp::StopRequested()) {
      const double now = tp::MonotonicSeconds();
      if (duration_s > 0 && now - start >= duration_s) break;
      bool all_done = true;
      double next = std::numeric_limits<double>::infinity();
      for (auto& s : streams) {
        while ((count == 0 || s.seq < count) && s.next_s <= now) {
          if (!(s.drop_every > 0 && s.seq % s.drop_every == s.drop_every - 1)) {
            if (!Publish(*bus, s)) throw std::runtime_error("publish failed on " + s.channel);
            ++s.sent;
          }
          ++s.seq;
          s.next_s = start + static_cast<double>(s.seq) / s.rate_hz;
        }
        if (count == 0 || s.seq < count) {
          all_done = false;
          next = std::min(next, s.next_s);
        }
      }
      if (all_done) break;
      if (duration_s > 0) next = std::min(next, start + duration_s);
      SleepUntil(next);
    }
    for (const auto& s : streams)
      std::printf("%s: %lld sent, last seq %lld\n", s.channel.c_str(),
                  static_cast<long long>(s.sent), static_cast<long long>(s.seq - 1));
    return 0;
  });
}
