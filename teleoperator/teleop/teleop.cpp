#include "teleoperator/teleop/teleop.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "common/geometry/geometry.hpp"
#include "teleoperator/remote_model/motion_limits.hpp"

namespace tp::teleop {
namespace {

const std::string kStatusShutdown = "shut down: remote told to hold";

using remote::ArmVector;
using remote::kArmDofs;
using Vector6d = Eigen::Matrix<double, 6, 1>;

SiteOffset LoadSite(const ConfigNode& root) {
  SiteOffset s;
  if (!root.Has("site_offset")) return s;
  const ConfigNode n = root.Child("site_offset");
  s.x = n.Get<double>("x_m", 0.0, Range{-1e4, 1e4});
  s.y = n.Get<double>("y_m", 0.0, Range{-1e4, 1e4});
  s.psi = n.Get<double>("yaw_deg", 0.0, Range{-360, 360}) * M_PI / 180.0;
  return s;
}

remote::RemoteRobotModel LoadRobot(const ConfigNode& root) {
  if (!root.Has("robot_file")) return remote::RemoteRobotModel();
  return remote::LoadRemoteRobotModelFile(
      ResolveConfigPath(root, root.Require<std::string>("robot_file")));
}

// Planar pose (x, y, psi) of W'-frame quantities from a W-frame pose through the site offset.
Eigen::Vector3d MapPlanar(const SiteOffset& s, double x, double y, double psi) {
  const Eigen::Vector2d p =
      Eigen::Vector2d(s.x, s.y) + Eigen::Rotation2Dd(s.psi) * Eigen::Vector2d(x, y);
  return Eigen::Vector3d(p.x(), p.y(), WrapAngle(psi + s.psi));
}

}  // namespace

bool UpdateContactYield(const ContactYieldConfig& c, const Eigen::Vector3d& f, double dt_s,
                        Eigen::Vector3d* offset) {
  const double mag = f.norm();
  const bool yielding = c.force_limit_n > 0 && std::isfinite(mag) && mag > c.force_limit_n;
  if (yielding) {
    *offset -= c.rate_mps_per_n * (mag - c.force_limit_n) * dt_s * (f / mag);
  } else {
    *offset *= std::max(0.0, 1.0 - dt_s / c.return_time_s);
  }
  const double n = offset->norm();
  if (n > c.max_offset_m) *offset *= c.max_offset_m / n;
  return yielding;
}

Eigen::Isometry3d SiteOffset::X_RW() const { return PlanarPose(x, y, psi); }

TeleopArmConfig LoadTeleopArmConfig(const ConfigNode& root) {
  TeleopArmConfig c;
  c.robot = LoadRobot(root);
  c.site = LoadSite(root);
  c.rate_hz = root.Get<double>("rate_hz", c.rate_hz, Range{10, 10000});
  c.clock = root.GetChoice("clock", c.clock, {"timer", "input"});
  c.handle_stale_s = root.Get<double>("handle_stale_s", c.handle_stale_s, Range{1e-3, 10});
  c.handle_max_age_s = root.Get<double>("handle_max_age_s", c.handle_max_age_s, Range{0.01, 60});
  c.remote_stale_s = root.Get<double>("remote_stale_s", c.remote_stale_s, Range{1e-3, 10});
  c.wrench_cutoff_hz = root.Get<double>("wrench_cutoff_hz", c.wrench_cutoff_hz, Range{0, 1000});
  c.wrench_force_max_n = root.Get<double>("wrench_force_max_n", c.wrench_force_max_n, Range{0, 5000});
  c.wrench_torque_max_nm =
      root.Get<double>("wrench_torque_max_nm", c.wrench_torque_max_nm, Range{0, 500});
  c.velocity_scale = root.Get<double>("velocity_scale", c.velocity_scale, Range{0.01, 1.0});
  c.velocity_feedforward = root.Get<bool>("velocity_feedforward", c.velocity_feedforward);
  c.force_feedback_gain = root.Get<double>("force_feedback_gain", c.force_feedback_gain, Range{0.0, 1.0});
  c.base_lag_max_m = root.Get<double>("base_lag_max_m", c.base_lag_max_m, Range{0.0, 10.0});
  if (root.Has("passivity")) {
    const ConfigNode p = root.Child("passivity");
    c.passivity = p.Get<bool>("enabled", c.passivity);
    c.drift.time_s = p.Get<double>("drift_time_s", c.drift.time_s, Range{0.01, 100});
    c.drift.max_rate_mps = p.Get<double>("drift_max_rate_mps", c.drift.max_rate_mps, Range{0.0, 2.0});
    c.drift.max_rate_radps =
        p.Get<double>("drift_max_rate_radps", c.drift.max_rate_radps, Range{0.0, 10.0});
  }
  if (root.Has("grasp_force")) {
    const ConfigNode g = root.Child("grasp_force");
    GraspForceConfig& gc = c.grasp;
    gc.enabled = g.Get<bool>("enabled", gc.enabled);
    gc.engage_grip = g.Get<double>("engage_grip", gc.engage_grip, Range{0.01, 1.0});
    gc.min_n = g.Get<double>("min_n", gc.min_n, Range{0.0, 5000});
    gc.max_n = g.Get<double>("max_n", gc.max_n, Range{gc.min_n, 5000});
    gc.rate_mps_per_n = g.Get<double>("rate_mps_per_n", gc.rate_mps_per_n, Range{1e-6, 0.1});
    gc.max_offset_m = g.Get<double>("max_offset_m", gc.max_offset_m, Range{0.0, 1.0});
    gc.return_time_s = g.Get<double>("return_time_s", gc.return_time_s, Range{0.01, 1000});
    gc.release_force_n = g.Get<double>("release_force_n", gc.release_force_n, Range{0.0, 5000});
    gc.release_timeout_s = g.Get<double>("release_timeout_s", gc.release_timeout_s, Range{0.0, 10});
  }
  if (root.Has("contact_yield")) {
    const ConfigNode y = root.Child("contact_yield");
    c.yield.force_limit_n = y.Get<double>("force_limit_n", c.yield.force_limit_n, Range{0.0, 5000});
    c.yield.rate_mps_per_n = y.Get<double>("rate_mps_per_n", c.yield.rate_mps_per_n, Range{1e-6, 0.1});
    c.yield.max_offset_m = y.Get<double>("max_offset_m", c.yield.max_offset_m, Range{0.0, 1.0});
    c.yield.return_time_s = y.Get<double>("return_time_s", c.yield.return_time_s, Range{0.01, 100});
  }
  root.CheckAllKeysUsed();
  return c;
}

TeleopBaseConfig LoadTeleopBaseConfig(const ConfigNode& root) {
  TeleopBaseConfig c;
  c.robot = LoadRobot(root);
  c.site = LoadSite(root);
  c.limits = c.robot.base_limits;
  c.rate_hz = root.Get<double>("rate_hz", c.rate_hz, Range{10, 10000});
  c.platform_stale_s = root.Get<double>("platform_stale_s", c.platform_stale_s, Range{1e-3, 10});
  c.platform_max_age_s = root.Get<double>("platform_max_age_s", c.platform_max_age_s, Range{0.01, 60});
  c.remote_stale_s = root.Get<double>("remote_stale_s", c.remote_stale_s, Range{1e-3, 10});
  c.gain_translation = root.Get<double>("gain_translation", c.gain_translation, Range{0, 100});
  c.gain_rotation = root.Get<double>("gain_rotation", c.gain_rotation, Range{0, 100});
  if (root.Has("limits")) {
    const ConfigNode l = root.Child("limits");
    // Never beyond what the robot itself allows.
    const remote::PlanarLimits& r = c.robot.base_limits;
    c.limits.max_speed = l.Get<double>("max_speed_mps", r.max_speed, Range{0.01, r.max_speed});
    c.limits.max_accel = l.Get<double>("max_accel_mps2", r.max_accel, Range{0.01, r.max_accel});
    c.limits.max_yaw_rate =
        l.Get<double>("max_yaw_rate_radps", r.max_yaw_rate, Range{0.01, r.max_yaw_rate});
    c.limits.max_yaw_accel =
        l.Get<double>("max_yaw_accel_radps2", r.max_yaw_accel, Range{0.01, r.max_yaw_accel});
  }
  // The P law v = gain * error, accelerating and braking at most max_accel, stops at its target
  // without overshoot from any error when gain * max_speed <= 2 * max_accel: it then never runs
  // faster than it can brake within the error left (a burst of late platform states after an
  // outage must not carry the base past where the platform stopped).
  if (c.gain_translation * c.limits.max_speed > 2 * c.limits.max_accel + 1e-12)
    root.Fail("gain_translation",
              fmt::format("{:g} 1/s with max_speed {:g} m/s overshoots with max_accel {:g} m/s^2: at most "
                          "2 * max_accel / max_speed = {:g}", c.gain_translation, c.limits.max_speed,
                          c.limits.max_accel, 2 * c.limits.max_accel / c.limits.max_speed));
  if (c.gain_rotation * c.limits.max_yaw_rate > 2 * c.limits.max_yaw_accel + 1e-12)
    root.Fail("gain_rotation",
              fmt::format("{:g} 1/s with max_yaw_rate {:g} rad/s overshoots with max_yaw_accel {:g} "
                          "rad/s^2: at most {:g}", c.gain_rotation, c.limits.max_yaw_rate,
                          c.limits.max_yaw_accel, 2 * c.limits.max_yaw_accel / c.limits.max_yaw_rate));
  root.CheckAllKeysUsed();
  return c;
}

std::string ValidateHapticState(const haptic_state_t& m) {
  if (m.side != haptic_state_t::LEFT && m.side != haptic_state_t::RIGHT) return "side not 0 or 1";
  if (!AllFinite(m.p_WE_W) || !AllFinite(m.p_PE_P) || !AllFinite(m.quat_WE) || !std::isfinite(m.grip))
    return "non-finite handle pose or grip";
  if (!AllFinite(m.v_WE_W) || !AllFinite(m.w_WE_W)) return "non-finite handle velocity";
  if (std::hypot(m.v_WE_W[0], m.v_WE_W[1], m.v_WE_W[2]) > 20.0 ||
      std::hypot(m.w_WE_W[0], m.w_WE_W[1], m.w_WE_W[2]) > 100.0)
    return "handle velocity implausible (> 20 m/s or > 100 rad/s)";
  for (double v : m.p_WE_W)
    if (std::abs(v) > 1e3) return "handle position implausible (> 1 km)";
  for (double v : m.p_PE_P)
    if (std::abs(v) > 10.0) return "handle position on the platform implausible (> 10 m)";
  const double n = std::sqrt(m.quat_WE[0] * m.quat_WE[0] + m.quat_WE[1] * m.quat_WE[1] +
                             m.quat_WE[2] * m.quat_WE[2] + m.quat_WE[3] * m.quat_WE[3]);
  if (std::abs(n - 1.0) > 1e-3) return "handle quaternion not normalised";
  if (m.grip < 0.0 || m.grip > 1.0) return "grip outside [0, 1]";
  return "";
}

std::string ValidatePlatformState(const platform_state_t& m) {
  for (double v : {m.x, m.y, m.psi, m.vx, m.vy, m.psi_dot})
    if (!std::isfinite(v)) return "non-finite pose or velocity";
  if (std::abs(m.x) > 1e3 || std::abs(m.y) > 1e3) return "platform position implausible";
  if (std::hypot(m.vx, m.vy) > 10.0 || std::abs(m.psi_dot) > 20.0)
    return "platform velocity implausible";
  return "";
}

std::string ValidateRemoteState(const remote_state_t& m) {
  for (double v : {m.base_x, m.base_y, m.base_psi, m.base_vx, m.base_vy, m.base_psi_dot})
    if (!std::isfinite(v)) return "non-finite base state";
  if (!AllFinite(m.q_left) || !AllFinite(m.q_right) || !AllFinite(m.qd_left) ||
      !AllFinite(m.qd_right) || !AllFinite(m.wrench_left) ||
      !AllFinite(m.wrench_right) || !AllFinite(m.p_WH_left) || !AllFinite(m.p_WH_right))
    return "non-finite joint state, hand position or wrench";
  return "";
}

// ---------------------------------------------------------------------------------------------

RemoteClock::RemoteClock(Bus& bus)
    : sub_(bus, "TP_BRIDGE_STATS", [](const bridge_stats_t& m) {
        return std::isfinite(m.clock_offset_ms) && std::isfinite(m.clock_offset_uncertainty_ms)
                   ? std::string()
                   : std::string("non-finite clock offset");
      }) {}

void RemoteClock::Update(double now_s, int64_t now_utime) {
  valid_ = sub_.Get(&stats_) && stats_.Age(now_s) < 5.0 && stats_.msg.clock_offset_uncertainty_ms >= 0;
  now_utime_ = now_utime != 0 ? now_utime : NowUtime();
}

double RemoteClock::Age(int64_t peer_utime) const {
  if (!valid_) return NAN;
  const double sent_local_us = static_cast<double>(peer_utime) - 1e3 * stats_.msg.clock_offset_ms;
  return (static_cast<double>(now_utime_) - sent_local_us) * 1e-6 -
         1e-3 * stats_.msg.clock_offset_uncertainty_ms;
}

// ---------------------------------------------------------------------------------------------

TeleopArmNode::TeleopArmNode(Bus& bus, const TeleopArmConfig& config, remote::Side side, EstopConfig estop)
    : c_(config),
      side_(side),
      handle_sub_(bus, channels::HapticState(remote::ChannelSide(side)),
                  [side](const haptic_state_t& m) {
                    std::string r = ValidateHapticState(m);
                    if (r.empty() && m.side != remote::Index(side)) r = "state of the other arm";
                    return r;
                  }),
      other_handle_sub_(bus, channels::HapticState(remote::ChannelSide(remote::Other(side))),
                        [side](const haptic_state_t& m) {
                          std::string r = ValidateHapticState(m);
                          if (r.empty() && m.side != remote::Index(remote::Other(side))) r = "state of this arm";
                          return r;
                        }),
      remote_sub_(bus, channels::kRemoteState, ValidateRemoteState),
      clock_(bus),
      estop_(bus, std::string("tp-teleop-arm-") + remote::SideName(side), std::move(estop)),
      cmd_pub_(bus, channels::RemoteArmCommand(remote::ChannelSide(side))),
      wrench_pub_(bus, channels::RemoteWrench(remote::ChannelSide(side))),
      heartbeat_(bus, std::string("tp-teleop-arm-") + remote::SideName(side)),
      handle_watch_(config.handle_stale_s, "HAPTIC_STATE"),
      remote_watch_(config.remote_stale_s, "REMOTE_STATE"),
      grasp_(config.grasp, side == remote::Side::kLeft),
      status_too_old_(fmt::format("handle state older than {:g} s (handle_max_age_s): remote arm holding",
                                  config.handle_max_age_s)) {
  heartbeat_.Report({&handle_watch_, &remote_watch_});
  life_.Configure(status_);
}

void TeleopArmNode::Step(double now_s, double dt_s, const LoopStats& stats, int64_t now_utime) {
  const CycleInputs in = ReadInputs(now_s, now_utime);
  dt_s = std::clamp(dt_s, 0.0, 0.05);
  StepGrasp(in, dt_s);
  if (in.follow) {
    FollowHandle(dt_s);
  } else {
    Hold(in);
  }
  PublishCommand(in, now_s);
  FeedBack(in, dt_s, now_s);
  if (FollowEstop(estop_, status_, &life_)) {
    if (in.follow) {
      life_.Activate(status_);
    } else if (in.have_remote) {
      life_.SafeStop(status_);
    } else {
      life_.Deactivate(status_);
    }
  }
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats,
                    handle_sub_.counters() + other_handle_sub_.counters() + remote_sub_.counters(),
                    handle_watch_.stale_events() + remote_watch_.stale_events(), flags_);
}

TeleopArmNode::CycleInputs TeleopArmNode::ReadInputs(double now_s, int64_t now_utime) {
  CycleInputs in;
  in.have_handle = handle_sub_.Get(&handle_);
  in.have_remote = remote_sub_.Get(&remote_);
  in.handle_fresh = handle_watch_.Update(now_s, in.have_handle ? handle_.Age(now_s) : INFINITY);
  in.remote_fresh = remote_watch_.Update(now_s, in.have_remote ? remote_.Age(now_s) : INFINITY);
  in.other_fresh = other_handle_sub_.Get(&other_handle_) && other_handle_.Age(now_s) < c_.handle_stale_s;
  estop_.Update(now_s);
  in.estop = estop_.stopped();
  const int32_t hold_bits = int32_t{haptic_state_t::FLAG_HOLDING} | int32_t{haptic_state_t::FLAG_ESTOP};
  in.handle_holding = in.have_handle && (handle_.msg.flags & hold_bits) != 0;
  if (in.have_handle) tdpa_peer_.Receive(handle_.msg.seq, handle_.msg.energy_in_J);
  clock_.Update(now_s, now_utime);
  handle_age_s_ = in.have_handle ? clock_.Age(handle_.msg.utime) : NAN;
  in.handle_too_old = handle_age_s_ > c_.handle_max_age_s;
  in.follow = in.handle_fresh && in.remote_fresh && !in.estop && !in.handle_holding && !in.handle_too_old;

  flags_ = 0;
  if (!in.handle_fresh) flags_ |= kArmHandleStale;
  if (!in.remote_fresh) flags_ |= kArmRemoteStale;
  if (in.estop) flags_ |= kArmEstop;
  if (in.handle_holding) flags_ |= kArmHolding;
  if (in.handle_too_old) flags_ |= kArmHandleTooOld;
  return in;
}

void TeleopArmNode::StepGrasp(const CycleInputs& in, double dt_s) {
  const remote_state_t& r = remote_.msg;
  const haptic_state_t& own = handle_.msg;
  const haptic_state_t& other = other_handle_.msg;
  const bool left = side_ == remote::Side::kLeft;
  const haptic_state_t& hl = left ? own : other;
  const haptic_state_t& hr = left ? other : own;
  const Eigen::Matrix3d R_RW = c_.site.X_RW().linear();
  GraspInput g;
  g.trusted = in.follow && in.other_fresh;
  g.gripping = own.grip >= c_.grasp.engage_grip && other.grip >= c_.grasp.engage_grip;
  g.held = r.grasp_left && r.grasp_right;
  g.p_left = Eigen::Vector3d(r.p_WH_left[0], r.p_WH_left[1], r.p_WH_left[2]);
  g.p_right = Eigen::Vector3d(r.p_WH_right[0], r.p_WH_right[1], r.p_WH_right[2]);
  g.f_left = Eigen::Vector3d(r.wrench_left[0], r.wrench_left[1], r.wrench_left[2]);
  g.f_right = Eigen::Vector3d(r.wrench_right[0], r.wrench_right[1], r.wrench_right[2]);
  g.f_op_left = R_RW * Eigen::Vector3d(hl.f_operator_W[0], hl.f_operator_W[1], hl.f_operator_W[2]);
  g.f_op_right = R_RW * Eigen::Vector3d(hr.f_operator_W[0], hr.f_operator_W[1], hr.f_operator_W[2]);
  g.handle_left = c_.site.X_RW() * Eigen::Vector3d(hl.p_WE_W[0], hl.p_WE_W[1], hl.p_WE_W[2]);
  g.handle_right = c_.site.X_RW() * Eigen::Vector3d(hr.p_WE_W[0], hr.p_WE_W[1], hr.p_WE_W[2]);
  g.force_feedback_gain = c_.force_feedback_gain;
  const GraspOutput& out = grasp_.Step(g, dt_s);
  if (out.phase == GraspPhase::kHolding) flags_ |= kArmGraspHolding;
  if (out.phase == GraspPhase::kReleasing) flags_ |= kArmGraspReleasing;
  if (out.clamped) flags_ |= kArmGraspClamped;
}

void TeleopArmNode::FollowHandle(double dt_s) {
  const remote_state_t& r = remote_.msg;
  if (!engaged_) {  // (re)start from the measured configuration: no jump
    const double* q_meas = side_ == remote::Side::kLeft ? r.q_left : r.q_right;
    for (int j = 0; j < kArmDofs; ++j) q_ref_[j] = q_meas[j];
    qd_ref_.setZero();
    yield_offset_.setZero();
    engaged_ = true;
  }
  // The wrist force of the last remote state (filtered, in W) bounds the contact force.
  if (have_wrench_ && UpdateContactYield(c_.yield, wrench_filtered_.head<3>(), dt_s, &yield_offset_))
    flags_ |= kArmContactYielding;
  const Eigen::Isometry3d X_AH = HandTarget(dt_s);
  const remote::ArmKinematics& k = c_.robot.kinematics(side_);
  const remote::ArmIkResult ik = remote::ArmInverseKinematics(k, X_AH, q_ref_);
  if (ik.flags & (remote::kArmIkReachClamped | remote::kArmIkJointClamped)) flags_ |= kArmIkClamped;
  if (ik.flags & remote::kArmIkWristSingular) flags_ |= kArmWristSingular;
  const remote::ArmVector qd_target = TargetJointVelocity(X_AH, ik.q);
  // Shape the references within the joint limits: the command never asks for more than the
  // robot can do, so the robot follows it without lag building up inside the driver.
  remote::AxisLimits lim;
  for (int j = 0; j < kArmDofs; ++j) {
    const remote::AxisLimits jl = c_.robot.JointLimits(side_, j);
    lim.max_velocity = jl.max_velocity * c_.velocity_scale;
    lim.max_acceleration = jl.max_acceleration * c_.velocity_scale;
    remote::TrackStep(ik.q[j], qd_target[j], lim, dt_s, &q_ref_[j], &qd_ref_[j]);
    if (q_ref_[j] < k.q_min[j] || q_ref_[j] > k.q_max[j]) {
      q_ref_[j] = std::clamp(q_ref_[j], k.q_min[j], k.q_max[j]);
      qd_ref_[j] = 0.0;
    }
  }
  status_.clear();
}

remote::ArmVector TeleopArmNode::TargetJointVelocity(const Eigen::Isometry3d& X_AH,
                                                     const remote::ArmVector& q) const {
  if (!c_.velocity_feedforward || (flags_ & (kArmPassivity | kArmBaseLagClamped | kArmIkClamped)))
    return remote::ArmVector::Zero();
  const remote_state_t& r = remote_.msg;
  const haptic_state_t& h = handle_.msg;
  const Eigen::Matrix3d R_RW = c_.site.X_RW().linear();  // R = W'
  const Eigen::Vector3d v_RH = R_RW * Eigen::Vector3d(h.v_WE_W[0], h.v_WE_W[1], h.v_WE_W[2]);
  const Eigen::Vector3d w_RH = R_RW * Eigen::Vector3d(h.w_WE_W[0], h.w_WE_W[1], h.w_WE_W[2]);
  // The mounting A moves with the base B: at the hand target, v_B + w_B x (p - p_B).
  const Eigen::Isometry3d X_RA = PlanarPose(r.base_x, r.base_y, r.base_psi) * c_.robot.X_BA(side_);
  const Eigen::Vector3d w_RB(0, 0, r.base_psi_dot);
  const Eigen::Vector3d p_BH_R = X_RA * X_AH.translation() - Eigen::Vector3d(r.base_x, r.base_y, 0);
  const Eigen::Vector3d v_RA = Eigen::Vector3d(r.base_vx, r.base_vy, 0) + w_RB.cross(p_BH_R);
  const Eigen::Matrix3d R_AR = X_RA.linear().transpose();
  return remote::ArmJointVelocities(c_.robot.kinematics(side_), q, R_AR * (v_RH - v_RA), R_AR * (w_RH - w_RB));
}

Eigen::Isometry3d TeleopArmNode::HandTarget(double dt_s) {
  const remote_state_t& r = remote_.msg;
  const haptic_state_t& h = handle_.msg;
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
  X_WE.translation() = Eigen::Vector3d(h.p_WE_W[0], h.p_WE_W[1], h.p_WE_W[2]);
  X_WE.linear() = FromWxyz(h.quat_WE).normalized().toRotationMatrix();
  X_WE = PassiveTarget(X_WE, dt_s);
  const Eigen::Isometry3d X_RB = PlanarPose(r.base_x, r.base_y, r.base_psi);  // R = W'
  Eigen::Isometry3d X_RH = c_.site.X_RW() * X_WE;
  if (c_.base_lag_max_m > 0) {
    const Eigen::Vector3d p_on_base = X_RB * Eigen::Vector3d(h.p_PE_P[0], h.p_PE_P[1], h.p_PE_P[2]);
    const Eigen::Vector3d d = X_RH.translation() - p_on_base;
    if (d.norm() > c_.base_lag_max_m) {
      X_RH.translation() = p_on_base + d * (c_.base_lag_max_m / d.norm());
      flags_ |= kArmBaseLagClamped;
    }
  }
  X_RH.translation() += c_.site.X_RW().linear() * yield_offset_ + grasp_.offset();
  return (X_RB * c_.robot.X_BA(side_)).inverse() * X_RH;
}

void TeleopArmNode::Hold(const CycleInputs& in) {
  engaged_ = false;
  tdpa_have_pose_ = false;  // no motion commanded while holding; the drift restarts from zero
  tdpa_drift_.setZero();
  qd_ref_.setZero();
  yield_offset_.setZero();
  const double* q_meas = side_ == remote::Side::kLeft ? remote_.msg.q_left : remote_.msg.q_right;
  if (in.remote_fresh)
    for (int j = 0; j < kArmDofs; ++j) q_ref_[j] = q_meas[j];
  status_ = in.estop ? estop_.reason() + ": remote arm holding"
            : !in.handle_fresh ? "handle state stale: remote arm holding"
            : in.handle_too_old ? status_too_old_
            : !in.remote_fresh ? "remote state stale: remote arm holding"
                               : "handle holding: remote arm holding";
}

void TeleopArmNode::PublishCommand(const CycleInputs& in, double now_s) {
  for (int j = 0; j < kArmDofs; ++j) {
    cmd_.q[j] = q_ref_[j];
    cmd_.qd[j] = qd_ref_[j];
  }
  // Releasing a held object, the grip stays closed until the grasp controller has unloaded it.
  if (in.have_handle && !grasp_.output().hold_grip) cmd_.grip = std::clamp(handle_.msg.grip, 0.0, 1.0);
  cmd_.enable = in.follow;
  // Nothing is commanded before the robot's configuration is known (references would be zeros).
  const double slot = 1.0 / c_.rate_hz;
  const bool cmd_due = c_.clock == "timer" || (in.have_handle && handle_.receive_time_s != sent_handle_t_) ||
                       now_s - sent_cmd_s_ >= 0.99 * slot;
  if (in.have_remote && cmd_due) {
    cmd_pub_.Publish(cmd_);
    sent_handle_t_ = handle_.receive_time_s;
    sent_cmd_s_ = now_s;
  }
}

void TeleopArmNode::FeedBack(const CycleInputs& in, double dt_s, double now_s) {
  // The wrench the remote hand exerts on its environment, in W.
  if (in.remote_fresh) {
    const double* w = side_ == remote::Side::kLeft ? remote_.msg.wrench_left : remote_.msg.wrench_right;
    const Eigen::Matrix3d R_WR = c_.site.X_RW().linear().transpose();
    Vector6d x;
    x.head<3>() = R_WR * Eigen::Vector3d(w[0], w[1], w[2]);
    x.tail<3>() = R_WR * Eigen::Vector3d(w[3], w[4], w[5]);
    if (!have_wrench_) {
      wrench_filtered_ = x;
      have_wrench_ = true;
    }
    wrench_filtered_ += remote::LowPassAlpha(c_.wrench_cutoff_hz, dt_s > 0 ? dt_s : 1.0 / c_.rate_hz) *
                        (x - wrench_filtered_);
  } else {
    have_wrench_ = false;
    wrench_filtered_.setZero();
  }
  Eigen::Vector3d f = c_.force_feedback_gain * wrench_filtered_.head<3>();
  Eigen::Vector3d t = c_.force_feedback_gain * wrench_filtered_.tail<3>();
  if (f.norm() > c_.wrench_force_max_n) {
    f *= c_.wrench_force_max_n / f.norm();
    flags_ |= kArmWrenchLimited;
  }
  if (t.norm() > c_.wrench_torque_max_nm) {
    t *= c_.wrench_torque_max_nm / t.norm();
    flags_ |= kArmWrenchLimited;
  }
  for (int i = 0; i < 3; ++i) {
    wrench_.force[i] = f[i];
    wrench_.torque[i] = t[i];
  }
  for (int i = 0; i < tdpa::kAxes; ++i) {
    wrench_.energy_in_J[i] = tdpa_ledger_.in[i];
    wrench_.energy_out_J[i] = tdpa_ledger_.out[i];
    wrench_.energy_dissipated_J[i] = tdpa_ledger_.dissipated[i];
  }
  wrench_.drift_m = tdpa_drift_.head<3>().norm();
  wrench_.valid = in.remote_fresh;
  const double slot = 1.0 / c_.rate_hz;
  if (c_.clock == "timer" || (in.have_remote && remote_.receive_time_s != sent_remote_t_) ||
      now_s - sent_wrench_s_ >= 0.99 * slot) {
    wrench_pub_.Publish(wrench_);
    sent_remote_t_ = remote_.receive_time_s;
    sent_wrench_s_ = now_s;
  }
}

Eigen::Isometry3d TeleopArmNode::PassiveTarget(const Eigen::Isometry3d& X_WE, double dt_s) {
  tdpa::Axes dx = tdpa::Axes::Zero();
  if (tdpa_have_pose_) {
    dx.head<3>() = X_WE.translation() - tdpa_X_WE_.translation();
    const Eigen::AngleAxisd turn(X_WE.linear() * tdpa_X_WE_.linear().transpose());  // in W
    dx.tail<3>() = turn.angle() * turn.axis();
  } else {
    tdpa_drift_.setZero();
  }
  tdpa_X_WE_ = X_WE;
  tdpa_have_pose_ = true;
  // The wrench fed back last (hand on environment, scaled by the gain, W).
  tdpa::Axes f;
  f << Eigen::Vector3d(wrench_.force[0], wrench_.force[1], wrench_.force[2]),
      Eigen::Vector3d(wrench_.torque[0], wrench_.torque[1], wrench_.torque[2]);
  if (!c_.passivity) {
    tdpa::Observe(dx, f, &tdpa_ledger_);
  } else if (tdpa::AdmittanceStep(tdpa_peer_, c_.drift, dt_s, f, &dx, &tdpa_drift_, &tdpa_ledger_) != 0) {
    flags_ |= kArmPassivity;
  }
  // Rotation drift as a rotation vector in W applied on the left (small: the sum of shortened
  // per-cycle rotations, which commute to first order).
  Eigen::Isometry3d X = X_WE;
  X.translation() += tdpa_drift_.head<3>();
  const Eigen::Vector3d r = tdpa_drift_.tail<3>();
  if (r.norm() > 0) X.linear() = Eigen::AngleAxisd(r.norm(), r / r.norm()).toRotationMatrix() * X_WE.linear();
  return X;
}

void TeleopArmNode::SendHold() {
  cmd_.enable = false;
  for (int j = 0; j < kArmDofs; ++j) cmd_.qd[j] = 0;
  if (remote_sub_.Get(&remote_)) cmd_pub_.Publish(cmd_);
}

void TeleopArmNode::Shutdown(double now_s, const LoopStats& stats) {
  SendHold();
  life_.Deactivate(kStatusShutdown);  // refused while an e-stop or a hold latches: that shows
  heartbeat_.PublishOnNextUpdate();
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats,
                    handle_sub_.counters() + other_handle_sub_.counters() + remote_sub_.counters(),
                    handle_watch_.stale_events() + remote_watch_.stale_events(), flags_);
}

// ---------------------------------------------------------------------------------------------

TeleopBaseNode::TeleopBaseNode(Bus& bus, const TeleopBaseConfig& config, EstopConfig estop)
    : c_(config),
      platform_sub_(bus, channels::kPlatformState, ValidatePlatformState),
      remote_sub_(bus, channels::kRemoteState, ValidateRemoteState),
      clock_(bus),
      estop_(bus, "tp-teleop-base", std::move(estop)),
      cmd_pub_(bus, channels::kRemoteBaseCommand),
      heartbeat_(bus, "tp-teleop-base"),
      platform_watch_(config.platform_stale_s, "PLATFORM_STATE"),
      remote_watch_(config.remote_stale_s, "REMOTE_STATE") {
  heartbeat_.Report({&platform_watch_, &remote_watch_});
  life_.Configure(status_);
}

void TeleopBaseNode::Step(double now_s, double dt_s, const LoopStats& stats, int64_t now_utime) {
  const CycleInputs in = ReadInputs(now_s, now_utime);
  dt_s = std::clamp(dt_s, 0.0, 0.05);
  remote::PlanarVelocity desired{};
  if (in.follow) {
    desired = FollowPlatform();
  } else {
    status_ = in.estop             ? estop_.reason() + ": remote base stopping"
              : !in.platform_fresh ? "platform state stale: remote base stopping"
              : in.too_old         ? "platform state older than platform_max_age_s: remote base stopping"
                                   : "remote state stale: remote base stopping";
  }
  PublishCommand(in, desired, dt_s);
  if (FollowEstop(estop_, status_, &life_)) {
    if (in.follow) {
      life_.Activate(status_);
    } else {
      life_.SafeStop(status_);
    }
  }
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats,
                    platform_sub_.counters() + remote_sub_.counters(),
                    platform_watch_.stale_events() + remote_watch_.stale_events(), flags_);
}

TeleopBaseNode::CycleInputs TeleopBaseNode::ReadInputs(double now_s, int64_t now_utime) {
  CycleInputs in;
  const bool have_platform = platform_sub_.Get(&platform_);
  const bool have_remote = remote_sub_.Get(&remote_);
  in.platform_fresh = platform_watch_.Update(now_s, have_platform ? platform_.Age(now_s) : INFINITY);
  in.remote_fresh = remote_watch_.Update(now_s, have_remote ? remote_.Age(now_s) : INFINITY);
  estop_.Update(now_s);
  in.estop = estop_.stopped();
  clock_.Update(now_s, now_utime);
  in.too_old = have_platform && clock_.Age(platform_.msg.utime) > c_.platform_max_age_s;
  flags_ = 0;
  if (!in.platform_fresh) flags_ |= kBasePlatformStale;
  if (in.too_old) flags_ |= kBasePlatformTooOld;
  if (!in.remote_fresh) flags_ |= kBaseRemoteStale;
  if (in.estop) flags_ |= kBaseEstop;
  in.follow = in.platform_fresh && in.remote_fresh && !in.estop && !in.too_old;
  return in;
}

remote::PlanarVelocity TeleopBaseNode::FollowPlatform() {
  const platform_state_t& p = platform_.msg;
  const remote_state_t& r = remote_.msg;
  const Eigen::Vector3d target = MapPlanar(c_.site, p.x, p.y, p.psi);
  const double c = std::cos(c_.site.psi), sn = std::sin(c_.site.psi);
  remote::PlanarVelocity desired{};
  desired.vx = c * p.vx - sn * p.vy + c_.gain_translation * (target.x() - r.base_x);
  desired.vy = sn * p.vx + c * p.vy + c_.gain_translation * (target.y() - r.base_y);
  desired.psi_dot = p.psi_dot + c_.gain_rotation * WrapAngle(target.z() - r.base_psi);
  cmd_.x_ref = target.x();
  cmd_.y_ref = target.y();
  cmd_.psi_ref = target.z();
  status_.clear();
  return desired;
}

void TeleopBaseNode::PublishCommand(const CycleInputs& in, const remote::PlanarVelocity& desired,
                                    double dt_s) {
  unsigned lf = 0;
  v_ = remote::LimitPlanarVelocity(desired, v_, c_.limits, dt_s, &lf);
  if (lf & remote::kPlanarSpeedLimited) flags_ |= kBaseSpeedLimited;
  if (lf & remote::kPlanarAccelLimited) flags_ |= kBaseAccelLimited;
  cmd_.vx = v_.vx;
  cmd_.vy = v_.vy;
  cmd_.psi_dot = v_.psi_dot;
  cmd_.enable = in.follow;
  if (!in.follow) {  // the robot brakes at its own limits; the ramp restarts from standstill
    v_ = remote::PlanarVelocity{};
    cmd_.vx = cmd_.vy = cmd_.psi_dot = 0;
  }
  cmd_pub_.Publish(cmd_);
}

void TeleopBaseNode::SendHold() {
  cmd_.enable = false;
  cmd_.vx = cmd_.vy = cmd_.psi_dot = 0;
  cmd_pub_.Publish(cmd_);
}

void TeleopBaseNode::Shutdown(double now_s, const LoopStats& stats) {
  SendHold();
  life_.Deactivate(kStatusShutdown);  // refused while an e-stop or a hold latches: that shows
  heartbeat_.PublishOnNextUpdate();
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats,
                    platform_sub_.counters() + remote_sub_.counters(),
                    platform_watch_.stale_events() + remote_watch_.stale_events(), flags_);
}

}  // namespace tp::teleop
