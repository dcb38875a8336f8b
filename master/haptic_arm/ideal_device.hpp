#pragma once
// IdealHapticDevice (`device: {backend: ideal}`): an in-process arm for tests and for running
// tp-haptic-arm without the arm simulation. It has no dynamics of its own: at each Read() the
// joints have moved toward the last commanded q_ref as far as the model's joint speed limits allow
// in the time since the previous Read() (clamped to the joint limits), and its F/T sensor measures
// exactly the operator's wrench set with SetOperatorWrench() plus the handle's weight of the
// config's sensor section (no offset, no noise, no saturation). Commands are checked like a drive
// would (finite, within the joint limits and 1.01 x the speed limits; others rejected and
// counted); enable = false holds where the joints are. Each reading goes through ValidateSensor,
// so a test can inject a bad one (Inject) and see the node's reaction, exactly as with the sim
// device's messages.
#include <optional>

#include "master/haptic_arm/device.hpp"

namespace tp {

class IdealHapticDevice final : public HapticDevice {
 public:
  explicit IdealHapticDevice(const HapticArmConfig& config);
  void Configure() override {}
  void Activate() override {}
  bool Read(double now_s, haptic_sensor_t* out, double* age_s) override;
  bool Write(haptic_command_t& command) override;
  void Deactivate() override;
  RxCounters counters() const override { return counters_; }

  // The operator's hand on the handle: force [N] and torque [N m] about E, expressed in N (as
  // ArmSim::Step takes them).
  void SetOperatorWrench(const Eigen::Vector3d& f_N, const Eigen::Vector3d& tau_N);
  void SetGrip(double grip);          // clamped to [0, 1]
  void SetFault(int32_t fault_bits);  // reported in haptic_sensor_t.fault
  // The next Read() measures `reading` instead of the arm (validated like every reading).
  void Inject(const haptic_sensor_t& reading) { injected_ = reading; }

  Vector7d q() const { return q_; }
  bool holding() const { return holding_; }
  const haptic_command_t& last_command() const { return last_; }
  int64_t commands_taken() const { return taken_; }
  int64_t rejected_commands() const { return rejected_; }

 private:
  void Measure(haptic_sensor_t* out) const;

  HapticArmConfig config_;
  Vector7d q_, qd_ = Vector7d::Zero(), q_ref_;
  bool holding_ = true;
  haptic_command_t last_{};
  int64_t taken_ = 0, rejected_ = 0;
  Eigen::Vector3d f_N_ = Eigen::Vector3d::Zero(), tau_N_ = Eigen::Vector3d::Zero();
  double grip_ = 0;
  int32_t fault_ = 0;
  std::optional<haptic_sensor_t> injected_;
  double last_read_s_ = 0;
  bool started_ = false;
  haptic_sensor_t good_{};         // the latest reading that passed validation
  double good_s_ = 0;              // when it was taken
  bool have_good_ = false;
  RxCounters counters_;
};

}  // namespace tp
