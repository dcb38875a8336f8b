#include "common/runtime/node.hpp"

#include <spdlog/spdlog.h>

namespace tp {

HeartbeatPublisher::HeartbeatPublisher(Bus& bus, std::string process, double rate_hz)
    : pub_(bus, channels::kHeartbeat), period_s_(1.0 / rate_hz) {
  msg_.process = std::move(process);
  msg_.status.reserve(256);
}

void HeartbeatPublisher::Update(double now_s, int8_t state, const std::string& status,
                                const LoopStats& s, const RxCounters& rx, int64_t stale_events,
                                int32_t flags) {
  if (now_s < next_s_) return;
  next_s_ = now_s + period_s_;
  msg_.state = state;
  msg_.status = status;
  msg_.period_target_s = s.period_target_s;
  msg_.period_p50_s = s.period_p50_s;
  msg_.period_p99_s = s.period_p99_s;
  msg_.period_p999_s = s.period_p999_s;
  msg_.period_max_s = s.period_max_s;
  msg_.jitter_p99_s = s.jitter_p99_s;
  msg_.compute_p50_s = s.compute_p50_s;
  msg_.compute_max_s = s.compute_max_s;
  msg_.cycles = s.cycles;
  msg_.overruns = s.overruns;
  msg_.consecutive_overruns = s.consecutive_overruns;
  msg_.rx_messages = rx.accepted;
  msg_.rx_rejected = rx.rejected;
  msg_.rx_lost = rx.lost;
  msg_.rx_stale_events = stale_events;
  msg_.flags = flags;
  pub_.Publish(msg_);
}

}  // namespace tp
