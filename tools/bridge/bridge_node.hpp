#pragma once
// A running tp-bridge: the Bridge logic wired to the local bus, the UDP link (with optional link
// emulation), TP_HEARTBEAT, TP_BRIDGE_STATS and TP_ESTOP.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/node.hpp"
#include "tools/bridge/bridge.hpp"
#include "tools/bridge/link_emulator.hpp"
#include "tools/bridge/secure_link.hpp"
#include "tools/bridge/udp_link.hpp"
#include "tp/bridge_stats_t.hpp"

namespace tp::bridge {

inline constexpr const char* kStatsChannel = "TP_BRIDGE_STATS";

class BridgeNode {
 public:
  // Opens the UDP socket and subscribes on `bus` (which must outlive the node). Throws
  // std::runtime_error / ConfigError on set-up errors.
  BridgeNode(const BridgeConfig& config, Bus& bus, EstopConfig estop = {});
  ~BridgeNode();

  // Runs the bus thread and the link loop until Stop() or SIGINT/SIGTERM, then deactivates and
  // publishes its last heartbeat. Returns 0.
  int Run();
  void Stop() { stop_.store(true); }

  // The statistics as published on TP_BRIDGE_STATS (utime/seq not stamped).
  bridge_stats_t Stats() const;
  int local_port() const { return link_.local_port(); }

 private:
  SendResult SendToLink(const uint8_t* data, int size);
  SendResult SendSealed(const uint8_t* data, int size);
  void ReceiveDatagrams(std::vector<uint8_t>& rx, std::vector<uint8_t>& plain);
  void Report(double now_s, const LoopStats& loop_stats);
  int32_t Flags(const BridgeCounters& c) const;
  SecureLinkCounters SecureCounters() const;  // zeros with --insecure

  BridgeConfig config_;
  Bus& bus_;
  UdpLink link_;
  std::unique_ptr<LinkEmulator> emulator_;
  // The authenticated link (null with --insecure). The bus thread seals (through the bridge's
  // sends), the link thread opens and says hello: secure_mutex_ keeps them apart.
  std::unique_ptr<SecureLink> secure_;
  mutable std::mutex secure_mutex_;
  std::vector<uint8_t> sealed_;
  std::atomic<int64_t> rx_rate_limited_{0};
  std::atomic<int64_t> deferred_send_errors_{0};
  Bridge bridge_;
  EstopGuard estop_;  // reported only: the bridge forwards whatever the e-stop says
  HeartbeatPublisher heartbeat_;
  Publisher<bridge_stats_t> stats_pub_;
  int subscription_ = -1;
  std::atomic<bool> stop_{false};
  std::string status_;
  Lifecycle life_;  // the heartbeat state; its reason is status_
  double next_report_s_ = 0;
  bool shut_down_ = false;  // Run's loop ended: a clean shutdown
  const std::string kStatusShutdown = "shut down";
};

// A random sender id for the datagram header (never 0).
uint32_t RandomSenderId();

// At most this many datagrams are read per link cycle (bounded work per tick under a flood; the
// rest waits in the socket's queue, which the kernel bounds).
inline constexpr int kMaxDatagramsPerCycle = 256;

}  // namespace tp::bridge
