#pragma once
// tp-tracking's process logic: drains the UDP socket into the receiver and publishes
// TRACKING_OPERATOR, TRACKING_PLATFORM, TRACKING_BODIES and the heartbeat at the output rate.
#include <memory>
#include <string>

#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "common/runtime/udp.hpp"
#include "master/tracking/tracking.hpp"

namespace tp {

class TrackingNode {
 public:
  TrackingNode(Bus& bus, const TrackingConfig& config, double start_s, EstopConfig estop = {});

  // Reads every pending datagram (at most max_datagrams) from `socket`. Returns how many.
  int Drain(UdpSocket& socket, double now_s, int max_datagrams = 256);
  // Hands one received datagram over; `full_size` is the length the socket reported, which may
  // exceed `size` (the bytes in data) for a datagram longer than the receive buffer.
  void OnReceived(const char* data, size_t size, long full_size, double now_s);
  // Publishes the three tracking messages and (when due) the heartbeat.
  void Publish(double now_s, const PeriodicLoop* loop);
  // A clean shutdown (SIGINT, SIGTERM): a last Publish with the lifecycle deactivated and the
  // heartbeat published at once.
  void Shutdown(double now_s, const PeriodicLoop* loop);

  const TrackingReceiver& receiver() const { return receiver_; }
  bool estopped() const { return estop_.engaged(); }

 private:
  void FormatStatus(int32_t flags);

  TrackingReceiver receiver_;
  Publisher<tracking_operator_t> pub_operator_;
  Publisher<tracking_platform_t> pub_platform_;
  Publisher<tracking_bodies_t> pub_bodies_;
  EstopGuard estop_;  // reported only: tracking never moves anything
  HeartbeatPublisher heartbeat_;
  tracking_operator_t operator_msg_{};
  tracking_platform_t platform_msg_{};
  tracking_bodies_t bodies_msg_{};
  std::unique_ptr<char[]> buffer_;
  std::string status_;
  Lifecycle life_;  // the heartbeat state; its reason is status_
  double next_heartbeat_s_ = 0;
  bool shut_down_ = false;
  const std::string kStatusShutdown = "shut down";
};

}  // namespace tp
