#include "tools/bridge/bridge_node.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <random>
#include <vector>

#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"

namespace tp::bridge {

namespace {

std::unique_ptr<SecureLink> MakeSecureLink(const SecurityConfig& sc) {
  if (sc.private_key.empty() || sc.peer_public_key.empty()) {
    throw ConfigError("tp-bridge: security.private_key and security.peer_public_key are not set: "
                      "the link would carry commands unauthenticated. Make a key pair per site "
                      "(`tools/tp keys --out FILE`), give each bridge its own key file (--key) and "
                      "the other site's public key (--peer-key), or pass --insecure on a trusted "
                      "test network");
  }
  const SiteKeys mine = LoadSiteKeys(sc.private_key);
  PublicKey peer;
  try {
    peer = ParsePublicKey(sc.peer_public_key, "security.peer_public_key");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  SecureLinkConfig c;
  c.rekey_period_s = sc.rekey_period_s;
  c.hello_period_s = sc.hello_period_s;
  return std::make_unique<SecureLink>(mine, peer, c, NowUtime(), MonotonicSeconds());
}

}  // namespace

uint32_t RandomSenderId() {
  std::random_device rd;
  uint32_t id = 0;
  while (id == 0) id = rd();
  return id;
}

BridgeNode::BridgeNode(const BridgeConfig& config, Bus& bus, EstopConfig estop)
    : config_(config),
      bus_(bus),
      link_(config.listen_address, config.listen_port, config.peer_host, config.peer_port),
      emulator_(config.emulation.enabled() ? std::make_unique<LinkEmulator>(config.emulation)
                                           : nullptr),
      secure_(config.security.insecure ? nullptr : MakeSecureLink(config.security)),
      bridge_(
          config, [this](const uint8_t* d, int n) { return SendToLink(d, n); },
          [this](const std::string& channel, const void* d, int n) {
            return bus_.Publish(channel, d, n);
          },
          RandomSenderId()),
      estop_(bus, config.name, std::move(estop)),
      heartbeat_(bus, config.name, config.heartbeat_rate_hz),
      stats_pub_(bus, kStatsChannel) {
  life_.Configure(status_);
  const std::string regex = bridge_.LocalSubscription();
  if (!regex.empty()) {
    subscription_ = bus_.Subscribe(regex, [this](const std::string& channel, const void* d, int n,
                                                 double t) { bridge_.OnLocal(channel, d, n, t); });
  }
  sealed_.resize(kMaxDatagramBytes + SecureLink::kDataOverhead);
  if (!secure_) {
    spdlog::error("{}: INSECURE: --insecure given: datagrams are neither authenticated nor "
                  "encrypted; anyone who can reach UDP {}:{} can command the other site",
                  config.name, link_.listen_address(), link_.local_port());
  }
  if (emulator_) {
    spdlog::warn("{}: link emulation on: delay {} ms, jitter {} ms, loss {} (seed {})", config.name,
                 config.emulation.delay_ms, config.emulation.jitter_ms, config.emulation.loss,
                 config.emulation.seed);
  }
  spdlog::info("{}: local {} <-> peer {} (UDP {}:{}, {}), {} rule(s) to the peer, {} from it",
               config.name, bus_.url(), config.peer(), link_.listen_address(), link_.local_port(),
               secure_ ? "authenticated and encrypted" : "INSECURE", config.to_peer.size(),
               config.from_peer.size());
}

BridgeNode::~BridgeNode() {
  if (subscription_ >= 0) bus_.Unsubscribe(subscription_);
}

SendResult BridgeNode::SendToLink(const uint8_t* data, int size) {
  if (!secure_) return SendSealed(data, size);
  std::lock_guard<std::mutex> lock(secure_mutex_);
  const int n = secure_->Seal(data, size, sealed_.data(), static_cast<int>(sealed_.size()));
  if (n == 0) return SendResult::kUnkeyed;
  if (n < 0) return SendResult::kError;
  return SendSealed(sealed_.data(), n);
}

SendResult BridgeNode::SendSealed(const uint8_t* data, int size) {
  if (emulator_) {
    return emulator_->Submit(data, size, MonotonicSeconds()) ? SendResult::kSent
                                                              : SendResult::kEmulatedLoss;
  }
  return link_.Send(data, size) ? SendResult::kSent : SendResult::kError;
}

int BridgeNode::Run() {
  BusThread bus_thread(bus_);
  LoopConfig lc;
  lc.period_s = config_.period_s;
  // The link loop is not a control loop: a slow cycle delays datagrams but is never a fault.
  lc.max_consecutive_overruns = 1 << 30;
  PeriodicLoop loop(lc);
  std::vector<uint8_t> rx(kMaxDatagramBytes + 1), plain(kMaxDatagramBytes + 1);
  const auto send_now = [this](const uint8_t* d, int n) {
    if (!link_.Send(d, n)) ++deferred_send_errors_;
  };
  loop.Run([&](const LoopTick&) {
    if (stop_.load()) return false;
    ReceiveDatagrams(rx, plain);
    const double now = MonotonicSeconds();
    if (emulator_) emulator_->Release(now, send_now);
    bridge_.Poll(now);
    Report(now, loop.RecentStats());
    return true;
  });
  shut_down_ = true;  // the last heartbeat, at once, says so
  heartbeat_.PublishOnNextUpdate();
  Report(MonotonicSeconds(), loop.Stats());
  bus_thread.Stop();
  const bridge_stats_t s = Stats();
  spdlog::info("{}: stopped; sent {} datagrams ({} messages), received {} ({} republished), "
               "lost {}, reordered {}, malformed {}, rtt {:.1f} ms",
               config_.name, s.tx_datagrams, s.tx_messages, s.rx_datagrams, s.rx_messages,
               s.rx_lost, s.rx_reordered, s.rx_malformed, s.rtt_ms);
  return 0;
}

void BridgeNode::ReceiveDatagrams(std::vector<uint8_t>& rx, std::vector<uint8_t>& plain) {
  for (int i = 0;; ++i) {
    if (i == kMaxDatagramsPerCycle) {
      ++rx_rate_limited_;  // the rest waits for the next cycle
      break;
    }
    bool from_peer = false;
    const int n = link_.Receive(rx.data(), static_cast<int>(rx.size()), &from_peer);
    if (n < 0) break;
    if (!from_peer) {
      bridge_.OnRejectedDatagram(true);
      continue;
    }
    if (n >= static_cast<int>(rx.size())) {
      bridge_.OnRejectedDatagram(false);
      continue;
    }
    if (!secure_) {
      bridge_.OnDatagram(rx.data(), n, MonotonicSeconds(), NowUtime());
      continue;
    }
    int plain_size = 0;
    SecureLink::Result r;
    {
      std::lock_guard<std::mutex> lock(secure_mutex_);
      r = secure_->Open(rx.data(), n, MonotonicSeconds(), plain.data(), static_cast<int>(plain.size()),
                        &plain_size);
    }
    if (r == SecureLink::Result::kData) {
      bridge_.OnDatagram(plain.data(), plain_size, MonotonicSeconds(), NowUtime());
    }
  }
  if (secure_) {
    std::lock_guard<std::mutex> lock(secure_mutex_);
    const int h = secure_->Hello(MonotonicSeconds(), sealed_.data(), static_cast<int>(sealed_.size()));
    if (h > 0) SendSealed(sealed_.data(), h);
  }
}

bridge_stats_t BridgeNode::Stats() const {
  const BridgeCounters c = bridge_.counters();
  bridge_stats_t s{};
  s.process = config_.name;
  s.peer = config_.peer();
  s.link_up = c.link_up;
  s.tx_datagrams = c.tx_datagrams;
  s.tx_messages = c.tx_messages;
  s.tx_bytes = c.tx_bytes;
  s.tx_coalesced = c.tx_coalesced;
  s.tx_oversized = c.tx_oversized;
  s.tx_errors = c.tx_errors + deferred_send_errors_.load() +
                (emulator_ ? emulator_->overflowed() : 0);
  // The bridge's own datagrams that the emulation dropped (the secure link's HELLOs it drops are
  // not counted: the peer's sequence tracking never sees them either). Overflowed datagrams are
  // reported as send errors, not as emulated loss.
  s.tx_emulated_lost = c.tx_emulated_lost;
  s.echo_suppressed = c.echo_suppressed;
  s.rx_datagrams = c.rx_datagrams;
  s.rx_messages = c.rx_messages;
  s.rx_bytes = c.rx_bytes;
  s.rx_lost = c.rx_lost;
  s.rx_reordered = c.rx_reordered;
  s.rx_duplicates = c.rx_duplicates;
  s.rx_malformed = c.rx_malformed;
  s.rx_foreign = c.rx_foreign;
  s.rx_rejected_channel = c.rx_rejected_channel;
  s.rx_stale = c.rx_stale;
  s.rx_peer_restarts = c.rx_peer_restarts;
  s.link_down_events = c.link_down_events;
  s.tx_rate_hz = c.tx_rate_hz;
  s.rx_rate_hz = c.rx_rate_hz;
  s.rx_loss_ratio = c.rx_loss_ratio;
  s.rtt_ms = c.rtt_ms;
  s.rtt_last_ms = c.rtt_last_ms;
  s.one_way_delay_ms = c.one_way_delay_ms;
  if (secure_) {
    const SecureLinkCounters k = SecureCounters();
    s.secure = true;
    s.tx_unkeyed = k.unkeyed;
    s.rx_auth_failed = k.auth_failed + k.malformed;
    s.rx_unknown_key = k.unknown_key;
    s.rx_replayed = k.replayed + k.stale_hellos;
    s.rekeys = k.rekeys;
  }
  s.rx_rate_limited = rx_rate_limited_.load();
  const ClockOffsetEstimator clock = bridge_.clock_offset();
  s.clock_offset_ms = clock.offset_us() * 1e-3;
  s.clock_offset_uncertainty_ms = clock.valid() ? clock.uncertainty_us(NowUtime()) * 1e-3 : -1.0;
  s.flags = Flags(c);
  return s;
}

SecureLinkCounters BridgeNode::SecureCounters() const {
  if (!secure_) return {};
  std::lock_guard<std::mutex> lock(secure_mutex_);
  return secure_->counters();
}

int32_t BridgeNode::Flags(const BridgeCounters& c) const {
  return (c.link_up ? 0 : bridge_stats_t::FLAG_LINK_DOWN) |
         (c.peer_seen ? 0 : bridge_stats_t::FLAG_NO_PEER_YET) |
         (emulator_ ? bridge_stats_t::FLAG_EMULATION : 0) |
         (estop_.engaged() ? bridge_stats_t::FLAG_ESTOP : 0) |
         (secure_ ? 0 : bridge_stats_t::FLAG_INSECURE);
}

void BridgeNode::Report(double now_s, const LoopStats& loop_stats) {
  estop_.Update(now_s);
  const BridgeCounters c = bridge_.counters();
  if (now_s >= next_report_s_) {
    next_report_s_ = now_s + 1.0 / config_.heartbeat_rate_hz;
    bridge_stats_t s = Stats();
    stats_pub_.Publish(s);
    if (estop_.engaged()) {
      status_ = "e-stop engaged (still forwarding): " + estop_.reason();
    } else if (!c.peer_seen) {
      status_ = "waiting for the peer " + config_.peer();
    } else if (!c.link_up) {
      status_ = fmt::format("link down: nothing from {} for more than {} s", config_.peer(),
                            config_.link_timeout_s);
    } else {
      status_.clear();
    }
    if (!secure_) status_ = "INSECURE link (--insecure: nothing authenticated)" + (status_.empty() ? "" : "; " + status_);
  }
  if (shut_down_) {
    life_.Deactivate(kStatusShutdown);  // refused while an e-stop or a fault latches: that shows
  } else if (estop_.engaged()) {
    life_.Estop(status_);
  } else if (c.peer_seen && !c.link_up) {
    life_.Fault(status_);
  } else {
    RunWithoutMotion(/*ready=*/c.peer_seen, status_, &life_);  // the bridge moves nothing
  }
  RxCounters rx;
  rx.accepted = c.rx_messages;
  rx.rejected = c.rx_malformed + c.rx_foreign + c.rx_rejected_channel;
  rx.rejected += SecureCounters().dropped();
  rx.lost = c.rx_lost;
  rx.reordered = c.rx_reordered;
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), loop_stats, rx, c.link_down_events, Flags(c));
}

}  // namespace tp::bridge
