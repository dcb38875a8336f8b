#include "master/arm_sim/arm_sim.hpp"

#include <algorithm>
#include <cmath>

#include "common/config/eigen_config.hpp"

namespace tp {

ArmSimConfig LoadArmSimConfig(const ConfigNode& n) {
  ArmSimConfig c;
  c.joint_bandwidth_hz = n.Get("joint_bandwidth_hz", c.joint_bandwidth_hz, {1.0, 200.0});
  c.joint_damping_ratio = n.Get("joint_damping_ratio", c.joint_damping_ratio, {0.1, 5.0});
  c.command_timeout_s = n.Get("command_timeout_s", c.command_timeout_s, {0.002, 5.0});
  c.encoder_counts_per_rev = GetVector<7>(n, "encoder_counts_per_rev", c.encoder_counts_per_rev, {1.0, 1e7});
  c.gear_ratio = GetVector<7>(n, "gear_ratio", c.gear_ratio, {1.0, 1000.0});
  c.velocity_filter_hz = n.Get("velocity_filter_hz", c.velocity_filter_hz, {1.0, 5000.0});
  c.ft_noise_force_N = n.Get("ft_noise_force_N", c.ft_noise_force_N, {0.0, 50.0});
  c.ft_noise_torque_Nm = n.Get("ft_noise_torque_Nm", c.ft_noise_torque_Nm, {0.0, 5.0});
  c.ft_offset_force_N = GetVector<3>(n, "ft_offset_force_N", c.ft_offset_force_N, {-500.0, 500.0});
  c.ft_offset_torque_Nm = GetVector<3>(n, "ft_offset_torque_Nm", c.ft_offset_torque_Nm, {-50.0, 50.0});
  c.ft_range_force_N = GetVector<3>(n, "ft_range_force_N", c.ft_range_force_N, {1.0, 1e4});
  c.ft_range_torque_Nm = GetVector<3>(n, "ft_range_torque_Nm", c.ft_range_torque_Nm, {0.1, 1e3});
  c.handle_mass_kg = n.Get("handle_mass_kg", c.handle_mass_kg, {0.0, 10.0});
  c.handle_com_E_m = GetVector<3>(n, "handle_com_E_m", c.handle_com_E_m, {-0.3, 0.3});
  c.gravity_m_s2 = n.Get("gravity_m_s2", c.gravity_m_s2, {0.0, 20.0});
  if (n.Has("initial_q_rad")) {
    c.initial_q = GetVector<7>(n, "initial_q_rad", Vector7d::Zero(), {-1e3, 1e3});
  }
  // 2147483647 counts must cover the joint range: checked against the model in ArmSim.
  return c;
}

ArmSim::ArmSim(const ArmSimConfig& config, const Vishard7Model& model, uint32_t seed)
    : config_(config), model_(model), rng_(seed) {
  q_ = config.initial_q ? *config.initial_q : HomeConfiguration(model);
  if (!q_.allFinite() || (q_.array() < model.q_min.array()).any() ||
      (q_.array() > model.q_max.array()).any()) {
    throw ConfigError("arm sim: initial_q_rad lies outside the joint limits of the model");
  }
  for (int i = 0; i < 7; ++i) {
    const double per_rad = config.encoder_counts_per_rev[i] * config.gear_ratio[i] / (2 * M_PI);
    const double extreme = std::max(std::abs(model.q_min[i]), std::abs(model.q_max[i])) * per_rad;
    if (extreme > 2e9) {
      throw ConfigError("arm sim: encoder of joint " + std::to_string(i + 1) +
                        " overflows int32 over the joint range; lower counts or gear ratio");
    }
  }
  qd_.setZero();
  q_ref_ = q_;
  qd_ref_.setZero();
  q_decoded_ = q_;
  for (int i = 0; i < 7; ++i) {
    const double per_rad = config_.encoder_counts_per_rev[i] * config_.gear_ratio[i] / (2 * M_PI);
    counts_[i] = static_cast<int32_t>(std::lround(q_[i] * per_rad));
    q_decoded_[i] = counts_[i] / per_rad;
  }
  Step(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
}

bool ArmSim::ApplyCommand(const haptic_command_t& cmd) {
  if (!ReferencesWithinLimits(model_, cmd.q_ref, cmd.qd_ref)) {
    ++rejected_;
    return false;
  }
  since_command_s_ = 0;
  if (!cmd.enable) {
    if (!holding_) Hold();
    return true;
  }
  holding_ = false;
  for (int i = 0; i < 7; ++i) {
    q_ref_[i] = cmd.q_ref[i];
    qd_ref_[i] = cmd.qd_ref[i];
  }
  return true;
}

void ArmSim::Hold() {
  holding_ = true;
  q_ref_ = q_;
  qd_ref_.setZero();
}

void ArmSim::SetGrip(double grip) { grip_ = std::clamp(std::isfinite(grip) ? grip : 0.0, 0.0, 1.0); }
void ArmSim::SetFault(int32_t fault_bits) { fault_ = fault_bits; }

Eigen::Vector3d ArmSim::p_NE_N() const { return ForwardKinematics(model_, q_).translation(); }
Eigen::Matrix3d ArmSim::R_NE() const { return ForwardKinematics(model_, q_).linear(); }

void ArmSim::Step(double dt, const Eigen::Vector3d& f_hand_N, const Eigen::Vector3d& tau_hand_N) {
  if (dt > 0) {
    since_command_s_ += dt;
    if (since_command_s_ > config_.command_timeout_s && !holding_) Hold();
    MoveJoints(dt);
    ReadEncoders(dt);
  }
  MeasureWrench(f_hand_N, tau_hand_N);
}

void ArmSim::MoveJoints(double dt) {
  const int n = std::max(1, static_cast<int>(std::ceil(dt / 0.0005)));
  const double h = dt / n;
  const double w = 2 * M_PI * config_.joint_bandwidth_hz;
  const double kp = w * w, kd = 2 * config_.joint_damping_ratio * w;
  for (int s = 0; s < n; ++s) {
    for (int i = 0; i < 7; ++i) {
      const double qdd = std::clamp(kp * (q_ref_[i] - q_[i]) + kd * (qd_ref_[i] - qd_[i]),
                                    -model_.qdd_max[i], model_.qdd_max[i]);
      qd_[i] = std::clamp(qd_[i] + qdd * h, -model_.qd_max[i], model_.qd_max[i]);
      q_[i] += qd_[i] * h;
      if (q_[i] < model_.q_min[i] || q_[i] > model_.q_max[i]) {  // mechanical stop
        q_[i] = std::clamp(q_[i], model_.q_min[i], model_.q_max[i]);
        qd_[i] = 0;
      }
    }
  }
}

void ArmSim::ReadEncoders(double dt) {
  const double alpha = -std::expm1(-2 * M_PI * config_.velocity_filter_hz * dt);
  for (int i = 0; i < 7; ++i) {
    const double per_rad = config_.encoder_counts_per_rev[i] * config_.gear_ratio[i] / (2 * M_PI);
    counts_[i] = static_cast<int32_t>(std::lround(q_[i] * per_rad));
    const double decoded = counts_[i] / per_rad;
    qd_filtered_[i] += alpha * ((decoded - q_decoded_[i]) / dt - qd_filtered_[i]);
    q_decoded_[i] = decoded;
  }
}

void ArmSim::MeasureWrench(const Eigen::Vector3d& f_hand_N, const Eigen::Vector3d& tau_hand_N) {
  // Force/torque sensor in E: hand wrench + handle weight + offset + noise, saturated.
  const Eigen::Matrix3d R = R_NE();
  const Eigen::Vector3d weight_E =
      R.transpose() * Eigen::Vector3d(0, 0, -config_.gravity_m_s2 * config_.handle_mass_kg);
  Eigen::Vector3d f = R.transpose() * f_hand_N + weight_E + config_.ft_offset_force_N;
  Eigen::Vector3d t = R.transpose() * tau_hand_N + config_.handle_com_E_m.cross(weight_E) +
                      config_.ft_offset_torque_Nm;
  for (int i = 0; i < 3; ++i) {
    f[i] += config_.ft_noise_force_N * normal_(rng_);
    t[i] += config_.ft_noise_torque_Nm * normal_(rng_);
  }
  ft_saturated_ = false;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(f[i]) > config_.ft_range_force_N[i]) {
      f[i] = std::copysign(config_.ft_range_force_N[i], f[i]);
      ft_saturated_ = true;
    }
    if (std::abs(t[i]) > config_.ft_range_torque_Nm[i]) {
      t[i] = std::copysign(config_.ft_range_torque_Nm[i], t[i]);
      ft_saturated_ = true;
    }
  }
  ft_force_ = f;
  ft_torque_ = t;
}

void ArmSim::FillSensor(haptic_sensor_t* m) const {
  for (int i = 0; i < 7; ++i) {
    m->encoder[i] = counts_[i];
    m->q[i] = q_decoded_[i];
    m->qd[i] = qd_filtered_[i];
  }
  for (int i = 0; i < 3; ++i) {
    m->ft_force[i] = ft_force_[i];
    m->ft_torque[i] = ft_torque_[i];
  }
  m->grip = grip_;
  m->ft_saturated = ft_saturated_;
  m->fault = fault_;
}

}  // namespace tp
