// tp-bench-messaging: one-way latency and loss between two processes at a fixed rate (1 kHz) for
// real message types, over (a) our layer: tp::Publisher -> LCM udpm -> tp::BusThread ->
// tp::Subscriber, (b) raw LCM: lcm::LCM::publish -> lcm::LCM::handle with a typed handler, and
// (c) a raw UDP datagram of the same size over unicast loopback. The variants run in the same
// pair of processes, interleaved in blocks, at the same rate and sizes.
//
// Method: the program forks a receiver process. The sender logs CLOCK_MONOTONIC just before it
// hands message `seq` to the transport; the receiver logs CLOCK_MONOTONIC when the message reaches
// the application (Subscriber callback after decode and store; lcm typed handler after decode;
// after recv() for UDP). Both read the same clock, so arrival - send is the one-way latency
// without clock synchronisation. At the end the receiver ships its log to the sender through a
// pipe, which matches it by seq.
#include <poll.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <thread>

#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>

#include "bench/codec/sample_messages.hpp"
#include "bench/loop/report.hpp"
#include "bench/messaging/latency.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/udp.hpp"

namespace {

using tp::bench::Arrival;

enum Variant { kTp = 0, kLcm = 1, kUdp = 2, kNumVariants = 3 };
const char* const kVariantNames[kNumVariants] = {"tp", "lcm", "udp"};
const char* const kVariantDescriptions[kNumVariants] = {
    "tp::Publisher -> LCM udpm -> tp::BusThread -> tp::Subscriber (OnMessage)",
    "lcm::LCM::publish -> LCM udpm -> lcm::LCM::handleTimeout on a thread, typed handler",
    "raw UDP datagram of the same payload size, unicast 127.0.0.1, blocking recv on a thread"};

struct Options {
  std::vector<std::string> messages{"wrench_t", "haptic_state_t", "remote_state_t"};
  std::vector<std::string> variants{"tp", "lcm", "udp"};
  double duration_s = 10;   // measured time per variant and message type
  double rate_hz = 1000;
  double block_s = 1.0;     // variants alternate every block
  double warmup_s = 0.2;    // per variant and message type, before the measured blocks
  int port_base = 7790;     // LCM: tp on port_base, raw LCM on port_base + 1
  int udp_port = 15100;
  std::string out = "-";
};

std::string TpUrl(const Options& o) {
  return "udpm://239.255.76.67:" + std::to_string(o.port_base) + "?ttl=0";
}
std::string LcmUrl(const Options& o) {
  return "udpm://239.255.76.67:" + std::to_string(o.port_base + 1) + "?ttl=0";
}
// Same length for both LCM variants, so their datagrams are the same size.
template <class Msg>
std::string TpChannel() { return "BTP_" + tp::bench::MessageName<Msg>(); }
template <class Msg>
std::string LcmChannel() { return "BLC_" + tp::bench::MessageName<Msg>(); }

// UDP payload: the encoded message with [int64 seq][int32 message index] over its first 12 bytes.
constexpr int kUdpHeader = 12;

void WriteAll(int fd, const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  while (n > 0) {
    const ssize_t w = write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw std::runtime_error(std::string("pipe write failed: ") + strerror(errno));
    p += w;
    n -= static_cast<size_t>(w);
  }
}

// Reads exactly n bytes; false on end of file before anything was read.
bool ReadAll(int fd, void* data, size_t n) {
  auto* p = static_cast<uint8_t*>(data);
  size_t got = 0;
  while (got < n) {
    const ssize_t r = read(fd, p + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw std::runtime_error(std::string("pipe read failed: ") + strerror(errno));
    if (r == 0) {
      if (got == 0) return false;
      throw std::runtime_error("pipe closed in the middle of a record");
    }
    got += static_cast<size_t>(r);
  }
  return true;
}

// The raw UDP variant: one socket of the sender process and the receiver's port on 127.0.0.1.
struct UdpPath {
  tp::UdpSocket socket;
  tp::UdpEndpoint to;
};

tp::UdpOptions LoopbackOptions(int port, bool bind) {
  tp::UdpOptions o;
  o.bind = bind;
  o.bind_address = "127.0.0.1";
  o.port = port;
  o.bind_hint = "pick another with --udp-port";
  return o;
}

// ---------------------------------------------------------------- receiver process

// Preallocated, lock-free log of arrivals (several receive threads append).
class ArrivalLog {
 public:
  explicit ArrivalLog(size_t capacity) : records_(capacity) {}
  void Add(int stream, int64_t seq, double t_s) {
    const size_t i = next_.fetch_add(1);
    if (i < records_.size()) {
      records_[i] = Arrival{stream, seq, t_s};
    } else {
      overflow_.fetch_add(1);
    }
  }
  size_t size() const { return std::min(next_.load(), records_.size()); }
  int64_t overflow() const { return overflow_.load(); }
  const Arrival* data() const { return records_.data(); }

 private:
  std::vector<Arrival> records_;
  std::atomic<size_t> next_{0};
  std::atomic<int64_t> overflow_{0};
};

struct ReceiverStream {
  virtual ~ReceiverStream() = default;
};

template <class Msg>
class TypedReceiver final : public ReceiverStream {
 public:
  TypedReceiver(tp::Bus& tp_bus, lcm::LCM& lcm, ArrivalLog& log, int tp_stream, int lcm_stream)
      : sub_(tp_bus, TpChannel<Msg>()), lcm_(lcm) {
    sub_.OnMessage([&log, tp_stream](const tp::Sample<Msg>& s) {
      log.Add(tp_stream, s.msg.seq, tp::MonotonicSeconds());
    });
    lcm_sub_ = lcm.subscribe<Msg>(
        LcmChannel<Msg>(),
        [&log, lcm_stream](const lcm::ReceiveBuffer*, const std::string&, const Msg* m) {
          log.Add(lcm_stream, m->seq, tp::MonotonicSeconds());
        });
  }
  ~TypedReceiver() override { lcm_.unsubscribe(lcm_sub_); }

 private:
  tp::Subscriber<Msg> sub_;
  lcm::LCM& lcm_;
  lcm::Subscription* lcm_sub_ = nullptr;
};

// ---------------------------------------------------------------- sender process

struct SenderStream {
  virtual ~SenderStream() = default;
  // Sends message number `seq` over `variant`; false if the transport refused it.
  virtual bool Send(int variant, int64_t seq) = 0;
};

template <class Msg>
class TypedSender final : public SenderStream {
 public:
  TypedSender(tp::Bus& tp_bus, lcm::LCM& lcm, UdpPath& udp, int32_t message_index)
      : pub_(tp_bus, TpChannel<Msg>()),
        lcm_(lcm),
        lcm_channel_(LcmChannel<Msg>()),
        msg_(tp::bench::Realistic<Msg>()),
        udp_(udp) {
    udp_payload_.resize(std::max(kUdpHeader, msg_.getEncodedSize()));
    msg_.encode(udp_payload_.data(), 0, msg_.getEncodedSize());
    memcpy(udp_payload_.data() + 8, &message_index, sizeof(message_index));
  }
  bool Send(int variant, int64_t seq) override {
    switch (variant) {
      case kTp:
        if (pub_.next_seq() != seq) return false;  // cannot happen: one Publish per seq
        return pub_.Publish(msg_);
      case kLcm:
        msg_.utime = tp::NowUtime();
        msg_.seq = seq;
        return lcm_.publish(lcm_channel_, &msg_) == 0;
      default:
        memcpy(udp_payload_.data(), &seq, sizeof(seq));
        return udp_.socket.SendTo(udp_.to, udp_payload_.data(), udp_payload_.size());
    }
  }

 private:
  tp::Publisher<Msg> pub_;
  lcm::LCM& lcm_;
  std::string lcm_channel_;
  Msg msg_;
  UdpPath& udp_;
  std::vector<uint8_t> udp_payload_;
};

// One supported message type, type-erased.
struct Kind {
  std::string name;
  int payload_bytes = 0;
  std::function<std::unique_ptr<ReceiverStream>(tp::Bus&, lcm::LCM&, ArrivalLog&, int, int)>
      make_receiver;
  std::function<std::unique_ptr<SenderStream>(tp::Bus&, lcm::LCM&, UdpPath&, int)> make_sender;
};

std::vector<Kind> AllKinds() {
  std::vector<Kind> kinds;
  tp::bench::ForEachMessageType([&](auto tag) {
    using Msg = decltype(tag);
    Kind k;
    k.name = tp::bench::MessageName<Msg>();
    k.payload_bytes = tp::bench::Realistic<Msg>().getEncodedSize();
    k.make_receiver = [](tp::Bus& b, lcm::LCM& l, ArrivalLog& log, int tp_stream, int lcm_stream) {
      return std::unique_ptr<ReceiverStream>(
          std::make_unique<TypedReceiver<Msg>>(b, l, log, tp_stream, lcm_stream));
    };
    k.make_sender = [](tp::Bus& b, lcm::LCM& l, UdpPath& udp, int index) {
      return std::unique_ptr<SenderStream>(std::make_unique<TypedSender<Msg>>(b, l, udp, index));
    };
    kinds.push_back(std::move(k));
  });
  return kinds;
}

// Streams are numbered variant * number_of_messages + message index.
struct Plan {
  std::vector<Kind> kinds;   // the selected message types, in order
  std::vector<int> variants; // the selected variants
  int Stream(int variant, int message) const {
    return variant * static_cast<int>(kinds.size()) + message;
  }
  int num_streams() const { return kNumVariants * static_cast<int>(kinds.size()); }
};

int RunReceiver(const Options& o, const Plan& plan, int rt_priority, int cmd_fd, int data_fd) {
  const bool realtime = rt_priority > 0 && tp::TryEnableRealtime(rt_priority, true);
  // Before any thread exists, so every receive thread inherits the scheduling policy.
  const size_t per_stream = static_cast<size_t>((o.duration_s + o.warmup_s) * o.rate_hz) + 1000;
  ArrivalLog log(per_stream * static_cast<size_t>(plan.num_streams()));
  auto tp_bus = tp::MakeLcmBus(TpUrl(o), /*self_test=*/true);
  lcm::LCM lcm(LcmUrl(o));
  if (!lcm.good()) throw std::runtime_error("raw LCM cannot open " + LcmUrl(o));
  tp::UdpSocket udp(LoopbackOptions(o.udp_port, true));
  std::vector<std::unique_ptr<ReceiverStream>> streams;
  for (int m = 0; m < static_cast<int>(plan.kinds.size()); ++m) {
    streams.push_back(
        plan.kinds[m].make_receiver(*tp_bus, lcm, log, plan.Stream(kTp, m), plan.Stream(kLcm, m)));
  }
  std::atomic<bool> stop{false};
  tp::BusThread tp_thread(*tp_bus);
  std::thread lcm_thread([&] {
    while (!stop.load()) lcm.handleTimeout(50);
  });
  std::thread udp_thread([&] {
    std::vector<uint8_t> buf(65536);
    while (!stop.load()) {
      if (!udp.Wait(0.05)) continue;
      const long n = udp.Receive(buf.data(), buf.size());
      const double t = tp::MonotonicSeconds();
      if (n < kUdpHeader) continue;
      int64_t seq;
      int32_t index;
      memcpy(&seq, buf.data(), sizeof(seq));
      memcpy(&index, buf.data() + 8, sizeof(index));
      if (index >= 0 && index < static_cast<int>(plan.kinds.size())) {
        log.Add(plan.Stream(kUdp, index), seq, t);
      }
    }
  });
  const uint8_t ready[2] = {'R', static_cast<uint8_t>(realtime ? 1 : 0)};
  WriteAll(data_fd, ready, sizeof(ready));
  uint8_t cmd = 0;
  ReadAll(cmd_fd, &cmd, 1);  // 'D' (dump) or end of file: either way, stop and report
  stop.store(true);
  tp_thread.Stop();
  lcm_thread.join();
  udp_thread.join();
  const int64_t header[2] = {static_cast<int64_t>(log.size()), log.overflow()};
  WriteAll(data_fd, header, sizeof(header));
  WriteAll(data_fd, log.data(), log.size() * sizeof(Arrival));
  return 0;
}

struct SenderResult {
  std::vector<std::vector<double>> send_t;  // per stream, indexed by seq
  std::vector<int64_t> send_errors;         // per stream
  bool realtime = false;
};

// Sends at 1/period_s for duration_s on one stream, from a tp::PeriodicLoop (absolute deadlines,
// missed slots skipped rather than sent in a burst).
void RunBlock(SenderStream& sender, int variant, double duration_s, double period_s, bool measured,
              std::vector<double>* send_t, int64_t* send_errors) {
  const int64_t n = std::llround(duration_s / period_s);
  tp::LoopConfig config;
  config.period_s = period_s;
  config.stats_window = 10;
  tp::PeriodicLoop loop(config);
  int64_t k = 0;
  loop.Run([&](const tp::LoopTick&) {
    if (k++ >= n) return false;
    const auto seq = static_cast<int64_t>(send_t->size());
    const double t = tp::MonotonicSeconds();
    const bool ok = sender.Send(variant, seq);
    if (!ok) ++*send_errors;
    send_t->push_back(ok && measured ? t : NAN);
    return true;
  });
}

SenderResult RunSender(const Options& o, const Plan& plan, int rt_priority) {
  SenderResult r;
  r.realtime = rt_priority > 0 && tp::TryEnableRealtime(rt_priority, true);
  auto tp_bus = tp::MakeLcmBus(TpUrl(o), /*self_test=*/false);  // publish only, like raw LCM
  lcm::LCM lcm(LcmUrl(o));
  if (!lcm.good()) throw std::runtime_error("raw LCM cannot open " + LcmUrl(o));
  UdpPath udp{tp::UdpSocket(LoopbackOptions(0, false)), {0x7f000001, static_cast<uint16_t>(o.udp_port)}};
  std::vector<std::unique_ptr<SenderStream>> senders;
  for (int m = 0; m < static_cast<int>(plan.kinds.size()); ++m) {
    senders.push_back(plan.kinds[m].make_sender(*tp_bus, lcm, udp, m));
  }
  r.send_t.resize(plan.num_streams());
  r.send_errors.assign(plan.num_streams(), 0);
  const int rounds = std::max(1, static_cast<int>(std::lround(o.duration_s / o.block_s)));
  const double block_s = o.duration_s / rounds;
  for (auto& v : r.send_t) {
    v.reserve(static_cast<size_t>((o.duration_s + o.warmup_s) * o.rate_hz) + 16);
  }
  const double period_s = 1.0 / o.rate_hz;
  auto block = [&](int v, int m, double duration_s, bool measured) {
    const int s = plan.Stream(v, m);
    RunBlock(*senders[m], v, duration_s, period_s, measured, &r.send_t[s], &r.send_errors[s]);
    // Lets the previous stream drain before the next one starts.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };
  for (int m = 0; m < static_cast<int>(plan.kinds.size()); ++m) {
    for (int v : plan.variants) block(v, m, o.warmup_s, false);
  }
  const int nv = static_cast<int>(plan.variants.size());
  for (int round = 0; round < rounds && !tp::StopRequested(); ++round) {
    for (int m = 0; m < static_cast<int>(plan.kinds.size()); ++m) {
      for (int i = 0; i < nv; ++i) block(plan.variants[(i + round) % nv], m, block_s, true);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // in-flight messages
  return r;
}

// The run's settings: rate, duration, realtime granted, the three URLs, the variants.
void JsonSettings(const Options& o, const Plan& plan, int rt_priority, bool sender_realtime,
                  bool receiver_realtime, int64_t overflow, tp::bench::JsonWriter& j) {
  j.Field("benchmark", "messaging");
  j.Field("method",
          "one-way latency = receiver CLOCK_MONOTONIC when the message reaches the application "
          "minus sender CLOCK_MONOTONIC just before it is handed to the transport; two processes "
          "(fork) on one machine, variants interleaved in blocks at the same rate and payload");
  j.Field("rate_hz", o.rate_hz);
  j.Field("duration_s", o.duration_s);
  j.Field("block_s", o.duration_s / std::max(1L, std::lround(o.duration_s / o.block_s)));
  j.Field("warmup_s", o.warmup_s);
  j.Field("rt_priority_requested", rt_priority);
  j.Key("realtime_granted").BeginObject();
  j.Field("sender", sender_realtime).Field("receiver", receiver_realtime).EndObject();
  j.Field("tp_url", TpUrl(o));
  j.Field("lcm_url", LcmUrl(o));
  j.Field("udp", "127.0.0.1:" + std::to_string(o.udp_port));
  j.Field("receiver_log_overflow", overflow);
  j.Key("variants").BeginObject();
  for (int v : plan.variants) j.Field(kVariantNames[v], kVariantDescriptions[v]);
  j.EndObject();
}

// One "results" entry per (message, variant): counts and latency; returns them by [message][variant].
std::vector<std::vector<tp::bench::StreamResult>> JsonResults(const Plan& plan, const SenderResult& sent,
                                                              const std::vector<Arrival>& arrivals,
                                                              tp::bench::JsonWriter& j) {
  std::vector<std::vector<Arrival>> by_stream(plan.num_streams());
  for (const Arrival& a : arrivals) {
    if (a.stream >= 0 && a.stream < plan.num_streams()) by_stream[a.stream].push_back(a);
  }
  j.Key("results").BeginArray();
  std::vector<std::vector<tp::bench::StreamResult>> results(
      plan.kinds.size(), std::vector<tp::bench::StreamResult>(kNumVariants));
  for (int m = 0; m < static_cast<int>(plan.kinds.size()); ++m) {
    for (int v : plan.variants) {
      const int s = plan.Stream(v, m);
      const auto r = tp::bench::MatchArrivals(sent.send_t[s], by_stream[s]);
      results[m][v] = r;
      j.BeginObject();
      j.Field("message", plan.kinds[m].name);
      j.Field("payload_bytes", plan.kinds[m].payload_bytes);
      j.Field("variant", kVariantNames[v]);
      j.Field("sent", r.sent);
      j.Field("received", r.received);
      j.Field("lost", r.lost);
      j.Field("loss_ratio", r.sent > 0 ? static_cast<double>(r.lost) / r.sent : 0.0);
      j.Field("duplicates", r.duplicates);
      j.Field("unexpected", r.unexpected);
      j.Field("send_errors", sent.send_errors[s]);
      j.SummaryObject("latency_us", r.latency_s, 1e6);
      j.EndObject();
    }
  }
  j.EndArray();
  return results;
}

// The "ratios" array: per message, tp over lcm, lcm over udp, tp over udp (the variants measured).
void JsonRatios(const Plan& plan, const std::vector<std::vector<tp::bench::StreamResult>>& results,
                tp::bench::JsonWriter& j) {
  auto has = [&](int v) {
    return std::find(plan.variants.begin(), plan.variants.end(), v) != plan.variants.end();
  };
  auto ratio = [](double a, double b) { return b > 0 ? a / b : NAN; };
  j.Key("ratios").BeginArray();
  for (int m = 0; m < static_cast<int>(plan.kinds.size()); ++m) {
    const auto& tp_r = results[m][kTp].latency_s;
    const auto& lcm_r = results[m][kLcm].latency_s;
    const auto& udp_r = results[m][kUdp].latency_s;
    j.BeginObject();
    j.Field("message", plan.kinds[m].name);
    if (has(kTp) && has(kLcm)) {
      j.Field("tp_over_lcm_p50", ratio(tp_r.p50, lcm_r.p50));
      j.Field("tp_over_lcm_p99", ratio(tp_r.p99, lcm_r.p99));
      j.Field("tp_over_lcm_p999", ratio(tp_r.p999, lcm_r.p999));
      j.Field("tp_minus_lcm_p50_us", (tp_r.p50 - lcm_r.p50) * 1e6);
    }
    if (has(kLcm) && has(kUdp)) {
      j.Field("lcm_over_udp_p50", ratio(lcm_r.p50, udp_r.p50));
      j.Field("lcm_over_udp_p99", ratio(lcm_r.p99, udp_r.p99));
    }
    if (has(kTp) && has(kUdp)) j.Field("tp_over_udp_p50", ratio(tp_r.p50, udp_r.p50));
    j.EndObject();
  }
  j.EndArray();
}

std::string Json(const Options& o, const Plan& plan, int rt_priority, const SenderResult& sent,
                 bool receiver_realtime, const std::vector<Arrival>& arrivals, int64_t overflow) {
  tp::bench::JsonWriter j;
  j.BeginObject();
  JsonSettings(o, plan, rt_priority, sent.realtime, receiver_realtime, overflow, j);
  const auto results = JsonResults(plan, sent, arrivals, j);
  JsonRatios(plan, results, j);
  j.EndObject();
  return j.str();
}

// The message kinds and variants named on the command line; throws on an unknown name.
Plan MakePlan(const Options& o) {
  Plan plan;
  const std::vector<Kind> all = AllKinds();
  for (const auto& name : o.messages) {
    auto it = std::find_if(all.begin(), all.end(), [&](const Kind& k) { return k.name == name; });
    if (it == all.end()) {
      std::string known;
      for (const auto& k : all) known += " " + k.name;
      throw std::runtime_error("--messages: unknown message type '" + name + "'; known:" + known);
    }
    plan.kinds.push_back(*it);
  }
  for (const auto& name : o.variants) {
    int v = 0;
    while (v < kNumVariants && name != kVariantNames[v]) ++v;
    if (v == kNumVariants) throw std::runtime_error("--variants: unknown '" + name + "' (tp, lcm, udp)");
    plan.variants.push_back(v);
  }
  return plan;
}

int Run(const Options& o, const tp::CommonOptions& common) {
  const Plan plan = MakePlan(o);
  int to_child[2], from_child[2];
  if (pipe(to_child) != 0 || pipe(from_child) != 0) throw std::runtime_error("pipe() failed");
  // Fork before any thread exists in this process.
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + strerror(errno));
  if (pid == 0) {
    close(to_child[1]);
    close(from_child[0]);
    int code = 1;
    try {
      code = RunReceiver(o, plan, common.rt_priority, to_child[0], from_child[1]);
    } catch (const std::exception& e) {
      spdlog::error("receiver: {}", e.what());
    }
    _exit(code);
  }
  close(to_child[0]);
  close(from_child[1]);
  auto reap = [&] {
    close(to_child[1]);
    int status = 0;
    waitpid(pid, &status, 0);
    return status;
  };
  uint8_t ready[2] = {0, 0};
  pollfd pfd{from_child[0], POLLIN, 0};
  if (poll(&pfd, 1, 30000) <= 0 || !ReadAll(from_child[0], ready, sizeof(ready)) || ready[0] != 'R') {
    kill(pid, SIGTERM);
    reap();
    throw std::runtime_error("the receiver process did not start (see its error above)");
  }
  SenderResult sent;
  try {
    sent = RunSender(o, plan, common.rt_priority);
  } catch (...) {
    reap();
    throw;
  }
  const uint8_t dump = 'D';
  WriteAll(to_child[1], &dump, 1);
  int64_t header[2] = {0, 0};
  if (!ReadAll(from_child[0], header, sizeof(header))) {
    reap();
    throw std::runtime_error("the receiver process died before reporting");
  }
  std::vector<Arrival> arrivals(static_cast<size_t>(header[0]));
  if (header[0] > 0) ReadAll(from_child[0], arrivals.data(), arrivals.size() * sizeof(Arrival));
  close(from_child[0]);
  const int status = reap();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("the receiver process failed (status " + std::to_string(status) + ")");
  }
  if (tp::StopRequested()) spdlog::warn("stopped early by a signal; the figures cover a shorter run");
  tp::bench::WriteTextFile(
      o.out, Json(o, plan, common.rt_priority, sent, ready[1] != 0, arrivals, header[1]));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"One-way latency and loss between two processes: our LCM layer vs raw LCM vs raw "
               "UDP, same rate and message sizes; writes JSON"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  Options o;
  std::string known;
  for (const auto& k : AllKinds()) known += " " + k.name;
  app.add_option("--messages", o.messages, "message types (any of:" + known + ")")->delimiter(',');
  app.add_option("--variants", o.variants, "transports: tp, lcm, udp")->delimiter(',');
  app.add_option("--duration", o.duration_s, "measured seconds per variant and message type")
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--rate", o.rate_hz, "messages per second")->check(CLI::Range(1.0, 20000.0));
  app.add_option("--block", o.block_s, "seconds per block; variants alternate every block")
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--warmup", o.warmup_s, "unmeasured seconds per variant and message type first")
      ->check(CLI::Range(0.0, 60.0));
  app.add_option("--port-base", o.port_base, "LCM ports: ours on this one, raw LCM on the next")
      ->check(CLI::Range(1024, 65534));
  app.add_option("--udp-port", o.udp_port, "UDP port for the raw socket variant")
      ->check(CLI::Range(1024, 65535));
  app.add_option("--out", o.out, "output JSON file ('-': stdout)");
  return tp::RunMain(app, argc, argv, &common, [&] { return Run(o, common); });
}
