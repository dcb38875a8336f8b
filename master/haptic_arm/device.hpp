#pragma once
// The hardware seam of one ViSHaRD7 arm (ros2_control style: configure -> activate -> read/write
// at 1 kHz -> deactivate). The controller only sees haptic_sensor_t in and haptic_command_t out,
// so a simulated and a real arm are interchangeable; `device: {backend: ...}` in
// config/haptic_arm.yaml picks one. The safety around the device (staleness, hold, e-stop, the
// state and heartbeat messages) is written once, in HapticArmNode and HapticArmController.
//
// Implementations (the table kHapticDevices in device.cpp)
//  - "sim" (SimHapticDevice): HAPTIC_<S>_SENSOR in, HAPTIC_<S>_COMMAND out over LCM, answered by
//    tp-master-sim (master/arm_sim) or, in tests, by the test helper around the same ArmSim.
//  - "ideal" (IdealHapticDevice, ideal_device.hpp): in-process, joints follow the references
//    within the model's limits, the operator's wrench and grip set by the caller (tests).
//
// A real driver (the paper's hardware, Sec. 3.1) implements the same class in one new file and
// takes one line in kHapticDevices (its name for `device.backend`); nothing else changes:
//  - Configure(): open the Sensoray S626 PCI boards (encoder counters of joints 1..7, DAC channels
//    to the Copley amplifiers of joints 2..7 in torque mode and the maxon DES 70/10 of the linear
//    axis, digital I/O for amplifier enable, brake and fault lines) and the JR3 force/torque sensor
//    (PCI DSP receiver: read full scales, select the filter, set the sensor's own offsets to zero
//    because tp-haptic-arm tares in software). Throws on a missing board or sensor.
//  - Activate(): latch the encoder counters as absolute positions (homing or index pulse), enable
//    the amplifiers, release the brake of the linear axis only once a position loop is closed.
//  - Read(): encoder counts -> q (q1: 30000 counts per motor revolution; q2..q7: 4096 counts per
//    motor revolution times the harmonic-drive ratio), qd by filtered differences, JR3 wrench in the
//    sensor frame (rotated to the handle frame E if mounted rotated), its saturation bit, the grip
//    trigger from a digital/analog input, amplifier faults into `fault`.
//  - Write(): run the joint position loops (the paper: independent joint controllers or computed
//    torque) on q_ref/qd_ref at >= 1 kHz and write the torque/current set-points to the DACs;
//    enable = false: hold with the brake and zero torque on the rotational joints.
//  - Deactivate(): engage the brake, disable the amplifiers, zero the DACs.
#include <memory>
#include <string>
#include <vector>

#include "common/kinematics/vishard7.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/messages.hpp"
#include "master/haptic_arm/haptic_arm_config.hpp"
#include "tp/haptic_command_t.hpp"
#include "tp/haptic_sensor_t.hpp"

namespace tp {

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  // Set-up (may throw with a message that names the device and the fix).
  virtual void Configure() = 0;
  virtual void Activate() = 0;
  // Real-time: the latest measurement and its age at monotonic time now_s. Returns false if
  // none has arrived yet. Never blocks, never allocates.
  virtual bool Read(double now_s, haptic_sensor_t* out, double* age_s) = 0;
  // Real-time: sends joint references. Never blocks, never allocates (after the first call).
  virtual bool Write(haptic_command_t& command) = 0;
  // Leaves the arm held (enable = false).
  virtual void Deactivate() = 0;
  // Incoming message counters (accepted/rejected/lost) for the heartbeat.
  virtual RxCounters counters() const = 0;
  // The bus channel whose arrivals clock the control loop (`loop.clock: sensor`), or "" for a
  // device that is not read over the bus (the loop then runs on its own timer).
  virtual std::string clock_channel() const { return ""; }
};

// Validates a sensor message against the model: finite values, joint positions within the limits
// (plus a tolerance for overshoot), speeds within 5x the limits, plausible wrench, grip in [0, 1].
// Returns "" or the reason for rejection.
std::string ValidateSensor(const haptic_sensor_t& msg, const Vishard7Model& model);

class SimHapticDevice final : public HapticDevice {
 public:
  SimHapticDevice(Bus& bus, const HapticArmConfig& config);
  void Configure() override {}
  void Activate() override {}
  bool Read(double now_s, haptic_sensor_t* out, double* age_s) override;
  bool Write(haptic_command_t& command) override;
  void Deactivate() override;
  RxCounters counters() const override { return sensor_.counters(); }
  std::string clock_channel() const override { return sensor_.channel(); }

 private:
  Subscriber<haptic_sensor_t> sensor_;
  Publisher<haptic_command_t> command_;
  Sample<haptic_sensor_t> sample_;
  haptic_command_t last_{};
};

// The names `device.backend` may take, in kHapticDevices order ("sim", "ideal").
std::vector<std::string> HapticDeviceBackends();
// The implementation named by config.device_backend. Throws ConfigError for an unknown one.
std::unique_ptr<HapticDevice> MakeHapticDevice(Bus& bus, const HapticArmConfig& config);

}  // namespace tp
