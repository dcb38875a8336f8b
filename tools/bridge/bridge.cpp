#include "tools/bridge/bridge.hpp"

#include <algorithm>
#include <cmath>

#include "common/runtime/clock.hpp"

namespace tp::bridge {

uint64_t MessageFingerprint(std::string_view channel, const void* data, int size) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](uint8_t b) {
    h ^= b;
    h *= 1099511628211ull;
  };
  for (char c : channel) mix(static_cast<uint8_t>(c));
  mix(0);
  const auto* p = static_cast<const uint8_t*>(data);
  for (int i = 0; i < size; ++i) mix(p[i]);
  return h;
}

Bridge::Bridge(const BridgeConfig& config, SendFn send, PublishFn publish, uint32_t sender_id)
    : config_(config), send_(std::move(send)), publish_(std::move(publish)), sender_id_(sender_id) {
  auto compile = [&](const std::string& regex, const char* list) {
    try {
      return ChannelPattern(regex);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string(list) + " pattern '" + regex + "': " + e.what());
    }
  };
  for (const auto& r : config_.to_peer) out_patterns_.push_back(compile(r.channel, "to_peer"));
  for (const auto& r : config_.from_peer) in_patterns_.push_back(compile(r, "from_peer"));
  tx_buf_.resize(static_cast<size_t>(config_.max_datagram_bytes));
  channels_.reserve(64);
}

std::string Bridge::LocalSubscription() const {
  std::string regex;
  for (const auto& r : config_.to_peer) regex += (regex.empty() ? "(" : "|(") + r.channel + ")";
  return regex.empty() ? regex : "(" + regex + ")";
}

Bridge::ChannelState* Bridge::Lookup(std::string_view channel) {
  auto it = channels_.find(channel);
  if (it != channels_.end()) return &it->second;
  ChannelState cs;
  cs.name = std::string(channel);
  for (size_t i = 0; i < out_patterns_.size(); ++i) {
    if (out_patterns_[i].Matches(cs.name)) {
      cs.out_rule = static_cast<int>(i);
      break;
    }
  }
  for (const auto& p : in_patterns_) {
    if (p.Matches(cs.name)) {
      cs.in_allowed = true;
      break;
    }
  }
  // Only names that match a pattern are remembered, so junk names from the network cannot fill
  // the cache; past kMaxChannels names are answered from a scratch entry and not forwarded.
  if (cs.out_rule < 0 && !cs.in_allowed) {
    scratch_ = std::move(cs);
    return &scratch_;
  }
  if (channels_.size() >= kMaxChannels) {
    scratch_ = std::move(cs);
    scratch_.out_rule = -1;
    return &scratch_;
  }
  ChannelState* stored = &channels_.emplace(cs.name, std::move(cs)).first->second;
  if (stored->out_rule >= 0) {
    const ForwardRule& rule = config_.to_peer[stored->out_rule];
    if (rule.kind == RuleKind::kState && rule.max_rate_hz > 0) limited_.push_back(stored);
  }
  return stored;
}

void Bridge::OnLocal(const std::string& channel, const void* data, int size, double now_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (size < 0) return;
  ChannelState* cs = Lookup(channel);
  if (cs->out_rule < 0) return;
  if (!echo_counts_.empty() && ConsumeEcho(channel, data, size)) {
    ++c_.echo_suppressed;
    return;
  }
  if (kHeaderBytes + static_cast<long long>(channel.size()) + size > config_.max_datagram_bytes) {
    ++c_.tx_oversized;
    return;
  }
  const ForwardRule& rule = config_.to_peer[cs->out_rule];
  if (rule.kind == RuleKind::kEvent) {
    SendData(cs->name, data, size, kFlagEvent, rule.copies);
    return;
  }
  if (rule.max_rate_hz <= 0) {
    SendData(cs->name, data, size, 0, 1);
    return;
  }
  if (now_s >= cs->next_allowed_s) {
    if (cs->pending) {  // its slot passed but Poll() has not run yet: this newer one replaces it
      cs->pending = false;
      ++c_.tx_coalesced;
    }
    SendData(cs->name, data, size, 0, 1);
    AdvanceRateSlot(cs, 1.0 / rule.max_rate_hz, now_s);
    return;
  }
  if (cs->pending) ++c_.tx_coalesced;  // latest value wins
  cs->pending = true;
  const auto* p = static_cast<const uint8_t*>(data);
  cs->pending_data.assign(p, p + size);
}

void Bridge::AdvanceRateSlot(ChannelState* cs, double interval_s, double now_s) {
  // Keep the slot grid while sending on schedule (no drift), restart it after a quiet period.
  cs->next_allowed_s = now_s - cs->next_allowed_s < interval_s ? cs->next_allowed_s + interval_s
                                                                : now_s + interval_s;
}

void Bridge::SendData(const std::string& channel, const void* data, int size, uint8_t flags,
                      int copies) {
  DatagramHeader h;
  h.type = DatagramType::kData;
  h.flags = flags;
  h.sender_id = sender_id_;
  h.link_seq = next_link_seq_++;
  h.send_utime = NowUtime();
  const int n = EncodeDatagram(h, channel, data, size, tx_buf_.data(),
                               static_cast<int>(tx_buf_.size()));
  if (n < 0) {
    ++c_.tx_oversized;
    return;
  }
  ++c_.tx_messages;
  for (int k = 0; k < copies; ++k) Transmit(n);
}

void Bridge::SendPingPong(DatagramType type, const PingPayload& ping) {
  uint8_t payload[kPingPayloadBytes];
  EncodePing(ping, payload);
  DatagramHeader h;
  h.type = type;
  h.sender_id = sender_id_;
  h.link_seq = next_link_seq_++;
  h.send_utime = NowUtime();
  const int n = EncodeDatagram(h, {}, payload, kPingPayloadBytes, tx_buf_.data(),
                               static_cast<int>(tx_buf_.size()));
  if (n > 0) Transmit(n);
}

void Bridge::Transmit(int size) {
  ++c_.tx_datagrams;
  c_.tx_bytes += size;
  switch (send_(tx_buf_.data(), size)) {
    case SendResult::kSent:
      break;
    case SendResult::kEmulatedLoss:
      ++c_.tx_emulated_lost;
      break;
    case SendResult::kError:
      ++c_.tx_errors;
      break;
    case SendResult::kUnkeyed:  // counted by the secure link
      break;
  }
}

void Bridge::Reject(const char* reason) {
  ++c_.rx_malformed;
  last_reject_ = reason;
}

void Bridge::OnRejectedDatagram(bool foreign) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (foreign) {
    ++c_.rx_foreign;
    last_reject_ = "datagram from an address other than the peer";
  } else {
    Reject("oversized (truncated by the socket)");
  }
}

void Bridge::OnDatagram(const uint8_t* data, int size, double now_s, int64_t now_utime) {
  std::lock_guard<std::mutex> lock(mutex_);
  DatagramView v;
  if (const char* reason = DecodeDatagram(data, size, &v)) {
    Reject(reason);
    return;
  }
  if (!AcceptLinkHeader(v, size, now_s, now_utime)) return;
  switch (v.header.type) {
    case DatagramType::kPing:
      SendPingPong(DatagramType::kPong, DecodePing(v.payload));
      return;
    case DatagramType::kPong:
      OnPong(v, now_s, now_utime);
      return;
    case DatagramType::kData:
      OnData(v, now_s);
      return;
  }
}

bool Bridge::AcceptLinkHeader(const DatagramView& v, int size, double now_s, int64_t now_utime) {
  if (!c_.peer_seen || v.header.sender_id != peer_id_) {
    if (c_.peer_seen) {
      ++c_.rx_peer_restarts;
      for (auto& [name, cs] : channels_) cs.has_in_seq = false;
    }
    c_.peer_seen = true;
    peer_id_ = v.header.sender_id;
    seq_.Reset();
  }
  const SeqTracker::Result r = seq_.Observe(v.header.link_seq);
  if (r == SeqTracker::Result::kJump) {
    Reject("link sequence number jumped too far ahead");
    return false;
  }
  c_.rx_lost = seq_.lost();
  c_.rx_reordered = seq_.reordered();
  c_.rx_duplicates = seq_.duplicates();
  ++c_.rx_datagrams;
  c_.rx_bytes += size;
  last_rx_s_ = now_s;
  if (r == SeqTracker::Result::kDuplicate || r == SeqTracker::Result::kTooOld) return false;
  ++rx_unique_;

  const double owd_ms = static_cast<double>(now_utime - v.header.send_utime) * 1e-3;
  c_.one_way_delay_ms = has_owd_ ? c_.one_way_delay_ms + (owd_ms - c_.one_way_delay_ms) / 8 : owd_ms;
  has_owd_ = true;
  return true;
}

void Bridge::OnPong(const DatagramView& v, double now_s, int64_t now_utime) {
  const PingPayload p = DecodePing(v.payload);
  const double rtt_s = now_s - static_cast<double>(p.t_send_ns) * 1e-9;
  if (p.ping_id == 0 || p.ping_id > next_ping_id_ || !(rtt_s >= 0 && rtt_s < 60)) {
    Reject("pong that answers no ping of ours");
    return;
  }
  c_.rtt_last_ms = rtt_s * 1e3;
  clock_offset_.AddPong(v.header.send_utime, now_utime, rtt_s * 1e6);
  c_.rtt_ms = c_.rtt_ms < 0 ? c_.rtt_last_ms : c_.rtt_ms + (c_.rtt_last_ms - c_.rtt_ms) / 8;
}

void Bridge::OnData(const DatagramView& v, double now_s) {
  ChannelState* cs = Lookup(v.channel);
  if (!cs->in_allowed) {
    ++c_.rx_rejected_channel;
    last_reject_ = "channel not in from_peer";
    return;
  }
  if ((v.header.flags & kFlagEvent) == 0) {
    if (cs->has_in_seq && v.header.link_seq < cs->last_in_seq) {
      ++c_.rx_stale;  // a newer value of this state stream was already republished
      return;
    }
  }
  if (!cs->has_in_seq || v.header.link_seq > cs->last_in_seq) cs->last_in_seq = v.header.link_seq;
  cs->has_in_seq = true;
  if (cs->out_rule >= 0) RememberEcho(v.channel, v.payload, v.payload_size, now_s);
  if (publish_(cs->name, v.payload, v.payload_size)) {
    ++c_.rx_messages;
  } else {
    ++c_.rx_publish_errors;
  }
}

void Bridge::RememberEcho(std::string_view channel, const uint8_t* data, int size, double now_s) {
  const uint64_t h = MessageFingerprint(channel, data, size);
  ++echo_counts_[h];
  echo_fifo_.emplace_back(now_s + config_.echo_window_s, h);
  if (echo_fifo_.size() > kMaxEchoes) ExpireEchoes(INFINITY);
}

bool Bridge::ConsumeEcho(std::string_view channel, const void* data, int size) {
  auto it = echo_counts_.find(MessageFingerprint(channel, data, size));
  if (it == echo_counts_.end()) return false;
  if (--it->second <= 0) echo_counts_.erase(it);
  return true;
}

void Bridge::ExpireEchoes(double now_s) {
  // now_s = INFINITY: drop just the oldest entry (the table is full).
  const bool one = std::isinf(now_s);
  while (!echo_fifo_.empty() && (one || echo_fifo_.front().first <= now_s)) {
    auto it = echo_counts_.find(echo_fifo_.front().second);
    if (it != echo_counts_.end() && --it->second <= 0) echo_counts_.erase(it);
    echo_fifo_.pop_front();
    if (one) break;
  }
}

void Bridge::Poll(double now_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (ChannelState* cs : limited_) {
    if (cs->pending && now_s >= cs->next_allowed_s) {
      cs->pending = false;
      SendData(cs->name, cs->pending_data.data(), static_cast<int>(cs->pending_data.size()), 0, 1);
      AdvanceRateSlot(cs, 1.0 / config_.to_peer[cs->out_rule].max_rate_hz, now_s);
    }
  }
  if (now_s >= next_ping_s_) {
    const double interval = 1.0 / config_.ping_rate_hz;
    next_ping_s_ = now_s - next_ping_s_ < interval ? next_ping_s_ + interval : now_s + interval;
    SendPingPong(DatagramType::kPing,
                 PingPayload{++next_ping_id_, static_cast<int64_t>(std::llround(now_s * 1e9))});
  }
  ExpireEchoes(now_s);

  c_.link_up = c_.peer_seen && now_s - last_rx_s_ <= config_.link_timeout_s;
  if (was_up_ && !c_.link_up) ++c_.link_down_events;
  was_up_ = c_.link_up;

  if (window_start_s_ < 0) {
    window_start_s_ = now_s;
  } else if (now_s - window_start_s_ >= config_.rate_window_s) {
    const double dt = now_s - window_start_s_;
    c_.tx_rate_hz = static_cast<double>(c_.tx_datagrams - window_tx_) / dt;
    c_.rx_rate_hz = static_cast<double>(c_.rx_datagrams - window_rx_) / dt;
    const int64_t lost = c_.rx_lost - window_lost_;
    const int64_t got = rx_unique_ - window_unique_;
    c_.rx_loss_ratio = lost + got > 0 ? std::clamp(static_cast<double>(lost) / (lost + got), 0.0, 1.0)
                                      : 0.0;
    window_start_s_ = now_s;
    window_tx_ = c_.tx_datagrams;
    window_rx_ = c_.rx_datagrams;
    window_lost_ = c_.rx_lost;
    window_unique_ = rx_unique_;
  }
}

BridgeCounters Bridge::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return c_;
}

std::string Bridge::last_reject_reason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_reject_;
}

}  // namespace tp::bridge
