#pragma once
// tp-platform's logic: one cycle reads the arms' states, the tracked operator and platform poses
// and the wheel modules' CAN status; runs the platform chain (common/platform/platform_cycle);
// writes the wheel setpoints and SYNC on the CAN bus; publishes PLATFORM_STATE, PLATFORM_TARGET
// and TP_HEARTBEAT. Time comes in through Step (monotonic seconds), so tests can drive it.
#include <array>
#include <atomic>
#include <cmath>
#include <string>

#include "common/can/can_bus.hpp"
#include "common/can/wheel_protocol.hpp"
#include "common/platform/odometry.hpp"
#include "common/platform/platform_cycle.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "master/platform/platform_config.hpp"
#include "tp/fault_reset_t.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/platform_target_t.hpp"
#include "tp/tracking_operator_t.hpp"
#include "tp/tracking_platform_t.hpp"

namespace tp {

// Message validators (empty string: accept). Exposed for tests.
std::string ValidateHapticState(const haptic_state_t& m, int8_t side);
std::string ValidateTrackingOperator(const tracking_operator_t& m);
std::string ValidateTrackingPlatform(const tracking_platform_t& m);

class PlatformNode {
 public:
  static constexpr const char* kProcessName = "tp-platform";
  static constexpr int kMaxFramesPerCycle = 64;

  // `bus` carries the LCM channels, `can` the wheel modules (LcmCanBus or SocketCanBus).
  PlatformNode(Bus& bus, CanBus& can, const PlatformNodeConfig& config, EstopConfig estop = {});
  // One control cycle at monotonic time now_s [s], dt_s [s] since the previous cycle. Never throws
  // and does not allocate once running.
  void Step(double now_s, double dt_s, const LoopStats& stats);
  // Commands every module to brake and hold (enable off, speed 0) and sends a SYNC.
  void SendStop();
  // A clean shutdown (SIGINT, SIGTERM): SendStop, then Deactivate, and the state and heartbeat
  // published at once, so the last heartbeat says so. Call Step no more.
  void Shutdown(double now_s, const LoopStats& stats = {});
  const Lifecycle& lifecycle() const { return life_; }

  const platform_state_t& state() const { return state_; }
  const platform_target_t& target() const { return target_; }
  int8_t heartbeat_state() const { return life_.heartbeat_state(); }
  const std::string& status() const { return life_.reason(); }
  const wheelcan::ProtocolCounters& can_counters() const { return can_counters_; }
  bool wheel_stop_latched() const { return wheel_latched_; }
  bool mounting_from_arms() const { return mounting_from_arms_; }
  const ArmMounting& mounting() const { return mounting_; }
  RxCounters rx_counters() const;

 private:
  // Age in controller time of the latest message of a stream: the cycle that first saw its
  // accepted-count change.
  struct InputAge {
    int64_t seen = -1;
    double since_s = -1e300;
    double Update(double now_s, int64_t accepted) {
      if (accepted <= 0) return INFINITY;
      if (accepted != seen) {
        seen = accepted;
        since_s = now_s;
      }
      return now_s - since_s;
    }
  };
  struct WheelFeedback {
    wheelcan::Status status;
    double last_status_s = -1e300;
    bool reported = false;
    uint8_t module_state = 0;
    double last_heartbeat_s = -1e300;
  };

  // What the wheel modules report this cycle, and the state of the CAN bus.
  struct WheelHealth {
    WheelArray angle{}, speed{}, weight{};  // measured; weight 0 for a stale module
    bool all_fresh = true, any_fatal = false;
    bool bus_down = false;                 // the CAN transport itself failed
    const std::string* bus_fault = nullptr;
    bool fault_now = false;                // stale, faulted or unreachable modules (once ready)
  };

  // The stages of Step, in order.
  void ReadCan(double now_s);
  WheelHealth CheckWheels(double now_s);  // freshness, faults; sets the latched stop
  void UpdateWheelLatch(double now_s, WheelHealth* h);  // the bus, fault resets, recovery
  bool EstimatePose(const WheelHealth& h, double now_s, double dt);  // true: tracking fused
  bool ReadHandles(double now_s, CycleInput* in);  // true: both handles fresh
  void ReadOperator(double now_s, CycleInput* in);  // shoulders, heading, the feed-forward
  void UpdateTorsoYawRate(double sample_s, bool valid, double yaw);
  void SendSetpoints(const WheelCommand& cmd, bool enable);
  void FillState(const CycleOutput& out, const WheelHealth& h, bool fused, int32_t flags);
  void FillTarget(const CycleOutput& out);
  void UpdateHeartbeatState(const WheelHealth& h, bool estop, bool handles_fresh, bool arm_holding,
                            const LoopStats& stats);
  void Publish(double now_s, const LoopStats& stats);

  PlatformNodeConfig c_;
  CanBus* can_;
  Subscriber<haptic_state_t> left_, right_;
  Subscriber<tracking_operator_t> operator_;
  Subscriber<tracking_platform_t> tracking_;
  EstopGuard estop_;
  Subscriber<fault_reset_t> reset_watch_;  // TP_FAULT_RESET: clears the wheel latch
  std::atomic<bool> reset_requested_{false};
  bool wheel_fault_blocks_release_ = false;  // a reported fault or a latch that needs a fault reset
  Publisher<platform_state_t> state_pub_;
  Publisher<platform_target_t> target_pub_;
  HeartbeatPublisher heartbeat_;

  PlatformCycle cycle_;
  PoseEstimator estimator_;
  ArmMounting mounting_;
  bool mounting_from_arms_ = false;
  double r_opt_ = CycleInput{}.r_opt;  // the arms' radius of best manipulability, as last reported

  InputAge left_age_, right_age_, operator_age_, tracking_age_;
  StaleWatch left_watch_, right_watch_, tracking_watch_;
  std::array<StaleWatch, kPlatformWheels> wheel_watch_;
  std::array<WheelFeedback, kPlatformWheels> wheels_;
  std::array<CanFrame, kMaxFramesPerCycle> rx_frames_;
  wheelcan::ProtocolCounters can_counters_;
  bool wheels_ready_ = false;    // every module has reported at least once
  bool handles_ready_ = false;   // both handles have been fresh at least once
  bool wheel_latched_ = false;   // a module went silent or faulted: stopped until reset
  int32_t latched_flags_ = 0;
  double healthy_since_s_ = -1;  // every module fresh and unfaulted since (-1: not now)
  uint8_t counter_ = 0;
  Sample<haptic_state_t> left_sample_{}, right_sample_{};
  Sample<tracking_operator_t> operator_sample_{};
  // The operator's torso yaw rate, differentiated from successive tracked headings and low-passed
  // (TRACKING_OPERATOR carries the torso velocity but not its yaw rate).
  double torso_yaw_prev_ = 0, torso_sample_prev_s_ = -1, torso_yaw_rate_ = 0;
  Sample<tracking_platform_t> tracking_sample_{};

  platform_state_t state_{};
  platform_target_t target_{};
  Lifecycle life_;  // the heartbeat state and status
  const std::string* latched_status_;  // why the wheel stop is latched
  const std::string* logged_bus_fault_ = nullptr;  // the CAN bus fault last logged
  std::array<std::string, kPlatformWheels> wheel_silent_status_, wheel_fault_status_;
};

}  // namespace tp
