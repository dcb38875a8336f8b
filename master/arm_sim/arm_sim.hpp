#pragma once
// ViSHaRD7 mechanics for the operator-side simulation (tp-master-sim): what a real arm does with
// HAPTIC_<S>_COMMAND and what its encoders, F/T sensor and grip report in HAPTIC_<S>_SENSOR.
//
// - The real device is position controlled with high-gain joint loops (Sec. 4.1): each joint is a
//   stiff critically damped 2nd-order loop on q_ref (with qd_ref feed-forward), limited by the
//   model's joint speed and acceleration limits and stopped hard at the joint limits. The operator's
//   push does not move the handle directly; it only reaches the motion through the F/T sensor and
//   the admittance in tp-haptic-arm.
// - enable = false, or no command for command_timeout_s (drive watchdog): hold the position at which
//   the hold began.
// - Encoders: counts = round(q * counts_per_rev * gear_ratio / 2 pi): rotational joints 4096 counts
//   per motor revolution times the harmonic-drive ratio, the linear axis 30000 counts per motor
//   revolution on the 10 mm/rev spindle (q1 is the motor angle). q in the message is decoded from
//   the counts; qd is their filtered difference.
// - F/T sensor (frame E): measures the operator's hand wrench, the weight of the handle beyond the
//   sensor, a constant offset and white noise, clamped to its range with the saturation bit.
// Deterministic for a given seed. Step() does not allocate.
#include <cstdint>
#include <optional>
#include <random>

#include <Eigen/Core>

#include "common/config/config.hpp"
#include "common/kinematics/vishard7.hpp"
#include "common/runtime/messages.hpp"
#include "tp/haptic_command_t.hpp"
#include "tp/haptic_sensor_t.hpp"

namespace tp {

struct ArmSimConfig {
  double joint_bandwidth_hz = 25.0;      // natural frequency of every joint position loop
  double joint_damping_ratio = 1.0;
  double command_timeout_s = 0.05;       // no command for longer: hold
  Vector7d encoder_counts_per_rev = (Vector7d() << 30000, 4096, 4096, 4096, 4096, 4096, 4096).finished();
  Vector7d gear_ratio = (Vector7d() << 1, 100, 100, 100, 100, 100, 100).finished();
  double velocity_filter_hz = 200.0;     // low pass on the differenced encoder positions
  double ft_noise_force_N = 0.05;        // white noise per axis (1 sigma)
  double ft_noise_torque_Nm = 0.002;
  Eigen::Vector3d ft_offset_force_N{1.2, -0.7, 2.5};
  Eigen::Vector3d ft_offset_torque_Nm{0.03, -0.02, 0.01};
  Eigen::Vector3d ft_range_force_N{400, 400, 800};   // saturation per axis
  Eigen::Vector3d ft_range_torque_Nm{40, 40, 40};
  double handle_mass_kg = 0.3;           // beyond the sensor
  Eigen::Vector3d handle_com_E_m = Eigen::Vector3d::Zero();
  double gravity_m_s2 = 9.81;
  std::optional<Vector7d> initial_q;     // default: HomeConfiguration(model)
};

// Reads an arm-sim section (keys as the member names above, with units:
// joint_bandwidth_hz, joint_damping_ratio, command_timeout_s, encoder_counts_per_rev[7],
// gear_ratio[7], velocity_filter_hz, ft_noise_force_N, ft_noise_torque_Nm, ft_offset_force_N[3],
// ft_offset_torque_Nm[3], ft_range_force_N[3], ft_range_torque_Nm[3], handle_mass_kg,
// handle_com_E_m[3], gravity_m_s2, initial_q_rad[7]). Throws ConfigError.
ArmSimConfig LoadArmSimConfig(const ConfigNode& node);

class ArmSim {
 public:
  ArmSim(const ArmSimConfig& config, const Vishard7Model& model, uint32_t seed);

  // Takes a command if it is finite and within the joint (and 1.01 x speed) limits; otherwise
  // counts it as rejected and keeps the previous one. Returns whether it was taken.
  bool ApplyCommand(const haptic_command_t& cmd);

  // Advances the mechanics by dt [s] (sub-stepped at <= 0.5 ms). f_hand_N [N], tau_hand_N [N m]:
  // the operator's wrench on the handle about E, expressed in N.
  void Step(double dt, const Eigen::Vector3d& f_hand_N, const Eigen::Vector3d& tau_hand_N);

  void SetGrip(double grip);           // clamped to [0, 1]
  void SetFault(int32_t fault_bits);   // reported in haptic_sensor_t.fault (fault injection)

  Eigen::Vector3d p_NE_N() const;
  Eigen::Matrix3d R_NE() const;
  Vector7d q() const { return q_; }
  Vector7d qd() const { return qd_; }
  bool holding() const { return holding_; }
  int64_t rejected_commands() const { return rejected_; }

  // Quantised encoders, decoded q, filtered qd, the F/T reading of the last Step, grip, fault.
  // utime and seq are left to the publisher.
  void FillSensor(haptic_sensor_t* msg) const;

 private:
  void Hold();
  // The stages of Step(), in order.
  void MoveJoints(double dt);    // the joint servos in substeps of at most 0.5 ms, mechanical stops
  void ReadEncoders(double dt);  // encoder counts and the filtered differenced velocity
  void MeasureWrench(const Eigen::Vector3d& f_hand_N, const Eigen::Vector3d& tau_hand_N);  // F/T sensor

  ArmSimConfig config_;
  Vishard7Model model_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Vector7d q_, qd_, q_ref_, qd_ref_;
  bool holding_ = true;
  double since_command_s_ = 0;
  int64_t rejected_ = 0;
  // Sensor state.
  Eigen::Matrix<int32_t, 7, 1> counts_ = Eigen::Matrix<int32_t, 7, 1>::Zero();
  Vector7d q_decoded_, qd_filtered_ = Vector7d::Zero();
  Eigen::Vector3d ft_force_ = Eigen::Vector3d::Zero(), ft_torque_ = Eigen::Vector3d::Zero();
  bool ft_saturated_ = false;
  double grip_ = 0;
  int32_t fault_ = 0;
};

}  // namespace tp
