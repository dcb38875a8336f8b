#include "master/haptic_arm/device.hpp"

#include <cmath>

#include "common/runtime/node.hpp"
#include "master/haptic_arm/ideal_device.hpp"

namespace tp {

std::string ValidateSensor(const haptic_sensor_t& s, const Vishard7Model& m) {
  if (!AllFinite(s.q) || !AllFinite(s.qd) || !AllFinite(s.ft_force) || !AllFinite(s.ft_torque) ||
      !std::isfinite(s.grip)) {
    return "non-finite value";
  }
  for (int i = 0; i < 7; ++i) {
    const double tol = 0.05 * (m.q_max[i] - m.q_min[i]);
    if (s.q[i] < m.q_min[i] - tol || s.q[i] > m.q_max[i] + tol) {
      return "q" + std::to_string(i + 1) + " = " + std::to_string(s.q[i]) + " rad outside the limits";
    }
    if (std::abs(s.qd[i]) > 5 * m.qd_max[i]) {
      return "qd" + std::to_string(i + 1) + " = " + std::to_string(s.qd[i]) + " rad/s implausible";
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(s.ft_force[i]) > 1e4 || std::abs(s.ft_torque[i]) > 1e3) return "implausible wrench";
  }
  if (s.grip < -0.01 || s.grip > 1.01) return "grip outside [0, 1]";
  return "";
}

SimHapticDevice::SimHapticDevice(Bus& bus, const HapticArmConfig& config)
    : sensor_(bus, channels::HapticSensor(config.SideUpper()),
              [model = config.model](const haptic_sensor_t& msg) { return ValidateSensor(msg, model); }),
      command_(bus, channels::HapticCommand(config.SideUpper())) {
  const Vector7d home = HomeConfiguration(config.model);
  for (int i = 0; i < 7; ++i) last_.q_ref[i] = home[i];
}

bool SimHapticDevice::Read(double now_s, haptic_sensor_t* out, double* age_s) {
  if (!sensor_.Get(&sample_)) return false;
  *out = sample_.msg;
  *age_s = sample_.Age(now_s);
  return true;
}

bool SimHapticDevice::Write(haptic_command_t& command) {
  last_ = command;
  return command_.Publish(command);
}

void SimHapticDevice::Deactivate() {
  last_.enable = false;
  for (double& v : last_.qd_ref) v = 0;
  command_.Publish(last_);
}

namespace {

// Every implementation `device.backend` can name. A new driver: one line here.
struct HapticDeviceEntry {
  const char* backend;
  std::unique_ptr<HapticDevice> (*make)(Bus& bus, const HapticArmConfig& config);
};
constexpr HapticDeviceEntry kHapticDevices[] = {
    {"sim", [](Bus& bus, const HapticArmConfig& c) -> std::unique_ptr<HapticDevice> {
       return std::make_unique<SimHapticDevice>(bus, c);
     }},
    {"ideal", [](Bus&, const HapticArmConfig& c) -> std::unique_ptr<HapticDevice> {
       return std::make_unique<IdealHapticDevice>(c);
     }},
};

}  // namespace

std::vector<std::string> HapticDeviceBackends() {
  std::vector<std::string> names;
  for (const HapticDeviceEntry& e : kHapticDevices) names.emplace_back(e.backend);
  return names;
}

std::unique_ptr<HapticDevice> MakeHapticDevice(Bus& bus, const HapticArmConfig& config) {
  for (const HapticDeviceEntry& e : kHapticDevices)
    if (config.device_backend == e.backend) return e.make(bus, config);
  std::string allowed;
  for (const std::string& n : HapticDeviceBackends()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw ConfigError("device.backend: value '" + config.device_backend + "' is not one of: " + allowed);
}

}  // namespace tp
