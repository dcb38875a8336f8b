#include "common/runtime/node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>

namespace tp {

HeartbeatPublisher::HeartbeatPublisher(Bus& bus, std::string process, double rate_hz)
    : pub_(bus, channels::kHeartbeat), period_s_(1.0 / rate_hz) {
  msg_.process = std::move(process);
  msg_.status.reserve(256);
  msg_.stale_input.reserve(64);
  msg_.stale_max_age_s = msg_.stale_last_input_s = msg_.stale_detected_s = msg_.stale_previous_cycle_s = NAN;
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
  FillStale();
  pub_.Publish(msg_);
}

void HeartbeatPublisher::Report(std::initializer_list<const StaleWatch*> watches) {
  if (watches.size() > watches_.size()) throw std::logic_error("HeartbeatPublisher::Report: too many watches");
  watches_.fill(nullptr);
  std::copy(watches.begin(), watches.end(), watches_.begin());
}

void HeartbeatPublisher::FillStale() {
  const StaleTransition* latest = nullptr;
  for (const StaleWatch* w : watches_) {
    if (w == nullptr || std::isnan(w->last_transition().detected_s)) continue;
    if (latest == nullptr || w->last_transition().detected_s > latest->detected_s) latest = &w->last_transition();
  }
  if (latest == nullptr) return;
  msg_.stale_input = latest->input;  // a short name: fits the string reserved at construction
  msg_.stale_max_age_s = latest->max_age_s;
  msg_.stale_last_input_s = latest->last_input_s;
  msg_.stale_detected_s = latest->detected_s;
  msg_.stale_previous_cycle_s = latest->previous_cycle_s;
}

}  // namespace tp
