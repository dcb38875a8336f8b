#pragma once
// tp-master-sim's process logic: everything physical on the operator side in one 1 kHz step.
//
//   HAPTIC_<S>_COMMAND -> ArmSim (ViSHaRD7 mechanics)  -> HAPTIC_<S>_SENSOR
//   CAN_PLATFORM_TX    -> PlatformSim (wheel modules)  -> CAN_PLATFORM_RX, true X_WP
//                         (or SocketCAN, `can.backend: socketcan`)
//   OperatorModel: walks the scenario, pushes the handles (spring-damper), grips
//   TrackerSim: torso, head, platform -> DTrack datagrams (UDP, to tp-tracking)
//   MASTER_SIM_TRUTH (ground truth), TP_HEARTBEAT; TP_ESTOP makes the operator stand still.
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/can/can_bus.hpp"
#include "common/can/can_frame.hpp"
#include "common/kinematics/vishard7.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "common/scenario/scenario.hpp"
#include "master/arm_sim/arm_sim.hpp"
#include "master/master_sim/operator_model.hpp"
#include "master/master_sim/tracker_sim.hpp"
#include "master/wheel_sim/platform_sim.hpp"
#include "tp/can_frame_t.hpp"
#include "tp/haptic_command_t.hpp"
#include "tp/haptic_sensor_t.hpp"
#include "tp/master_sim_truth_t.hpp"

namespace tp {

inline constexpr const char* kMasterSimTruthChannel = channels::kMasterSimTruth;

struct MasterSimConfig {
  double rate_hz = 1000.0;            // physics step rate
  uint32_t seed = 1;
  std::string style;                  // walking style preset; empty: the scenario's
  int max_catch_up_steps = 20;        // steps per loop cycle at most when behind real time
  double truth_rate_hz = 100.0;
  double command_timeout_s = 0.05;    // a command stream older than this counts as stale
  // From the haptic arm file (haptic_arm_file, relative to this config): model and mounting X_PN.
  Vishard7Model model[2];
  Eigen::Isometry3d X_PN[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  ArmSimConfig arm_sim;
  PlatformSimConfig platform;
  OperatorConfig operator_model;
  TrackerSimConfig tracker;
  // The wheel modules' end of the CAN bus: lcm (CAN_PLATFORM_TX/RX) or socketcan on can_interface
  // (with tp-platform on the same interface).
  std::string can_backend = "lcm";
  std::string can_interface = "vcan0";
};

// Reads config/master_sim.yaml (and the haptic arm and platform files it names); the walking style
// is `style_override` if not empty, else the file's `style`, else the scenario's. Calls
// CheckAllKeysUsed on `root`. Throws ConfigError naming file and key.
MasterSimConfig LoadMasterSimConfig(const ConfigNode& root, const Scenario& scenario,
                                    const std::string& style_override = "");

class MasterSim {
 public:
  // Receives a DTrack datagram to send; returns false if it could not be sent.
  using DatagramSink = std::function<bool(const char* data, size_t size)>;

  // midnight_offset_s: the tracker's "seconds since midnight" at sim time 0. Opens the CAN bus of
  // config.can_backend; throws std::runtime_error (SocketCanBus) when it cannot.
  MasterSim(Bus& bus, const MasterSimConfig& config, const Scenario& scenario,
            double midnight_offset_s, DatagramSink sink, EstopConfig estop = {});

  // One physics step of dt [s] (normally 1 / rate_hz). Never throws, no allocation after the
  // first steps (buffers are reserved).
  void Step(double dt);
  // Publishes TP_HEARTBEAT when due (loop statistics from `loop` if given).
  void Heartbeat(double now_s, const PeriodicLoop* loop, int64_t behind_steps);
  // A clean shutdown (SIGINT, SIGTERM, the scenario's end): nothing is stepped any more; Deactivate
  // and the heartbeat published at once.
  void Shutdown(double now_s, const PeriodicLoop* loop);

  double time() const { return t_; }
  bool finished() const { return op_.phase() == OperatorModel::Phase::kDone; }
  const OperatorModel& operator_model() const { return op_; }
  const ArmSim& arm(int side) const { return *arms_[side]; }
  const PlatformSim& platform() const { return platform_; }
  const TrackerSim& tracker() const { return tracker_; }
  const HandleState& handle(int side) const { return handle_[side]; }
  Eigen::Isometry3d X_WP() const;
  const MasterSimConfig& config() const { return config_; }
  bool estopped() const { return estop_.stopped(); }
  RxCounters rx_counters() const;

 private:
  // The stages of Step(), in order.
  void ReadInputs(double now);  // arm commands, CAN frames to the wheel modules
  void Move(double dt);         // operator, arms, platform, handle states
  void PublishOutputs();        // sensors, CAN status, tracker datagrams, truth
  void UpdateHandles(double dt);
  void FillTruth(master_sim_truth_t* m) const;

  MasterSimConfig config_;
  Scenario scenario_;
  OperatorModel op_;
  std::unique_ptr<ArmSim> arms_[2];
  PlatformSim platform_;
  TrackerSim tracker_;
  DatagramSink sink_;

  Subscriber<haptic_command_t> cmd_sub_left_, cmd_sub_right_;
  Publisher<haptic_sensor_t> sensor_pub_left_, sensor_pub_right_;
  Publisher<master_sim_truth_t> truth_pub_;
  EstopGuard estop_;
  HeartbeatPublisher heartbeat_;
  StaleWatch cmd_watch_[2];
  std::unique_ptr<CanBus> can_;
  static constexpr int kCanBatch = 64;
  std::array<CanFrame, kCanBatch> can_in_;

  double t_ = 0;
  double next_truth_t_ = 0;
  double next_heartbeat_s_ = 0;
  int64_t last_cmd_seq_[2] = {-1, -1};
  double last_cmd_receive_[2] = {-1e300, -1e300};
  int64_t tracker_send_errors_ = 0;
  int64_t behind_steps_ = 0;
  HandleState handle_[2];
  Eigen::Vector3d r_NE_[2];            // handle radius bookkeeping (p_NE_N)
  std::vector<CanFrame> can_out_;
  haptic_sensor_t sensor_msg_{};
  master_sim_truth_t truth_msg_{};
  std::vector<char> datagram_;
  std::string status_;
  Lifecycle life_;  // the heartbeat state; its reason is status_
};

}  // namespace tp
