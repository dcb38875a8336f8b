#pragma once
// tp-haptic-arm as a library: wires the controller to the bus (device, PLATFORM_STATE,
// REMOTE_<S>_WRENCH, TP_ESTOP) and publishes HAPTIC_<S>_STATE every cycle and TP_HEARTBEAT.
#include <atomic>
#include <memory>
#include <string>

#include "common/runtime/bus.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "master/haptic_arm/controller.hpp"
#include "master/haptic_arm/device.hpp"

namespace tp {

std::string ValidatePlatformState(const platform_state_t& msg);
std::string ValidateWrench(const wrench_t& msg);

class HapticArmNode {
 public:
  // Subscribes and configures/activates the device. Throws on set-up errors.
  HapticArmNode(Bus& bus, const HapticArmConfig& config, std::unique_ptr<HapticDevice> device,
                EstopConfig estop = {});
  ~HapticArmNode();

  // One control cycle at monotonic time now_s: read, update, write, publish. `loop` (may be null)
  // supplies statistics for the heartbeat. Returns true (the loop keeps running). No allocation.
  bool Cycle(double now_s, double dt_s, const PeriodicLoop* loop);

  // Commands a hold (enable = false) and deactivates the device.
  void Shutdown();
  // A clean shutdown (SIGINT, SIGTERM): Shutdown(), then the controller's Deactivate and the
  // heartbeat published at once.
  void Shutdown(double now_s, const LoopStats& stats);

  const HapticArmController& controller() const { return controller_; }
  const ControllerOutput& last_output() const { return out_; }
  std::string ProcessName() const { return "tp-haptic-arm-" + config_.side; }

 private:
  HapticArmConfig config_;
  std::unique_ptr<HapticDevice> device_;
  HapticArmController controller_;
  Subscriber<platform_state_t> platform_;
  Subscriber<wrench_t> feedback_;
  EstopGuard estop_;
  Publisher<haptic_state_t> state_pub_;
  HeartbeatPublisher heartbeat_;
  double next_heartbeat_s_ = 0;
  bool loop_fault_ = false;
  std::atomic<bool> device_fault_{false};  // read by the e-stop latch on the bus thread
  bool shut_down_ = false;

  haptic_sensor_t sensor_{};
  Sample<platform_state_t> platform_sample_;
  Sample<wrench_t> feedback_sample_;
  ControllerOutput out_;
};

}  // namespace tp
