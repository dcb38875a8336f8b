#include "tools/estop/station.hpp"

#include <spdlog/spdlog.h>

#include "common/runtime/clock.hpp"

namespace tp::estop {

Station::Station(Bus& bus, StationOptions options)
    : options_(std::move(options)),
      events_(bus, channels::kEstop, 64, {}, Publishers::kMany),
      heartbeats_(bus, channels::kHeartbeat, 256, {}, Publishers::kMany),
      pub_(bus, channels::kEstop),
      heartbeat_(bus, "tp-estop-" + options_.name),
      start_enable_pending_(!options_.enable_when_holding.empty()) {
  life_.Configure(kReleased);
  state_.instance = NowUtime();
  state_.source = options_.name;
  state_.kind = estop_t::STATE;
  state_.engaged = true;
  state_.period_s = options_.period_s;
  state_.reason = "station started";
  if (options_.released_at_start) Release();
}

std::string Station::Engage(const std::string& reason) {
  if (!state_.engaged) spdlog::warn("e-stop station '{}': ENGAGED: {}", options_.name, reason);
  state_.engaged = true;
  state_.reason = reason.substr(0, 256);
  next_publish_s_ = 0;  // at once
  return "ok engaged";
}

std::string Station::Release() {
  state_.engaged = false;
  ++state_.release_count;
  next_publish_s_ = 0;
  spdlog::info("e-stop station '{}': released (release {}); processes hold until an enable",
               options_.name, state_.release_count);
  return "ok released: every process holds until an enable";
}

std::string Station::Enable() {
  if (state_.engaged) return "refused: the station is engaged; release it first";
  ++state_.enable_count;
  next_publish_s_ = 0;
  spdlog::info("e-stop station '{}': enable {}", options_.name, state_.enable_count);
  return "ok enabled: released processes move again from where they are";
}

std::string Station::Status() const {
  return std::string("ok ") + (state_.engaged ? "engaged" : "released") + " releases=" +
         std::to_string(state_.release_count) + " enables=" + std::to_string(state_.enable_count) +
         (state_.engaged ? " reason=" + state_.reason : "");
}

std::string Station::Command(const std::string& line) {
  const std::string verb = line.substr(0, line.find(' '));
  if (verb == "engage") {
    const size_t sp = line.find(' ');
    return Engage(sp == std::string::npos ? "operator request" : line.substr(sp + 1));
  }
  if (verb == "release") return Release();
  if (verb == "enable") return Enable();
  if (verb == "status") return Status();
  return "refused: unknown command '" + line.substr(0, 32) + "' (engage [reason] | release | enable | status)";
}

void Station::StartEnable() {
  for (const std::string& p : options_.enable_when_holding) {
    const auto it = states_.find(p);
    if (it == states_.end() || it->second != heartbeat_t::HOLD) return;
  }
  start_enable_pending_ = false;
  spdlog::info("e-stop station '{}': every awaited process holds: the stack's start enables", options_.name);
  Enable();
}

void Station::Update(double now_s) {
  event_inbox_.clear();
  events_.Drain(&event_inbox_);
  for (const Sample<estop_t>& s : event_inbox_)
    if (s.msg.kind == estop_t::ENGAGE) Engage("e-stop from " + s.msg.source.substr(0, 64) + ": " + s.msg.reason.substr(0, 128));
  heartbeat_inbox_.clear();
  heartbeats_.Drain(&heartbeat_inbox_);
  if (start_enable_pending_) {
    for (const Sample<heartbeat_t>& s : heartbeat_inbox_) states_[s.msg.process.substr(0, 64)] = s.msg.state;
    if (!state_.engaged) StartEnable();
    if (start_enable_pending_ && now_s >= next_wait_log_s_) {
      if (next_wait_log_s_ > 0) spdlog::info("e-stop station '{}': the start enable waits for every process to hold", options_.name);
      next_wait_log_s_ = now_s + 5.0;
    }
  }
  if (now_s >= next_publish_s_) {
    next_publish_s_ = now_s + options_.period_s;
    pub_.Publish(state_);
  }
  if (state_.engaged) {
    life_.Estop(state_.reason);
  } else {
    RunWithoutMotion(/*ready=*/true, kReleased, &life_);  // a station moves nothing
  }
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), LoopStats{}, events_.counters(), 0, 0);
}

void Station::Shutdown(double now_s) {
  Engage("station stopped");
  heartbeat_.PublishOnNextUpdate();
  Update(now_s);
}

}  // namespace tp::estop
