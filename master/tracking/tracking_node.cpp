#include "master/tracking/tracking_node.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

namespace tp {
namespace {
constexpr size_t kReceiveBuffer = 65536;  // larger than any UDP datagram
constexpr double kHeartbeatRateHz = 10.0;
}  // namespace

TrackingNode::TrackingNode(Bus& bus, const TrackingConfig& config, double start_s, EstopConfig estop)
    : receiver_(config, start_s),
      pub_operator_(bus, channels::kTrackingOperator),
      pub_platform_(bus, channels::kTrackingPlatform),
      pub_bodies_(bus, channels::kTrackingBodies),
      estop_(bus, "tp-tracking", std::move(estop)),
      heartbeat_(bus, "tp-tracking", kHeartbeatRateHz),
      buffer_(new char[kReceiveBuffer]) {
  status_.reserve(512);
  life_.Configure(status_);
  receiver_.FillBodies(start_s, &bodies_msg_);  // sizes the body list once
}

int TrackingNode::Drain(UdpSocket& socket, double now_s, int max_datagrams) {
  int n = 0;
  while (n < max_datagrams) {
    const long size = socket.Receive(buffer_.get(), kReceiveBuffer);
    if (size == UdpSocket::kNothing) break;
    if (size == UdpSocket::kError) {
      receiver_.CountSocketError();
      break;
    }
    OnReceived(buffer_.get(), std::min<size_t>(static_cast<size_t>(size), kReceiveBuffer), size, now_s);
    ++n;
  }
  return n;
}

void TrackingNode::OnReceived(const char* data, size_t size, long full_size, double now_s) {
  if (full_size > static_cast<long>(size)) {
    receiver_.CountOversized();
    return;
  }
  receiver_.OnDatagram(data, size, now_s);
}

void TrackingNode::FormatStatus(int32_t flags) {
  char buf[512];
  char* out = buf;
  auto put = [&]<class... A>(fmt::format_string<A...> format, A&&... args) {
    const size_t room = static_cast<size_t>(buf + sizeof(buf) - out);
    if (room > 1) out = fmt::format_to_n(out, room - 1, format, std::forward<A>(args)...).out;
  };
  if (estop_.engaged()) put("e-stop (measuring on); ");
  if (flags & kTrackingFlagNoDatagrams) put("no datagrams; ");
  if (flags & kTrackingFlagTorsoStale) put("torso stale; ");
  if (flags & kTrackingFlagHeadStale) put("head stale; ");
  if (flags & kTrackingFlagPlatformStale) put("platform stale; ");
  const TrackingCounters& c = receiver_.counters();
  if (c.RejectedTotal() > 0 || c.socket_errors > 0) {
    put("rejected:");
    for (int i = 1; i < dtrack::kNumErrors; ++i) {
      if (c.rejected[i] > 0) put(" {}={}", dtrack::ErrorName(static_cast<dtrack::Error>(i)), c.rejected[i]);
    }
    if (c.reordered > 0) put(" reordered={}", c.reordered);
    if (c.unknown_ids > 0) put(" unknown_id={}", c.unknown_ids);
    if (c.jumps > 0) put(" jump={}", c.jumps);
    if (c.socket_errors > 0) put(" socket_error={}", c.socket_errors);
  }
  status_.assign(buf, static_cast<size_t>(out - buf));
}

void TrackingNode::Publish(double now_s, const PeriodicLoop* loop) {
  estop_.Update(now_s);
  const int32_t flags = receiver_.UpdateStale(now_s);
  receiver_.FillOperator(now_s, &operator_msg_);
  receiver_.FillPlatform(now_s, &platform_msg_);
  receiver_.FillBodies(now_s, &bodies_msg_);
  pub_operator_.Publish(operator_msg_);
  pub_platform_.Publish(platform_msg_);
  pub_bodies_.Publish(bodies_msg_);

  if (now_s < next_heartbeat_s_) return;
  next_heartbeat_s_ = now_s + 1.0 / kHeartbeatRateHz;
  FormatStatus(flags);
  const TrackingCounters& c = receiver_.counters();
  RxCounters rx;
  rx.accepted = c.datagrams;
  rx.rejected = c.RejectedTotal();
  rx.lost = c.lost_frames;
  if (shut_down_) {
    life_.Deactivate(kStatusShutdown);  // refused while an e-stop or a fault latches: that shows
  } else if (estop_.engaged()) {
    life_.Estop(status_);
  } else if (c.socket_errors > 0 && (flags & kTrackingFlagNoDatagrams)) {
    life_.Fault(status_);
  } else {
    RunWithoutMotion(/*ready=*/true, status_, &life_);  // tracking moves nothing
  }
  const LoopStats stats = loop ? loop->Stats() : LoopStats{};
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats, rx, receiver_.stale_events(), flags);
}

void TrackingNode::Shutdown(double now_s, const PeriodicLoop* loop) {
  shut_down_ = true;
  next_heartbeat_s_ = -1e300;  // due now
  Publish(now_s, loop);
}

}  // namespace tp
