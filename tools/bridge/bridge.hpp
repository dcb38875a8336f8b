#pragma once
// The logic of tp-bridge, without sockets or threads: what to forward, when (rate limits), what to
// republish, loss/reorder/duplicate counting, loop prevention, pings and link statistics.
// Time is passed in (monotonic seconds), so tests drive it deterministically. Thread-safe: the bus
// thread calls OnLocal(), the link thread OnDatagram() and Poll().
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "tools/bridge/bridge_config.hpp"
#include "tools/bridge/clock_offset.hpp"
#include "tools/bridge/datagram.hpp"
#include "tools/bridge/clock_offset.hpp"
#include "tools/bridge/seq_tracker.hpp"

namespace tp::bridge {

enum class SendResult { kSent, kEmulatedLoss, kError, kUnkeyed /* no session key with the peer yet */ };
// Hands one datagram to the link (socket or emulator).
using SendFn = std::function<SendResult(const uint8_t* data, int size)>;
// Publishes a message on the local LCM; false if the transport refused it.
using PublishFn = std::function<bool(const std::string& channel, const void* data, int size)>;

// Totals since start (field meanings: lcmtypes/bridge_stats_t.lcm).
struct BridgeCounters {
  int64_t tx_datagrams = 0, tx_messages = 0, tx_bytes = 0, tx_coalesced = 0, tx_oversized = 0,
          tx_errors = 0, tx_emulated_lost = 0, echo_suppressed = 0;
  int64_t rx_datagrams = 0, rx_messages = 0, rx_bytes = 0, rx_lost = 0, rx_reordered = 0,
          rx_duplicates = 0, rx_malformed = 0, rx_foreign = 0, rx_rejected_channel = 0,
          rx_stale = 0, rx_peer_restarts = 0, rx_publish_errors = 0, link_down_events = 0;
  double tx_rate_hz = 0, rx_rate_hz = 0, rx_loss_ratio = 0;
  double rtt_ms = -1, rtt_last_ms = -1, one_way_delay_ms = 0;
  bool link_up = false;
  bool peer_seen = false;
};

class Bridge {
 public:
  // Throws ConfigError if a pattern of `config` does not compile.
  Bridge(const BridgeConfig& config, SendFn send, PublishFn publish, uint32_t sender_id);

  // The regex to subscribe to on the local LCM: the union of the to_peer patterns ("" if none).
  std::string LocalSubscription() const;

  // A message seen on the local LCM at monotonic time now_s: forwarded, held by the rate limit,
  // or dropped (not ours, our own republished echo, too large).
  void OnLocal(const std::string& channel, const void* data, int size, double now_s);
  // A datagram from the peer's address; now_utime is the local wall clock (one-way delay).
  void OnDatagram(const uint8_t* data, int size, double now_s, int64_t now_utime);
  // A datagram that could not be used before parsing: from another address, or truncated.
  void OnRejectedDatagram(bool foreign);
  // Timers: sends rate-limited messages whose slot came, pings, expires echoes, link state, rates.
  // Call at least every config.period_s.
  void Poll(double now_s);

  BridgeCounters counters() const;
  // Peer clock minus local clock from the pongs (clock_offset.hpp); a copy, taken under the lock.
  ClockOffsetEstimator clock_offset() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return clock_offset_;
  }
  // Reason of the last rejected datagram ("" if none).
  std::string last_reject_reason() const;

 private:
  struct ChannelState {
    std::string name;
    int out_rule = -1;          // index into to_peer, -1: not forwarded
    bool in_allowed = false;    // matches from_peer
    double next_allowed_s = -1e300;  // rate limit: earliest time of the next send
    bool pending = false;       // a coalesced message waits for its slot
    std::vector<uint8_t> pending_data;
    bool has_in_seq = false;    // highest link seq republished on this channel
    uint64_t last_in_seq = 0;
  };
  struct StringHash {
    using is_transparent = void;
    size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };
  static constexpr size_t kMaxChannels = 1024;   // channels with state; more are not forwarded
  static constexpr size_t kMaxEchoes = 100000;   // remembered republished messages

  ChannelState* Lookup(std::string_view channel);
  void SendData(const std::string& channel, const void* data, int size, uint8_t flags, int copies);
  void SendPingPong(DatagramType type, const PingPayload& ping);
  void Transmit(int size);
  void AdvanceRateSlot(ChannelState* cs, double interval_s, double now_s);
  void RememberEcho(std::string_view channel, const uint8_t* data, int size, double now_s);
  bool ConsumeEcho(std::string_view channel, const void* data, int size);
  void ExpireEchoes(double now_s);
  void Reject(const char* reason);
  // The stages of OnDatagram, under mutex_. The link header: the peer (a new sender id is a
  // restart), link sequence, counters and one-way delay; false when the datagram goes no further
  // (a jump, a duplicate or one too old).
  bool AcceptLinkHeader(const DatagramView& v, int size, double now_s, int64_t now_utime);
  // A pong: the round trip and the clock offset, if it answers a ping of ours.
  void OnPong(const DatagramView& v, double now_s, int64_t now_utime);
  // A data datagram: republished if its channel is allowed and it is not older than the last one
  // of the same state stream.
  void OnData(const DatagramView& v, double now_s);

  BridgeConfig config_;
  std::vector<ChannelPattern> out_patterns_;
  std::vector<ChannelPattern> in_patterns_;
  SendFn send_;
  PublishFn publish_;
  uint32_t sender_id_;

  mutable std::mutex mutex_;
  std::unordered_map<std::string, ChannelState, StringHash, std::equal_to<>> channels_;
  ChannelState scratch_;
  std::vector<ChannelState*> limited_;  // channels with a rate limit (pointers stay valid)
  std::vector<uint8_t> tx_buf_;
  uint64_t next_link_seq_ = 0;
  uint64_t next_ping_id_ = 0;
  double next_ping_s_ = -1e300;

  SeqTracker seq_;
  ClockOffsetEstimator clock_offset_;
  uint32_t peer_id_ = 0;
  double last_rx_s_ = -1e300;
  bool was_up_ = false;
  bool has_owd_ = false;

  std::unordered_map<uint64_t, int> echo_counts_;
  std::deque<std::pair<double, uint64_t>> echo_fifo_;

  double window_start_s_ = -1;
  int64_t window_tx_ = 0, window_rx_ = 0, window_lost_ = 0, window_unique_ = 0;
  int64_t rx_unique_ = 0;  // datagrams that were new or late (not duplicates or too old)

  BridgeCounters c_;
  const char* last_reject_ = "";
};

// FNV-1a over the channel name, a separator and the payload (echo fingerprints).
uint64_t MessageFingerprint(std::string_view channel, const void* data, int size);

}  // namespace tp::bridge
