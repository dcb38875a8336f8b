#pragma once
// One ViSHaRD7 arm's admittance controller (Fig. 6): sensor wrench -> admittance (reference pose in
// the room W) -> platform pose -> reference in the arm base N -> inverse function -> joint position
// references. Bus-free and allocation-free: tp-haptic-arm (node.hpp) feeds it the latest messages,
// tests feed it directly.
//
// Sign conventions:
//  - f_operator: the wrench the operator's hand exerts on the handle (from the F/T sensor, offset
//    and handle gravity removed, dead band applied).
//  - REMOTE_<S>_WRENCH carries f_H, the wrench the remote hand exerts on the environment. The
//    environment pushes back with -f_H; that is what the handle renders: f_environment = -f_H.
//    Pushing into a remote wall with F gives f_H = F, f_environment = -F, net force 0: the
//    handle stops and the operator feels F.
//  - The admittance is driven by f_operator + f_environment + wall forces.
//  - Passivity (common/tdpa, operator side, impedance type): before f_environment drives the
//    admittance, each axis of it (force along x, y, z of W; torque about x, y, z of W) is scaled
//    down where its work on the measured handle motion would exceed the energy the remote side put
//    into the channel (REMOTE_<S>_WRENCH energy_in_J). The handle's own energy goes out in
//    HAPTIC_<S>_STATE energy_in_J.
#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "common/kinematics/vishard7.hpp"
#include "master/haptic_arm/admittance.hpp"
#include "master/haptic_arm/haptic_arm_config.hpp"
#include "master/haptic_arm/walls.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/node.hpp"
#include "common/tdpa/tdpa.hpp"
#include "tp/haptic_command_t.hpp"
#include "tp/haptic_sensor_t.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp {

// The latest inputs of one cycle; a null pointer means "never received". Ages in seconds.
struct ControllerInput {
  double now_s = 0;                          // the cycle's monotonic time (for StaleWatch records)
  double dt_s = 0.001;                       // time since the previous cycle
  const haptic_sensor_t* sensor = nullptr;   // validated by the device
  double sensor_age_s = INFINITY;
  const platform_state_t* platform = nullptr;
  double platform_age_s = INFINITY;
  const wrench_t* feedback = nullptr;        // REMOTE_<S>_WRENCH
  double feedback_age_s = INFINITY;
  bool estop = false;                        // TP_ESTOP stopped (latched, or waiting for an enable)
  bool estop_released = false;               // with estop: released, waiting for an enable (HOLD)
  const std::string* estop_reason = nullptr; // with estop: why (nullptr: "e-stop latched")
  bool loop_fault = false;                   // the control loop missed too many deadlines
};

enum class ArmMode : int8_t {
  kStarting,  // no usable sensor data yet
  kTare,      // averaging the force/torque sensor offset (handle must be free)
  kRunning,   // admittance control
  kHolding,   // stale/invalid sensor, device fault, saturation or loop fault: hold
  kEstop,     // e-stop latched or waiting for an enable: hold
};

struct ControllerOutput {
  haptic_command_t command{};   // utime/seq left to the publisher
  haptic_state_t state{};       // utime/seq left to the publisher
  ArmMode mode = ArmMode::kStarting;
  int8_t heartbeat_state = heartbeat_t::STARTING;
  const std::string* status = nullptr;   // never null after Update
};

// Operator wrench from a raw sensor reading: removes the offset and the weight of the handle
// beyond the sensor (mass at handle_com_E_m, gravity along -z_N), then applies the dead band
// (|x| < band -> 0, else shrunk by band, so it is continuous). f, tau in E.
void CompensateSensorWrench(const SensorConfig& sensor, const Eigen::Vector3d& offset_f,
                            const Eigen::Vector3d& offset_tau, const Eigen::Matrix3d& R_NE,
                            const Eigen::Vector3d& raw_f, const Eigen::Vector3d& raw_tau,
                            Eigen::Vector3d* f_E, Eigen::Vector3d* tau_E);
Eigen::Vector3d DeadBand(const Eigen::Vector3d& x, double band);

class HapticArmController {
 public:
  explicit HapticArmController(const HapticArmConfig& config);

  // One control cycle. Never throws, never allocates. Its stages, in order: UpdatePlatform (the
  // base pose), ReadSensor (the operator's wrench), ReadFeedback (the remote wrench),
  // ObservePassivity, SelectMode (with the Tare), Command (RunAdmittance when running, else hold),
  // UpdateLifecycle (the heartbeat state), FillState. RunAdmittance's: LimitEnvironmentWrench,
  // ApplyPassivity, StepAdmittance (walls and the admittance), SolveReference (the inverse
  // function), SolveVelocity, RateLimit.
  void Update(const ControllerInput& in, ControllerOutput* out);
  // A clean shutdown, after the device held: Deactivate (refused while an e-stop, a hold or a fault
  // latches), `out`'s heartbeat state and status from it.
  void Shutdown(ControllerOutput* out);

  ArmMode mode() const { return mode_; }
  const Admittance& admittance() const { return admittance_; }
  const HapticArmConfig& config() const { return config_; }
  // Transitions of the sensor, platform and feedback streams into staleness.
  std::array<const StaleWatch*, 3> watches() const { return {&sensor_watch_, &platform_watch_, &feedback_watch_}; }
  int64_t stale_events() const {
    return sensor_watch_.stale_events() + platform_watch_.stale_events() +
           feedback_watch_.stale_events();
  }
  const tdpa::Ledger& passivity() const { return tdpa_ledger_; }
  const Eigen::Vector3d& ft_offset_force() const { return offset_f_; }
  const Eigen::Vector3d& ft_offset_torque() const { return offset_tau_; }

 private:
  double StepLength(double dt_s) const;
  // The stages of Update, in order.
  struct SensorHealth {
    bool fresh = false, fault = false, saturated = false;
  };
  void UpdatePlatform(const ControllerInput& in, int32_t* flags);
  SensorHealth ReadSensor(const ControllerInput& in, int32_t* flags);
  void ReadFeedback(const ControllerInput& in, int32_t* flags);
  void SelectMode(const ControllerInput& in, const SensorHealth& sensor, int32_t* flags);
  void Tare(const ControllerInput& in);
  void Command(const ControllerInput& in, ArmMode previous, int32_t* flags, ControllerOutput* out);
  void UpdateLifecycle(const ControllerInput& in, const SensorHealth& sensor);
  void RunAdmittance(const ControllerInput& in, int32_t* flags, Vector7d* q_cmd, Vector7d* qd_cmd);
  // The stages of RunAdmittance, in order, and the arm base N they share.
  struct BaseMotion {
    Eigen::Isometry3d X_WN, X_NW;
    Eigen::Matrix3d R_WN, R_NW;
    Eigen::Vector3d p_WP, v_WP_W, w_WP_W;  // the platform's position and (planar) motion in W
    // Velocity in W of the point of the (moving) base frame N that is at p_W.
    Eigen::Vector3d PointVelocity(const Eigen::Vector3d& p_W) const { return v_WP_W + w_WP_W.cross(p_W - p_WP); }
  };
  BaseMotion Base() const;
  void LimitEnvironmentWrench(int32_t* flags);
  void StepAdmittance(const BaseMotion& base, double dt, int32_t* flags);
  IkResult SolveReference(const BaseMotion& base, int32_t* flags, Eigen::Vector3d* p_N, Eigen::Matrix3d* R_N);
  Vector7d SolveVelocity(const BaseMotion& base, const IkResult& ik, const Eigen::Vector3d& p_N, int32_t* flags,
                         Eigen::Vector3d* v_N, Eigen::Vector3d* w_N_E);
  static void RemoveClampedVelocity(const IkResult& ik, const Eigen::Vector3d& p_N, Eigen::Vector3d* v_N,
                                    Eigen::Vector3d* w_N_E);
  Vector7d RateLimit(const Vector7d& q_target, double dt, int32_t* flags) const;
  void ObservePassivity(const ControllerInput& in);
  void ApplyPassivity(int32_t* flags);
  void FillState(const ControllerInput& in, int32_t flags, ControllerOutput* out);

  HapticArmConfig config_;
  Eigen::Isometry3d X_PN_;
  Admittance admittance_;
  ArmMode mode_ = ArmMode::kStarting;

  // Platform (PLATFORM_STATE): last good pose, velocity (zero while stale).
  Eigen::Isometry3d X_WP_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_WP_W_ = Eigen::Vector3d::Zero();
  double psi_dot_ = 0;
  bool platform_fresh_ = false;
  bool reanchor_ = false;

  // Measurement of this cycle.
  bool measured_ = false;
  Vector7d q_meas_ = Vector7d::Zero();
  Eigen::Isometry3d X_NE_meas_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d f_op_E_ = Eigen::Vector3d::Zero(), tau_op_E_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_env_W_ = Eigen::Vector3d::Zero(), tau_env_W_ = Eigen::Vector3d::Zero();

  // Sensor offset and its tare.
  Eigen::Vector3d offset_f_, offset_tau_;
  bool tare_done_ = false;
  double tare_time_s_ = 0;
  int tare_count_ = 0;
  Eigen::Vector3d tare_sum_f_ = Eigen::Vector3d::Zero(), tare_sum_tau_ = Eigen::Vector3d::Zero();

  // Commanded joint references and the reference pose in N of the last cycle (for re-anchoring).
  Vector7d q_cmd_;
  Eigen::Vector3d p_ref_N_ = Eigen::Vector3d::Zero(), v_ref_N_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ref_N_ = Eigen::Matrix3d::Identity();
  double manipulability_ = 0;

  // Passivity of the channel: the remote side's energy, this side's ledger, the handle's motion
  // since the last cycle (W).
  tdpa::PeerEnergy tdpa_peer_;
  tdpa::Ledger tdpa_ledger_;
  tdpa::Axes tdpa_dx_ = tdpa::Axes::Zero();
  bool tdpa_have_pose_ = false;
  Eigen::Vector3d tdpa_p_WE_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d tdpa_R_WE_ = Eigen::Matrix3d::Identity();

  const std::string kStatusRunning{""}, kStatusWaiting, kStatusTare{"taring force sensor"},
      kStatusStale, kStatusFault{"device fault: holding"},
      kStatusSaturated{"force/torque sensor saturated: holding"},
      kStatusLoopFault{"control loop overrun fault: holding"}, kStatusEstop{"e-stop latched"};
  StaleWatch sensor_watch_, platform_watch_, feedback_watch_;
  Lifecycle life_;  // the heartbeat state and status
};

}  // namespace tp
