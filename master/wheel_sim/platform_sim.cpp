#include "master/wheel_sim/platform_sim.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/Geometry>

#include "common/config/model_config.hpp"
#include "common/geometry/geometry.hpp"
#include "common/platform/wheel_kinematics.hpp"

namespace tp {

PlatformSimConfig LoadPlatformSimConfig(const ConfigNode& node) {
  PlatformSimConfig c;
  if (node.Has("wheels")) {
    if (node.Has("platform_file")) {
      node.Fail("platform_file", "give either platform_file or an inline wheels section, not both");
    }
    c.geometry = LoadWheelGeometry(node.Child("wheels"));
  } else {
    const std::string file = node.Get<std::string>("platform_file", "platform.yaml");
    c.geometry = LoadWheelGeometryFile(ResolveConfigPath(node, file));
  }
  c.steer_time_constant_s =
      node.Get("steer_time_constant_s", c.steer_time_constant_s, Range{1e-3, 1.0});
  c.drive_time_constant_s =
      node.Get("drive_time_constant_s", c.drive_time_constant_s, Range{1e-3, 1.0});
  c.setpoint_timeout_s = node.Get("setpoint_timeout_s", c.setpoint_timeout_s, Range{0.005, 5.0});
  c.ground_speed_scale = node.Get("ground_speed_scale", c.ground_speed_scale, Range{0.5, 1.5});
  const auto pose = node.GetList("initial_pose", {0, 0, 0}, 3, Range{-100, 100});
  c.initial_x = pose[0];
  c.initial_y = pose[1];
  c.initial_psi = pose[2];
  return c;
}

PlatformSim::PlatformSim(const PlatformSimConfig& config) : c_(config) {
  SetPose(c_.initial_x, c_.initial_y, c_.initial_psi);
}

void PlatformSim::SetPose(double x, double y, double psi) {
  x_ = x;
  y_ = y;
  psi_ = WrapAngle(psi);
}

void PlatformSim::SetModuleSilent(int wheel, bool silent) {
  if (wheel >= 0 && wheel < kPlatformWheels) modules_[wheel].silent = silent;
}

void PlatformSim::SetModuleFaults(int wheel, uint8_t fault_bits) {
  if (wheel >= 0 && wheel < kPlatformWheels) modules_[wheel].faults = fault_bits;
}

void PlatformSim::OnFrame(const CanFrame& f) {
  wheelcan::Message m;
  const wheelcan::DecodeResult r = wheelcan::DecodeForModule(f, &m);
  counters_.Count(r);
  if (r != wheelcan::DecodeResult::kOk) return;
  if (m.kind == wheelcan::Kind::kSetpoint) {
    Module& mod = modules_[m.wheel];
    if (mod.silent) return;
    mod.pending = m.setpoint;
    mod.has_pending = true;
    mod.last_setpoint_t = t_;
    return;
  }
  // SYNC: every module applies its latest setpoint now and answers at the next step.
  sync_counter_ = m.sync_counter;
  pending_syncs_ = std::min(pending_syncs_ + 1, 4);
  const WheelGeometry& g = c_.geometry;
  for (Module& mod : modules_) {
    if (mod.silent || !mod.has_pending) continue;
    mod.angle_sp = std::clamp(mod.pending.angle, -g.steer_angle_max, g.steer_angle_max);
    mod.enabled = mod.pending.enable;
    mod.speed_sp = mod.enabled ? std::clamp(mod.pending.speed, -g.speed_max, g.speed_max) : 0.0;
    if (!mod.enabled) mod.angle_sp = mod.angle;  // disabled: hold the angle
  }
}

void PlatformSim::StepModule(Module& m, double dt) const {
  const WheelGeometry& g = c_.geometry;
  const bool timed_out = t_ - m.last_setpoint_t > c_.setpoint_timeout_s;
  const bool fatal = (m.faults & wheelcan::kFaultsFatal) != 0;
  const double speed_sp = (timed_out || fatal) ? 0.0 : m.speed_sp;
  // Steering: first-order lag towards the setpoint, rate-limited, and slowed so that the
  // acceleration limit can stop it at the setpoint without overshoot: braking from n a dt takes
  // a dt^2 n (n + 1) / 2 in steps of dt.
  const double e = m.angle_sp - m.angle;
  const double a_dt = g.steer_accel_max * dt;
  const double n_brake = 0.5 * (std::sqrt(1.0 + 8.0 * std::abs(e) / (a_dt * dt)) - 1.0);
  double rate = std::copysign(
      std::min({std::abs(e) / c_.steer_time_constant_s, a_dt * n_brake, g.steer_rate_max}), e);
  rate = std::clamp(rate, m.steer_rate - g.steer_accel_max * dt, m.steer_rate + g.steer_accel_max * dt);
  m.steer_rate = rate;
  m.angle += rate * dt;
  if (std::abs(m.angle) > g.steer_angle_max) {
    m.angle = std::copysign(g.steer_angle_max, m.angle);
    m.steer_rate = 0;
  }
  // Drive: first-order lag, acceleration- and speed-limited.
  const double accel = std::clamp((speed_sp - m.speed) / c_.drive_time_constant_s, -g.accel_max,
                                  g.accel_max);
  m.speed = std::clamp(m.speed + accel * dt, -g.speed_max, g.speed_max);
  m.encoder += m.speed * dt * g.encoder_counts_per_m;
}

void PlatformSim::Step(double dt, std::vector<CanFrame>* status_out) {
  t_ += dt;
  WheelArray angle{}, speed{};
  for (int i = 0; i < kPlatformWheels; ++i) {
    StepModule(modules_[i], dt);
    angle[i] = modules_[i].angle;
    speed[i] = modules_[i].speed * c_.ground_speed_scale;
  }
  // The platform moves with the rigid motion that best fits the four wheel velocity vectors.
  Eigen::Vector3d v_P;
  PlatformVelocityFromWheels(c_.geometry, angle, speed, {1, 1, 1, 1}, &v_P);
  const double psi_mid = psi_ + 0.5 * v_P.z() * dt;
  v_W_ << Eigen::Rotation2Dd(psi_mid) * v_P.head<2>(), v_P.z();
  x_ += v_W_.x() * dt;
  y_ += v_W_.y() * dt;
  psi_ = WrapAngle(psi_ + v_P.z() * dt);

  if (!status_out) return;
  for (; pending_syncs_ > 0; --pending_syncs_) {
    for (int i = 0; i < kPlatformWheels; ++i) {
      const Module& m = modules_[i];
      if (m.silent) continue;
      wheelcan::Status st;
      st.angle = m.angle;
      st.speed = m.speed;
      st.encoder = static_cast<uint16_t>(static_cast<int64_t>(std::llround(m.encoder)) & 0xFFFF);
      st.faults = m.faults;
      if (t_ - m.last_setpoint_t > c_.setpoint_timeout_s) st.faults |= wheelcan::kFaultSetpointTimeout;
      if (std::abs(m.angle) >= c_.geometry.steer_angle_max) st.faults |= wheelcan::kFaultSteerLimit;
      st.sync_counter = sync_counter_;
      status_out->push_back(wheelcan::EncodeStatus(i, st));
    }
  }
  if (t_ >= next_heartbeat_t_) {
    next_heartbeat_t_ = t_ + 1.0 / wheelcan::kHeartbeatRateHz;
    for (int i = 0; i < kPlatformWheels; ++i) {
      const Module& m = modules_[i];
      if (m.silent) continue;
      const bool fatal = (m.faults & wheelcan::kFaultsFatal) != 0;
      status_out->push_back(wheelcan::EncodeHeartbeat(
          i, fatal ? wheelcan::kStateStopped : wheelcan::kStateOperational));
    }
  }
}

}  // namespace tp
