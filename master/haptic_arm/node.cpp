#include "master/haptic_arm/node.hpp"

#include <cmath>

namespace tp {

std::string ValidatePlatformState(const platform_state_t& m) {
  if (!AllFinite({m.x, m.y, m.psi, m.vx, m.vy, m.psi_dot})) return "non-finite pose or velocity";
  if (std::abs(m.x) > 1e3 || std::abs(m.y) > 1e3) return "position beyond 1 km";
  if (std::abs(m.vx) > 10 || std::abs(m.vy) > 10 || std::abs(m.psi_dot) > 20) {
    return "implausible velocity";
  }
  return "";
}

std::string ValidateWrench(const wrench_t& m) {
  if (!AllFinite(m.force) || !AllFinite(m.torque)) return "non-finite wrench";
  for (int i = 0; i < 3; ++i) {
    if (std::abs(m.force[i]) > 1e4 || std::abs(m.torque[i]) > 1e3) return "implausible wrench";
  }
  return "";
}

HapticArmNode::HapticArmNode(Bus& bus, const HapticArmConfig& config,
                             std::unique_ptr<HapticDevice> device, EstopConfig estop)
    : config_(config),
      device_(std::move(device)),
      controller_(config),
      platform_(bus, channels::kPlatformState, ValidatePlatformState),
      feedback_(bus, channels::RemoteWrench(config.SideUpper()), ValidateWrench),
      estop_(bus, ProcessName(), std::move(estop), [this] { return device_fault_.load(); }),
      state_pub_(bus, channels::HapticState(config.SideUpper())),
      heartbeat_(bus, ProcessName(), config.heartbeat_hz) {
  const auto watches = controller_.watches();
  heartbeat_.Report({watches[0], watches[1], watches[2]});
  device_->Configure();
  device_->Activate();
}

HapticArmNode::~HapticArmNode() { Shutdown(); }

bool HapticArmNode::Cycle(double now_s, double dt_s, const PeriodicLoop* loop) {
  ControllerInput in;
  in.now_s = now_s;
  in.dt_s = dt_s;
  double age = INFINITY;
  if (device_->Read(now_s, &sensor_, &age)) {
    in.sensor = &sensor_;
    in.sensor_age_s = age;
  }
  if (platform_.Get(&platform_sample_)) {
    in.platform = &platform_sample_.msg;
    in.platform_age_s = platform_sample_.Age(now_s);
  }
  if (feedback_.Get(&feedback_sample_)) {
    in.feedback = &feedback_sample_.msg;
    in.feedback_age_s = feedback_sample_.Age(now_s);
  }
  estop_.Update(now_s);
  in.estop = estop_.stopped();
  in.estop_released = !estop_.latched();
  in.estop_reason = &estop_.reason();
  in.loop_fault = loop_fault_;
  controller_.Update(in, &out_);
  device_fault_.store((out_.state.flags & haptic_state_t::FLAG_DEVICE_FAULT) != 0);
  device_->Write(out_.command);
  state_pub_.Publish(out_.state);

  if (now_s >= next_heartbeat_s_) {
    next_heartbeat_s_ = now_s + 1.0 / config_.heartbeat_hz;
    LoopStats stats;
    if (loop) {
      stats = loop->Stats();
      loop_fault_ = loop_fault_ || stats.overrun_fault;
    }
    const RxCounters rx = device_->counters() + platform_.counters() + feedback_.counters();
    heartbeat_.Update(now_s, out_.heartbeat_state, *out_.status, stats, rx,
                      controller_.stale_events(), out_.state.flags);
  }
  return true;
}

void HapticArmNode::Shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  device_->Deactivate();
}

void HapticArmNode::Shutdown(double now_s, const LoopStats& stats) {
  Shutdown();
  controller_.Shutdown(&out_);
  heartbeat_.PublishOnNextUpdate();
  heartbeat_.Update(now_s, out_.heartbeat_state, *out_.status, stats,
                    device_->counters() + platform_.counters() + feedback_.counters(),
                    controller_.stale_events(), out_.state.flags);
}

}  // namespace tp
