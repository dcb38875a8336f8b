#pragma once
// The four simulated wheel modules of the operator platform and the platform they carry, as
// tp-master-sim runs them: the modules decode the wheel CAN protocol (common/can/wheel_protocol),
// steer and drive with first-order lags under rate and acceleration limits, answer every SYNC
// with a STATUS frame and send a HEARTBEAT at 10 Hz; the true platform pose X_WP is integrated
// from the wheel motions (least-squares rigid motion of the four wheel velocity vectors, i.e.
// the slip-minimising motion when the wheels disagree). No process, no clock: the caller steps it.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/can/can_frame.hpp"
#include "common/can/wheel_protocol.hpp"
#include "common/config/config.hpp"
#include "common/platform/platform_geometry.hpp"

namespace tp {

struct PlatformSimConfig {
  WheelGeometry geometry;               // from config/platform.yaml (`wheels`)
  double steer_time_constant_s = 0.03;  // first-order lag of the steering position loop
  double drive_time_constant_s = 0.05;  // first-order lag of the wheel speed loop
  double setpoint_timeout_s = 0.1;      // module watchdog: brake when no setpoint arrives
  double ground_speed_scale = 1.0;      // true ground speed / reported wheel speed (wheel wear, slip)
  double initial_x = 0, initial_y = 0, initial_psi = 0;  // X_WP at start [m, m, rad]
};

// Reads a simulator section: `platform_file` (default "platform.yaml", relative to the file the
// section came from; its `wheels` section gives the geometry) or an inline `wheels` section, and
// steer_time_constant_s, drive_time_constant_s, setpoint_timeout_s, ground_speed_scale,
// initial_pose [x, y, psi]. Range-checked; throws ConfigError. Unknown keys are left to the
// caller's CheckAllKeysUsed (the platform file's `wheels` section is checked here).
PlatformSimConfig LoadPlatformSimConfig(const ConfigNode& node);

class PlatformSim {
 public:
  explicit PlatformSim(const PlatformSimConfig& config);

  // A frame from the controller (CAN_PLATFORM_TX). Frames that do not decode are counted and
  // dropped; frames to a silent module are ignored by it.
  void OnFrame(const CanFrame& f);
  // Advances the module dynamics and the platform by dt [s] (> 0) and appends the frames due
  // (STATUS answering SYNCs received since the last step, HEARTBEATs) to *status_out.
  void Step(double dt, std::vector<CanFrame>* status_out);

  void SetPose(double x, double y, double psi);
  double x() const { return x_; }
  double y() const { return y_; }
  double psi() const { return psi_; }
  double vx() const { return v_W_.x(); }       // velocity of P's centre in W [m/s]
  double vy() const { return v_W_.y(); }
  double psi_dot() const { return v_W_.z(); }  // [rad/s]

  // Fault injection: a silent module neither answers nor heartbeats, and keeps its last motion
  // until its watchdog brakes it. Fault bits are reported in its STATUS frames.
  void SetModuleSilent(int wheel, bool silent);
  void SetModuleFaults(int wheel, uint8_t fault_bits);

  double wheel_angle(int wheel) const { return modules_[wheel].angle; }
  double wheel_speed(int wheel) const { return modules_[wheel].speed; }
  const wheelcan::ProtocolCounters& counters() const { return counters_; }
  double time() const { return t_; }
  const PlatformSimConfig& config() const { return c_; }

 private:
  struct Module {
    double angle = 0, steer_rate = 0, speed = 0;
    double angle_sp = 0, speed_sp = 0;          // applied setpoint (latched at SYNC)
    wheelcan::Setpoint pending;                 // last received setpoint
    bool has_pending = false, enabled = false;
    double last_setpoint_t = -1e9;
    double encoder = 0;                         // counts (wraps to 16 bits on the wire)
    bool silent = false;
    uint8_t faults = 0;
  };
  void StepModule(Module& m, double dt) const;

  PlatformSimConfig c_;
  std::array<Module, kPlatformWheels> modules_;
  double t_ = 0;
  double next_heartbeat_t_ = 0;
  int pending_syncs_ = 0;
  uint8_t sync_counter_ = 0;
  double x_ = 0, y_ = 0, psi_ = 0;
  Eigen::Vector3d v_W_ = Eigen::Vector3d::Zero();
  wheelcan::ProtocolCounters counters_;
};

}  // namespace tp
