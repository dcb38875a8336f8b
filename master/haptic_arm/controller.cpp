#include "master/haptic_arm/controller.hpp"

#include <algorithm>
#include <cmath>

#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

using F = haptic_state_t;

void Copy3(const Eigen::Vector3d& v, double* out) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}
Eigen::Vector3d Vec3(const double* a) { return Eigen::Vector3d(a[0], a[1], a[2]); }
Vector7d Vec7(const double* a) {
  Vector7d v;
  for (int i = 0; i < 7; ++i) v[i] = a[i];
  return v;
}

// Scales the horizontal part to <= h and clamps |z| <= v; returns true if it limited.
bool LimitHorizontalVertical(Eigen::Vector3d* x, double h, double v) {
  bool limited = false;
  const double n = x->head<2>().norm();
  if (n > h) {
    x->head<2>() *= h / n;
    limited = true;
  }
  if (std::abs(x->z()) > v) {
    x->z() = std::copysign(v, x->z());
    limited = true;
  }
  return limited;
}

bool LimitAxes(Eigen::Vector3d* x, const Eigen::Vector3d& limit) {
  bool limited = false;
  for (int i = 0; i < 3; ++i) {
    if (std::abs((*x)[i]) > limit[i]) {
      (*x)[i] = std::copysign(limit[i], (*x)[i]);
      limited = true;
    }
  }
  return limited;
}

}  // namespace

Eigen::Vector3d DeadBand(const Eigen::Vector3d& x, double band) {
  const double n = x.norm();
  if (n <= band) return Eigen::Vector3d::Zero();
  return x * ((n - band) / n);
}

void CompensateSensorWrench(const SensorConfig& s, const Eigen::Vector3d& offset_f,
                            const Eigen::Vector3d& offset_tau, const Eigen::Matrix3d& R_NE,
                            const Eigen::Vector3d& raw_f, const Eigen::Vector3d& raw_tau,
                            Eigen::Vector3d* f_E, Eigen::Vector3d* tau_E) {
  // z_N is vertical (N is parallel to the floor), so gravity in E is R_NE^T (0, 0, -g).
  const Eigen::Vector3d weight_E = R_NE.transpose() * Eigen::Vector3d(0, 0, -s.gravity_m_s2 * s.handle_mass_kg);
  *f_E = DeadBand(raw_f - offset_f - weight_E, s.dead_band_N);
  *tau_E = DeadBand(raw_tau - offset_tau - s.handle_com_E_m.cross(weight_E), s.dead_band_Nm);
}

HapticArmController::HapticArmController(const HapticArmConfig& config)
    : config_(config),
      X_PN_(config.mounting.X_PN()),
      admittance_(config.admittance, config.model),
      offset_f_(config.sensor.offset_force_N),
      offset_tau_(config.sensor.offset_torque_Nm),
      q_cmd_(HomeConfiguration(config.model)),
      kStatusWaiting("waiting for HAPTIC_" + config.SideUpper() + "_SENSOR"),
      kStatusStale("HAPTIC_" + config.SideUpper() + "_SENSOR stale: holding"),
      sensor_watch_(config.timeouts.sensor_s, "HAPTIC_SENSOR"),
      platform_watch_(config.timeouts.platform_s, "PLATFORM_STATE"),
      feedback_watch_(config.timeouts.feedback_s, "REMOTE_WRENCH") {
  tare_done_ = !config.sensor.tare_on_start;
  life_.Configure(kStatusWaiting);
}

double HapticArmController::StepLength(double dt_s) const {
  // A longer stall than the sensor timeout is a fault (the data is stale by then): never integrate
  // more than that at once.
  return std::clamp(dt_s, 0.0, std::max(5 * config_.period_s, config_.timeouts.sensor_s));
}

void HapticArmController::UpdatePlatform(const ControllerInput& in, int32_t* flags) {
  const bool fresh = in.platform != nullptr && platform_watch_.Update(in.now_s, in.platform_age_s);
  if (in.platform == nullptr) platform_watch_.Update(in.now_s, INFINITY);
  if (fresh) {
    const platform_state_t& p = *in.platform;
    // Stale -> fresh (or the first pose): the new pose may differ from the one we kept. Keep the
    // handle reference continuous in N rather than in W, so the arm does not jump.
    if (!platform_fresh_) reanchor_ = true;
    X_WP_ = PlanarPose(p.x, p.y, p.psi);
    v_WP_W_ = Eigen::Vector3d(p.vx, p.vy, 0);
    psi_dot_ = p.psi_dot;
  } else {
    // Keep the last pose and assume the platform stands still: the handle then stays still
    // relative to the arm base, the one motion we know to be safe.
    v_WP_W_.setZero();
    psi_dot_ = 0;
    *flags |= F::FLAG_PLATFORM_STALE;
  }
  platform_fresh_ = fresh;
}

void HapticArmController::Update(const ControllerInput& in, ControllerOutput* out) {
  int32_t flags = 0;
  UpdatePlatform(in, &flags);
  const SensorHealth sensor = ReadSensor(in, &flags);
  ReadFeedback(in, &flags);
  ObservePassivity(in);
  const ArmMode previous = mode_;
  SelectMode(in, sensor, &flags);
  Command(in, previous, &flags, out);
  UpdateLifecycle(in, sensor);
  out->mode = mode_;
  out->heartbeat_state = life_.heartbeat_state();
  out->status = &life_.reason();
  FillState(in, flags, out);
}

HapticArmController::SensorHealth HapticArmController::ReadSensor(const ControllerInput& in, int32_t* flags) {
  SensorHealth h;
  h.fresh = in.sensor != nullptr && sensor_watch_.Update(in.now_s, in.sensor_age_s);
  if (in.sensor == nullptr) sensor_watch_.Update(in.now_s, INFINITY);
  if (!h.fresh) *flags |= F::FLAG_SENSOR_STALE;
  h.fault = h.fresh && in.sensor->fault != 0;
  h.saturated = h.fresh && in.sensor->ft_saturated;
  if (h.fault) *flags |= F::FLAG_DEVICE_FAULT;
  if (h.saturated) *flags |= F::FLAG_SENSOR_SATURATED;
  measured_ = h.fresh;
  if (measured_) {
    const Vishard7Model& m = config_.model;
    q_meas_ = Vec7(in.sensor->q);
    X_NE_meas_ = ForwardKinematics(m, q_meas_);
    CompensateSensorWrench(config_.sensor, offset_f_, offset_tau_, X_NE_meas_.linear(),
                           Vec3(in.sensor->ft_force), Vec3(in.sensor->ft_torque), &f_op_E_,
                           &tau_op_E_);
    manipulability_ = Manipulability(m, q_meas_[2]);
  } else {
    f_op_E_.setZero();
    tau_op_E_.setZero();
  }
  return h;
}

void HapticArmController::ReadFeedback(const ControllerInput& in, int32_t* flags) {
  // Remote feedback: dropped when stale or marked invalid.
  const bool fresh = in.feedback != nullptr && feedback_watch_.Update(in.now_s, in.feedback_age_s);
  if (in.feedback == nullptr) feedback_watch_.Update(in.now_s, INFINITY);
  if (fresh && in.feedback->valid) {
    f_env_W_ = -Vec3(in.feedback->force);     // the environment's reaction on the remote hand
    tau_env_W_ = -Vec3(in.feedback->torque);
  } else {
    f_env_W_.setZero();
    tau_env_W_.setZero();
    *flags |= F::FLAG_FEEDBACK_STALE;
  }
}

void HapticArmController::SelectMode(const ControllerInput& in, const SensorHealth& sensor, int32_t* flags) {
  const ArmMode previous = mode_;
  if (in.estop) {
    mode_ = ArmMode::kEstop;
    *flags |= F::FLAG_ESTOP;
  } else if (!sensor.fresh || sensor.fault || sensor.saturated || in.loop_fault) {
    mode_ = previous == ArmMode::kStarting && !sensor.fresh ? ArmMode::kStarting : ArmMode::kHolding;
  } else if (!tare_done_) {
    if (previous != ArmMode::kTare) {
      tare_time_s_ = 0;
      tare_count_ = 0;
      tare_sum_f_.setZero();
      tare_sum_tau_.setZero();
    }
    mode_ = ArmMode::kTare;
    Tare(in);
  } else {
    mode_ = ArmMode::kRunning;
  }
}

void HapticArmController::Tare(const ControllerInput& in) {
  // Average raw - weight; the handle must be free during the tare.
  const Eigen::Vector3d weight_E = X_NE_meas_.linear().transpose() *
      Eigen::Vector3d(0, 0, -config_.sensor.gravity_m_s2 * config_.sensor.handle_mass_kg);
  tare_sum_f_ += Vec3(in.sensor->ft_force) - weight_E;
  tare_sum_tau_ += Vec3(in.sensor->ft_torque) - config_.sensor.handle_com_E_m.cross(weight_E);
  ++tare_count_;
  tare_time_s_ += StepLength(in.dt_s);
  if (tare_time_s_ >= config_.sensor.tare_duration_s) {
    offset_f_ = tare_sum_f_ / tare_count_;
    offset_tau_ = tare_sum_tau_ / tare_count_;
    tare_done_ = true;
  }
}

void HapticArmController::Command(const ControllerInput& in, ArmMode previous, int32_t* flags,
                                  ControllerOutput* out) {
  Vector7d q_cmd = q_cmd_, qd_cmd = Vector7d::Zero();
  if (mode_ == ArmMode::kRunning) {
    const Eigen::Isometry3d X_WN = X_WP_ * X_PN_;
    if (previous != ArmMode::kRunning) {
      // (Re)start from where the handle is: no jump.
      admittance_.Reset(X_WN * X_NE_meas_.translation(), X_WN.linear() * X_NE_meas_.linear());
      q_cmd_ = q_meas_;
      reanchor_ = false;
    } else if (reanchor_) {
      admittance_.SetPose(X_WN * p_ref_N_, X_WN.linear() * R_ref_N_);
      admittance_.SetVelocity(X_WN.linear() * v_ref_N_, admittance_.w_E());
      reanchor_ = false;
    }
    RunAdmittance(in, flags, &q_cmd, &qd_cmd);
    out->command.enable = true;
  } else {
    *flags |= F::FLAG_HOLDING;
    // Hold: the device keeps its position (brakes/position loop); our reference follows the
    // measurement so that a restart continues from there.
    if (measured_) q_cmd_ = q_meas_;
    q_cmd = q_cmd_;
    out->command.enable = false;
  }
  for (int i = 0; i < 7; ++i) {
    out->command.q_ref[i] = q_cmd[i];
    out->command.qd_ref[i] = qd_cmd[i];
  }
}

void HapticArmController::UpdateLifecycle(const ControllerInput& in, const SensorHealth& sensor) {
  const bool fault = sensor.fault || in.loop_fault;
  if (!fault) life_.Reset(kStatusRunning);  // a device fault that cleared (also under an e-stop)
  FollowEstop(in.estop && !in.estop_released, !in.estop, in.estop_reason ? *in.estop_reason : kStatusEstop,
              &life_);
  if (in.estop) return;
  if (fault && mode_ == ArmMode::kHolding) {
    life_.Fault(sensor.fault ? kStatusFault : sensor.saturated ? kStatusSaturated : kStatusLoopFault);
    return;
  }
  switch (mode_) {
    case ArmMode::kStarting: life_.Deactivate(kStatusWaiting); break;
    case ArmMode::kTare: life_.Deactivate(kStatusTare); break;
    case ArmMode::kRunning: life_.Activate(kStatusRunning); break;
    case ArmMode::kHolding: life_.SafeStop(sensor.saturated ? kStatusSaturated : kStatusStale); break;
    case ArmMode::kEstop: break;  // only with in.estop
  }
}

HapticArmController::BaseMotion HapticArmController::Base() const {
  BaseMotion b;
  b.X_WN = X_WP_ * X_PN_;
  b.R_WN = b.X_WN.linear();
  b.R_NW = b.R_WN.transpose();
  b.X_NW = b.X_WN.inverse(Eigen::Isometry);
  b.p_WP = X_WP_.translation();
  b.v_WP_W = v_WP_W_;
  b.w_WP_W = Eigen::Vector3d(0, 0, psi_dot_);
  return b;
}

void HapticArmController::RunAdmittance(const ControllerInput& in, int32_t* flags,
                                        Vector7d* q_cmd_out, Vector7d* qd_cmd_out) {
  const double dt = StepLength(in.dt_s);
  const BaseMotion base = Base();
  LimitEnvironmentWrench(flags);
  ApplyPassivity(flags);
  StepAdmittance(base, dt, flags);
  Eigen::Vector3d p_N;
  Eigen::Matrix3d R_N;
  const IkResult ik = SolveReference(base, flags, &p_N, &R_N);
  Eigen::Vector3d v_N, w_N_E;
  const Vector7d qd = SolveVelocity(base, ik, p_N, flags, &v_N, &w_N_E);
  *q_cmd_out = RateLimit(ik.q, dt, flags);
  *qd_cmd_out = qd.cwiseMax(-config_.model.qd_max).cwiseMin(config_.model.qd_max);
  q_cmd_ = *q_cmd_out;
  p_ref_N_ = p_N;
  R_ref_N_ = R_N;
  v_ref_N_ = v_N;
}

void HapticArmController::LimitEnvironmentWrench(int32_t* flags) {
  // Environment wrench, limited to what the device can render (Table 2 peak values).
  const Vishard7Model& m = config_.model;
  Eigen::Vector3d tau_env_E = admittance_.R_WE().transpose() * tau_env_W_;
  bool force_limited = LimitHorizontalVertical(&f_env_W_, m.force_horizontal_max, m.force_vertical_max);
  force_limited |= LimitAxes(&tau_env_E, Eigen::Vector3d(m.torque_roll_max, m.torque_pitch_yaw_max,
                                                         m.torque_pitch_yaw_max));
  tau_env_W_ = admittance_.R_WE() * tau_env_E;
  if (force_limited) *flags |= F::FLAG_FORCE_LIMIT;
}

void HapticArmController::StepAdmittance(const BaseMotion& base, double dt, int32_t* flags) {
  // Walls from the reference of the last cycle, seen from the base now.
  const Vishard7Model& m = config_.model;
  const Eigen::Vector3d p_N = base.X_NW * admittance_.p_W();
  const Eigen::Matrix3d R_N = base.R_NW * admittance_.R_WE();
  const Eigen::Vector3d v_N = base.R_NW * (admittance_.v_W() - base.PointVelocity(admittance_.p_W()));
  const Eigen::Vector3d w_N_E = admittance_.w_E() - admittance_.R_WE().transpose() * base.w_WP_W;
  const Eigen::Vector3d euler = EulerYzxFromRotation(R_N, q_cmd_[4], q_cmd_[6]);
  const WallWrench wall = ComputeWalls(m, config_.walls, p_N, v_N, euler, w_N_E);
  if (wall.workspace) *flags |= F::FLAG_WORKSPACE_WALL;
  if (wall.joint) *flags |= F::FLAG_JOINT_LIMIT;
  const Eigen::Matrix3d R_WE_meas = base.R_WN * X_NE_meas_.linear();
  const Eigen::Vector3d f_W = R_WE_meas * f_op_E_ + f_env_W_ + base.R_WN * wall.f_N;
  const Eigen::Vector3d tau_E =
      admittance_.R_WE().transpose() * (R_WE_meas * tau_op_E_ + tau_env_W_) + wall.tau_E;
  const uint32_t af = admittance_.Step(dt, f_W, tau_E);
  // One flag for both limiters (the state message has no separate acceleration bit).
  if (af & (kAdmVelocityLimit | kAdmAccelerationLimit)) *flags |= F::FLAG_VELOCITY_LIMIT;
}

IkResult HapticArmController::SolveReference(const BaseMotion& base, int32_t* flags, Eigen::Vector3d* p_N,
                                             Eigen::Matrix3d* R_N) {
  // Reference in N and the inverse function.
  *p_N = base.X_NW * admittance_.p_W();
  *R_N = base.R_NW * admittance_.R_WE();
  const IkResult ik = InverseKinematics(config_.model, *p_N, *R_N, q_cmd_);
  if (ik.flags & kIkClamped) *flags |= F::FLAG_IK_CLAMPED;
  if (ik.flags & kIkSingular) *flags |= F::FLAG_SINGULAR;
  if (ik.flags & kIkJointLimit) *flags |= F::FLAG_JOINT_LIMIT;
  if (ik.flags & kIkWorkspace) *flags |= F::FLAG_WORKSPACE_WALL;
  if (ik.flags & kIkClamped) {
    // Project the reference onto the admissible pose the arm can take.
    *p_N = ik.p_NE_N;
    *R_N = ik.R_NE;
    admittance_.SetPose(base.X_WN * *p_N, base.R_WN * *R_N);
  }
  return ik;
}

Vector7d HapticArmController::SolveVelocity(const BaseMotion& base, const IkResult& ik,
                                            const Eigen::Vector3d& p_N, int32_t* flags,
                                            Eigen::Vector3d* v_N_out, Eigen::Vector3d* w_N_E_out) {
  // Relative velocities, with the components that push further out of a clamped bound removed.
  const Vishard7Model& m = config_.model;
  Eigen::Vector3d v_N = base.R_NW * (admittance_.v_W() - base.PointVelocity(admittance_.p_W()));
  Eigen::Vector3d w_N_E = admittance_.w_E() - admittance_.R_WE().transpose() * base.w_WP_W;
  if (ik.flags & kIkClamped) RemoveClampedVelocity(ik, p_N, &v_N, &w_N_E);

  // Velocity-level inverse function; scale translation and rotation so the joints stay within
  // their speed limits (the SCARA can be slower than the Cartesian limit away from r_opt).
  bool singular = false;
  Vector7d qd = InverseVelocity(m, ik.q, v_N, w_N_E, &singular);
  if (singular) *flags |= F::FLAG_SINGULAR;
  double s_t = 1.0, s_r = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(qd[i]) > m.qd_max[i]) s_t = std::min(s_t, m.qd_max[i] / std::abs(qd[i]));
  }
  for (int i = 4; i < 7; ++i) {
    if (std::abs(qd[i]) > m.qd_max[i]) s_r = std::min(s_r, m.qd_max[i] / std::abs(qd[i]));
  }
  if (s_t < 1.0 || s_r < 1.0) {
    *flags |= F::FLAG_VELOCITY_LIMIT;
    v_N *= s_t;
    w_N_E *= s_r;
    qd.head<4>() *= s_t;
    qd.tail<3>() *= s_r;
  }
  admittance_.SetVelocity(base.R_WN * v_N + base.PointVelocity(admittance_.p_W()),
                          w_N_E + admittance_.R_WE().transpose() * base.w_WP_W);
  *v_N_out = v_N;
  *w_N_E_out = w_N_E;
  return qd;
}

void HapticArmController::RemoveClampedVelocity(const IkResult& ik, const Eigen::Vector3d& p_N,
                                                Eigen::Vector3d* v_N, Eigen::Vector3d* w_N_E) {
  const double phi = std::atan2(p_N.y(), p_N.x());
  const Eigen::Vector3d dirs[3] = {Eigen::Vector3d::UnitZ(),
                                   Eigen::Vector3d(std::cos(phi), std::sin(phi), 0),
                                   Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0)};
  for (int i = 0; i < 3; ++i) {
    const double c = v_N->dot(dirs[i]);
    if (ik.active[i] != 0 && c * ik.active[i] > 0) *v_N -= c * dirs[i];
  }
  Eigen::Vector3d rates = EulerRateMatrix(ik.euler[1], ik.euler[2]) * *w_N_E;
  for (int i = 0; i < 3; ++i) {
    if (ik.active[3 + i] != 0 && rates[i] * ik.active[3 + i] > 0) rates[i] = 0;
  }
  *w_N_E = BodyRateMatrix(ik.euler[1], ik.euler[2]) * rates;
}

Vector7d HapticArmController::RateLimit(const Vector7d& q_target, double dt, int32_t* flags) const {
  // Never a jump: q_ref moves at most margin * qd_max * dt per cycle.
  const Vishard7Model& m = config_.model;
  Vector7d q_cmd = q_target;
  const Vector7d step = config_.rate_limit_margin * m.qd_max * std::max(dt, 1e-6);
  for (int i = 0; i < 7; ++i) {
    const double lo = q_cmd_[i] - step[i], hi = q_cmd_[i] + step[i];
    if (q_cmd[i] < lo || q_cmd[i] > hi) {
      q_cmd[i] = std::clamp(q_cmd[i], lo, hi);
      *flags |= F::FLAG_VELOCITY_LIMIT;
    }
  }
  return q_cmd.cwiseMax(m.q_min).cwiseMin(m.q_max);
}

void HapticArmController::ObservePassivity(const ControllerInput& in) {
  if (in.feedback != nullptr) tdpa_peer_.Receive(in.feedback->seq, in.feedback->energy_in_J);
  tdpa_dx_.setZero();
  if (!measured_) {
    tdpa_have_pose_ = false;  // no motion known: none counted; restart from the next measurement
    return;
  }
  const Eigen::Isometry3d X_WE = X_WP_ * X_PN_ * X_NE_meas_;
  if (tdpa_have_pose_) {
    tdpa_dx_.head<3>() = X_WE.translation() - tdpa_p_WE_;
    const Eigen::AngleAxisd turn(X_WE.linear() * tdpa_R_WE_.transpose());  // rotation in W
    tdpa_dx_.tail<3>() = turn.angle() * turn.axis();
  }
  tdpa_p_WE_ = X_WE.translation();
  tdpa_R_WE_ = X_WE.linear();
  tdpa_have_pose_ = true;
}

void HapticArmController::ApplyPassivity(int32_t* flags) {
  tdpa::Axes f;
  f << f_env_W_, tau_env_W_;
  if (!config_.passivity.enabled) {  // observed only: the ledger shows what the channel generates
    tdpa::Observe(tdpa_dx_, f, &tdpa_ledger_);
    return;
  }
  if (tdpa::ImpedanceStep(tdpa_peer_, tdpa_dx_, &f, &tdpa_ledger_) != 0) {
    *flags |= F::FLAG_PASSIVITY;
  }
  f_env_W_ = f.head<3>();
  tau_env_W_ = f.tail<3>();
}

void HapticArmController::FillState(const ControllerInput& in, int32_t flags, ControllerOutput* out) {
  (void)in;
  const Vishard7Model& m = config_.model;
  haptic_state_t& s = out->state;
  s.side = config_.SideIndex();
  const Eigen::Isometry3d X_WN = X_WP_ * X_PN_;
  const Eigen::Matrix3d R_WN = X_WN.linear();
  for (int i = 0; i < 7; ++i) s.q[i] = q_meas_[i];
  const Eigen::Vector3d p_NE = X_NE_meas_.translation();
  Copy3(p_NE, s.p_NE_N);
  Copy3(EulerYzxFromRotation(X_NE_meas_.linear(), q_meas_[4], q_meas_[6]), s.euler_NE);
  // Measured velocities from the joint rates (zero while no data).
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();
  if (measured_) twist = GeometricJacobian(m, q_meas_) * Vec7(in.sensor->qd);
  Copy3(twist.head<3>(), s.v_NE_N);
  const Eigen::Vector3d p_WE = X_WN * p_NE;
  Copy3(p_WE, s.p_WE_W);
  ToWxyz(Eigen::Quaterniond(R_WN * X_NE_meas_.linear()).normalized(), s.quat_WE);
  const Eigen::Vector3d w_WP(0, 0, psi_dot_);
  Copy3(R_WN * twist.head<3>() + v_WP_W_ + w_WP.cross(p_WE - X_WP_.translation()), s.v_WE_W);
  Copy3(R_WN * twist.tail<3>() + w_WP, s.w_WE_W);
  Copy3(mode_ == ArmMode::kRunning ? admittance_.p_W() : p_WE, s.p_WE_ref_W);

  const Eigen::Matrix3d R_WE = R_WN * X_NE_meas_.linear();
  Copy3(R_WE * f_op_E_, s.f_operator_W);
  Copy3(R_WE * tau_op_E_, s.f_operator_W + 3);
  Copy3(f_env_W_, s.f_environment_W);
  Copy3(tau_env_W_, s.f_environment_W + 3);
  s.manipulability = manipulability_;
  s.q2 = q_meas_[1];
  s.q3 = q_meas_[2];
  s.r_opt = config_.optimum.r_opt;
  Copy3(X_PN_.translation(), s.p_PN_P);
  Copy3(X_PN_ * p_NE, s.p_PE_P);
  s.grip = measured_ ? std::clamp(in.sensor->grip, 0.0, 1.0) : 0.0;
  for (int i = 0; i < tdpa::kAxes; ++i) {
    s.energy_in_J[i] = tdpa_ledger_.in[i];
    s.energy_out_J[i] = tdpa_ledger_.out[i];
    s.energy_dissipated_J[i] = tdpa_ledger_.dissipated[i];
  }
  s.flags = flags;
}

void HapticArmController::Shutdown(ControllerOutput* out) {
  static const std::string kStatusShutdown = "shut down: arm held, device deactivated";
  life_.Deactivate(kStatusShutdown);
  out->heartbeat_state = life_.heartbeat_state();
  out->status = &life_.reason();
}

}  // namespace tp
