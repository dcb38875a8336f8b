#include "master/haptic_arm/ideal_device.hpp"

#include <algorithm>
#include <cmath>


namespace tp {

IdealHapticDevice::IdealHapticDevice(const HapticArmConfig& config)
    : config_(config), q_(HomeConfiguration(config.model)), q_ref_(q_) {
  for (int i = 0; i < 7; ++i) last_.q_ref[i] = q_[i];
}

void IdealHapticDevice::SetOperatorWrench(const Eigen::Vector3d& f_N, const Eigen::Vector3d& tau_N) {
  f_N_ = f_N;
  tau_N_ = tau_N;
}
void IdealHapticDevice::SetGrip(double grip) { grip_ = std::clamp(std::isfinite(grip) ? grip : 0.0, 0.0, 1.0); }
void IdealHapticDevice::SetFault(int32_t fault_bits) { fault_ = fault_bits; }

bool IdealHapticDevice::Write(haptic_command_t& command) {
  if (!ReferencesWithinLimits(config_.model, command.q_ref, command.qd_ref)) {
    ++rejected_;
    return false;
  }
  ++taken_;
  last_ = command;
  holding_ = !command.enable;
  if (holding_) {
    q_ref_ = q_;
  } else {
    for (int i = 0; i < 7; ++i) q_ref_[i] = command.q_ref[i];
  }
  return true;
}

void IdealHapticDevice::Deactivate() {
  holding_ = true;
  q_ref_ = q_;
  last_.enable = false;
  for (double& v : last_.qd_ref) v = 0;
}

bool IdealHapticDevice::Read(double now_s, haptic_sensor_t* out, double* age_s) {
  const double dt = started_ ? std::max(0.0, now_s - last_read_s_) : 0.0;
  started_ = true;
  last_read_s_ = now_s;
  const Vishard7Model& m = config_.model;
  for (int i = 0; i < 7; ++i) {
    const double step = m.qd_max[i] * dt;
    const double q = std::clamp(q_[i] + std::clamp(q_ref_[i] - q_[i], -step, step), m.q_min[i], m.q_max[i]);
    qd_[i] = dt > 0 ? (q - q_[i]) / dt : 0.0;
    q_[i] = q;
  }
  haptic_sensor_t reading{};
  if (injected_) {
    reading = *injected_;
    injected_.reset();
  } else {
    Measure(&reading);
  }
  if (ValidateSensor(reading, m).empty()) {
    ++counters_.accepted;
    good_ = reading;
    good_s_ = now_s;
    have_good_ = true;
  } else {
    ++counters_.rejected;
  }
  if (!have_good_) return false;
  *out = good_;
  *age_s = now_s - good_s_;
  return true;
}

void IdealHapticDevice::Measure(haptic_sensor_t* s) const {
  const Eigen::Matrix3d R_NE = ForwardKinematics(config_.model, q_).linear();
  const SensorConfig& c = config_.sensor;
  const Eigen::Vector3d weight_E = R_NE.transpose() * Eigen::Vector3d(0, 0, -c.gravity_m_s2 * c.handle_mass_kg);
  const Eigen::Vector3d f = R_NE.transpose() * f_N_ + weight_E;
  const Eigen::Vector3d t = R_NE.transpose() * tau_N_ + c.handle_com_E_m.cross(weight_E);
  for (int i = 0; i < 7; ++i) {
    s->q[i] = q_[i];
    s->qd[i] = qd_[i];
  }
  for (int i = 0; i < 3; ++i) {
    s->ft_force[i] = f[i];
    s->ft_torque[i] = t[i];
  }
  s->grip = grip_;
  s->fault = fault_;
}

}  // namespace tp
