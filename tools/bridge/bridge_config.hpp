#pragma once
// Configuration of tp-bridge (see config/bridge_master.yaml for every key with its default).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/config/config.hpp"

namespace tp::bridge {

// A compiled POSIX extended regex that must match a whole channel name (LCM's semantics).
class ChannelPattern {
 public:
  // Throws std::invalid_argument with the regcomp message when `regex` does not compile.
  explicit ChannelPattern(const std::string& regex);
  bool Matches(const std::string& channel) const;
  const std::string& regex() const { return regex_; }

 private:
  struct Compiled;
  std::string regex_;
  std::shared_ptr<const Compiled> compiled_;
};

enum class RuleKind {
  kState,  // latest value wins: rate limited, coalesced, late (reordered) values dropped
  kEvent,  // every message matters: never rate limited, sent `copies` times, always delivered
};

// One channel pattern forwarded from the local LCM to the peer. Rules are tried in order; the first
// whose pattern matches a channel decides how it is forwarded.
struct ForwardRule {
  std::string channel;          // POSIX extended regex, whole-name match
  RuleKind kind = RuleKind::kState;
  double max_rate_hz = 0;       // state: per concrete channel; 0 = no limit
  int copies = 1;               // event: identical datagrams per message (receiver drops repeats)
};

// Link emulation for tests (applied to this bridge's outgoing datagrams).
struct EmulationConfig {
  double delay_ms = 0;          // added one-way delay [ms]
  double jitter_ms = 0;         // delay varies uniformly in [delay - jitter, delay + jitter], >= 0 [ms]
  double loss = 0;              // probability that a datagram is dropped, 0..1
  uint64_t seed = 1;            // random generator seed (jitter and loss)
  bool enabled() const { return delay_ms > 0 || jitter_ms > 0 || loss > 0; }
};

// The authenticated link (tools/bridge/secure_link.hpp, docs/security.md).
struct SecurityConfig {
  bool insecure = false;          // no authentication at all (trusted test networks only)
  std::string private_key;        // this site's key file (`tools/tp keys --out FILE`)
  std::string peer_public_key;    // the other site's public key, 64 hex digits
  double rekey_period_s = 300;    // new session keys this often
  double hello_period_s = 1.0;    // key announcements (a restarted peer resyncs within this)
};

struct BridgeConfig {
  std::string name = "tp-bridge";           // process name in TP_HEARTBEAT / TP_BRIDGE_STATS
  std::string local_url;                    // local LCM; "" = --lcm-url / $TP_LCM_URL / default
  std::string listen_address;               // local address of the UDP socket; "": the address
                                            // of the interface towards the peer (0.0.0.0: every one)
  int listen_port = 17667;                  // UDP port this bridge receives on (and sends from)
  std::string peer_host;                    // the other bridge (IPv4 address or host name)
  int peer_port = 17667;
  std::vector<ForwardRule> to_peer;         // local -> peer
  std::vector<std::string> from_peer;       // peer -> local: channel patterns accepted
  double ping_rate_hz = 10;                 // link pings (RTT, liveness)
  double link_timeout_s = 1.0;              // no datagram for this long: link down
  double heartbeat_rate_hz = 10;            // TP_HEARTBEAT and TP_BRIDGE_STATS
  double period_s = 0.001;                  // receive/timer loop period
  double echo_window_s = 1.0;               // how long a republished message is remembered
  double rate_window_s = 1.0;               // window of tx/rx rates and loss ratio
  int max_datagram_bytes = 65507;           // larger messages are not sent (counted)
  EmulationConfig emulation;
  SecurityConfig security;

  std::string peer() const { return peer_host + ":" + std::to_string(peer_port); }
};

// Parses "host:port" (or "port" / ":port", taking `default_host`, which may be "" when
// `host_optional`). Throws ConfigError via `node.Fail(key, ...)` when malformed.
void ParseHostPort(const ConfigNode& node, const std::string& key, const std::string& text,
                   const std::string& default_host, std::string* host, int* port,
                   bool host_optional = false);

// Reads a bridge configuration; every value range-checked; unknown keys are errors.
// Throws ConfigError naming the file and key.
BridgeConfig LoadBridgeConfig(const ConfigNode& root);

// Checks invariants that flags may have broken after loading (throws ConfigError).
void ValidateBridgeConfig(const BridgeConfig& config, const std::string& origin);

}  // namespace tp::bridge
