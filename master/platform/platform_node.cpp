#include "master/platform/platform_node.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

const std::string kStatusRunning;
const std::string kStatusOverrun = "loop overrun fault: stopped";
const std::string kStatusArmHolding = "a haptic arm holds its handle: stopped";
const std::string kStatusWaitWheels = "waiting for the wheel modules to report";
const std::string kStatusWaitHandles = "waiting for both HAPTIC_<S>_STATE";
const std::string kStatusHandlesStale = "handle states stale: stopped";
const std::string kStatusFaultReset = "wheel fault reset (TP_FAULT_RESET): waiting for an enable";
const std::string kStatusShutdown = "shut down: wheels braked";
constexpr const char* kWheelNames[kPlatformWheels] = {"FL", "FR", "RL", "RR"};
constexpr double kTorsoYawRateTimeConstantS = 0.05;  // as tp-tracking's velocity filter

bool Within(const double* v, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i]) || std::abs(v[i]) > bound) return false;
  return true;
}

Eigen::Vector2d Xy(const double p[3]) { return {p[0], p[1]}; }

}  // namespace

std::string ValidateHapticState(const haptic_state_t& m, int8_t side) {
  if (m.side != side) return "side does not match the channel";
  if (!Within(m.p_PE_P, 3, 3.0)) return "p_PE_P not finite or beyond 3 m";
  if (!Within(m.p_PN_P, 3, 2.0)) return "p_PN_P not finite or beyond 2 m";
  if (!AllFinite({m.q2, m.q3})) return "q2/q3 not finite";
  if (!(m.r_opt >= 0.05 && m.r_opt <= 1.0)) return "r_opt outside 0.05..1 m";
  return "";
}

std::string ValidateTrackingOperator(const tracking_operator_t& m) {
  if (!Within(m.p_WT, 3, 100) || !Within(m.p_WSl, 3, 100) || !Within(m.p_WSr, 3, 100)) {
    return "positions not finite or beyond 100 m";
  }
  if (!std::isfinite(m.yaw)) return "yaw not finite";
  if (!Within(m.v_WT, 3, 10)) return "v_WT not finite or beyond 10 m/s";
  if (!(m.age_s >= 0 && m.age_s < 1e6)) return "age_s negative or not finite";
  return "";
}

std::string ValidateTrackingPlatform(const tracking_platform_t& m) {
  const double p[2] = {m.x, m.y};
  if (!Within(p, 2, 100)) return "x/y not finite or beyond 100 m";
  if (!AllFinite({m.psi, m.vx, m.vy, m.psi_dot})) return "not finite";
  if (!(m.age_s >= 0 && m.age_s < 1e6)) return "age_s negative or not finite";
  return "";
}

PlatformNode::PlatformNode(Bus& bus, CanBus& can, const PlatformNodeConfig& config, EstopConfig estop)
    : c_(config),
      can_(&can),
      left_(bus, channels::HapticState("LEFT"),
            [](const haptic_state_t& m) { return ValidateHapticState(m, haptic_state_t::LEFT); }),
      right_(bus, channels::HapticState("RIGHT"),
             [](const haptic_state_t& m) { return ValidateHapticState(m, haptic_state_t::RIGHT); }),
      operator_(bus, channels::kTrackingOperator, ValidateTrackingOperator),
      tracking_(bus, channels::kTrackingPlatform, ValidateTrackingPlatform),
      estop_(bus, kProcessName, std::move(estop), [this] { return wheel_fault_blocks_release_; }),
      reset_watch_(bus, channels::kFaultReset,
                   [](const fault_reset_t& m) { return m.source.size() > 64 || m.target.size() > 64 ? "oversized strings" : ""; }),
      state_pub_(bus, channels::kPlatformState),
      target_pub_(bus, channels::kPlatformTarget),
      heartbeat_(bus, kProcessName),
      cycle_(config.geometry, config.cycle),
      estimator_(config.geometry, config.fusion),
      mounting_(SymmetricMounting(config.fallback_d_P, config.fallback_n_P)),
      left_watch_(config.handle_timeout_s, "HAPTIC_LEFT_STATE"),
      right_watch_(config.handle_timeout_s, "HAPTIC_RIGHT_STATE"),
      tracking_watch_(config.tracking_max_age_s, "TRACKING_PLATFORM"),
      wheel_watch_{StaleWatch(config.status_timeout_s, "CAN status FL"), StaleWatch(config.status_timeout_s, "CAN status FR"),
                   StaleWatch(config.status_timeout_s, "CAN status RL"), StaleWatch(config.status_timeout_s, "CAN status RR")},
      latched_status_(&kStatusWaitWheels) {
  life_.Configure(kStatusWaitWheels);
  logged_bus_fault_ = &can.fault();
  heartbeat_.Report({&left_watch_, &right_watch_, &tracking_watch_, &wheel_watch_[0], &wheel_watch_[1],
                     &wheel_watch_[2], &wheel_watch_[3]});
  reset_watch_.OnMessage([this](const Sample<fault_reset_t>& s) {
    if (s.msg.target.empty() || s.msg.target == kProcessName) reset_requested_.store(true);
  });
  for (int i = 0; i < kPlatformWheels; ++i) {
    wheel_silent_status_[i] =
        std::string("wheel module ") + kWheelNames[i] + " silent: stopped until " +
        (config.stale_recovery_s > 0
             ? fmt::format("every module answered for {:.2f} s or a fault reset (tools/tp reset-faults), then an enable",
                           config.stale_recovery_s)
             : std::string("a fault reset (tools/tp reset-faults), then an enable"));
    wheel_fault_status_[i] = std::string("wheel module ") + kWheelNames[i] +
                             " reports a fault: stopped until a fault reset (tools/tp reset-faults), then an enable";
  }
}

void PlatformNode::ReadCan(double now_s) {
  for (int round = 0; round < 8; ++round) {
    const int n = can_->Receive(rx_frames_.data(), kMaxFramesPerCycle);
    for (int k = 0; k < n; ++k) {
      wheelcan::Message m;
      const wheelcan::DecodeResult r = wheelcan::DecodeForController(rx_frames_[k], &m);
      can_counters_.Count(r);
      if (r != wheelcan::DecodeResult::kOk) continue;
      WheelFeedback& w = wheels_[m.wheel];
      if (m.kind == wheelcan::Kind::kStatus) {
        w.status = m.status;
        w.last_status_s = now_s;
        w.reported = true;
      } else {
        w.module_state = m.state;
        w.last_heartbeat_s = now_s;
      }
    }
    if (n < kMaxFramesPerCycle) break;
  }
}

void PlatformNode::SendSetpoints(const WheelCommand& cmd, bool enable) {
  for (int i = 0; i < kPlatformWheels; ++i) {
    wheelcan::Setpoint s;
    s.angle = cmd.angle[i];
    s.speed = enable ? cmd.speed[i] : 0.0;
    s.enable = enable;
    s.counter = counter_;
    can_->Send(wheelcan::EncodeSetpoint(i, s));
  }
  can_->Send(wheelcan::EncodeSync(counter_));
  ++counter_;
}

void PlatformNode::SendStop() {
  WheelCommand hold;
  for (int i = 0; i < kPlatformWheels; ++i) hold.angle[i] = wheels_[i].status.angle;
  SendSetpoints(hold, false);
}

void PlatformNode::Shutdown(double now_s, const LoopStats& stats) {
  SendStop();
  state_.flags |= platform_state_t::FLAG_STOPPED;
  life_.Deactivate(kStatusShutdown);  // refused while an e-stop, a hold or a fault latches: that shows
  heartbeat_.PublishOnNextUpdate();
  Publish(now_s, stats);
}

RxCounters PlatformNode::rx_counters() const {
  RxCounters rx = left_.counters() + right_.counters() + operator_.counters() + tracking_.counters();
  const CanBusCounters can = can_->counters();
  rx.accepted += can_counters_.accepted;
  rx.rejected += can_counters_.rejected() + can.rx_rejected;
  rx.lost += can.rx_lost;
  return rx;
}

void PlatformNode::Step(double now_s, double dt_s, const LoopStats& stats) {
  const double dt = std::clamp(dt_s, 1e-4, 0.05);
  estop_.Update(now_s);
  ReadCan(now_s);
  WheelHealth wheels = CheckWheels(now_s);
  UpdateWheelLatch(now_s, &wheels);
  const bool fused = EstimatePose(wheels, now_s, dt);
  CycleInput in;
  const bool handles_fresh = ReadHandles(now_s, &in);
  ReadOperator(now_s, &in);
  // An arm that holds (fault, e-stop, stale sensor, taring) keeps its handle still on the platform:
  // following it would chase the platform's own motion. The platform stops until both follow.
  const int32_t hold_bits = int32_t{haptic_state_t::FLAG_HOLDING} | int32_t{haptic_state_t::FLAG_ESTOP} |
                            int32_t{haptic_state_t::FLAG_DEVICE_FAULT};
  const bool arm_holding = handles_fresh && ((left_sample_.msg.flags | right_sample_.msg.flags) & hold_bits) != 0;
  const bool estop = estop_.stopped();
  const bool stop = estop || stats.overrun_fault || !handles_fresh || arm_holding || !wheels_ready_ ||
                    wheel_latched_ || wheels.fault_now || wheels.bus_down;
  in.stop = stop;
  in.measured_angle = wheels.angle;
  in.dt = dt;
  const CycleOutput out = cycle_.Update(in);
  const bool at_rest = out.wheels.v_cmd.isZero();
  SendSetpoints(out.wheels, !(stop && at_rest));

  int32_t flags = latched_flags_;
  if (estop) flags |= platform_state_t::FLAG_ESTOP;
  if (!wheels.all_fresh || wheels.bus_down) flags |= platform_state_t::FLAG_WHEEL_STALE;
  if (wheels.any_fatal) flags |= platform_state_t::FLAG_WHEEL_FAULT;
  if (!handles_fresh || arm_holding) flags |= platform_state_t::FLAG_HANDLES_STALE;
  if (!fused) flags |= platform_state_t::FLAG_TRACKING_STALE;
  if (out.wheels.steering_wait) flags |= platform_state_t::FLAG_STEERING_WAIT;
  if (out.velocity_limited || out.wheels.speed_limited) flags |= platform_state_t::FLAG_VEL_LIMIT;
  if (out.acceleration_limited) flags |= platform_state_t::FLAG_ACC_LIMIT;
  if (stop && at_rest) flags |= platform_state_t::FLAG_STOPPED;
  FillState(out, wheels, fused, flags);
  FillTarget(out);
  UpdateHeartbeatState(wheels, estop, handles_fresh, arm_holding, stats);
  Publish(now_s, stats);
}

PlatformNode::WheelHealth PlatformNode::CheckWheels(double now_s) {
  WheelHealth h;
  int first_stale = -1, first_fatal = -1;
  bool all_reported = true;
  for (int i = 0; i < kPlatformWheels; ++i) {
    const WheelFeedback& w = wheels_[i];
    const bool fresh = wheel_watch_[i].Update(now_s, now_s - w.last_status_s);
    h.angle[i] = w.status.angle;
    h.speed[i] = w.status.speed;
    h.weight[i] = fresh ? 1.0 : 0.0;
    all_reported = all_reported && w.reported;
    if (!fresh) {
      h.all_fresh = false;
      if (first_stale < 0) first_stale = i;
    }
    if (fresh && (w.status.faults & wheelcan::kFaultsFatal)) {
      h.any_fatal = true;
      if (first_fatal < 0) first_fatal = i;
    }
  }
  if (!wheels_ready_ && all_reported && h.all_fresh) {
    wheels_ready_ = true;
    cycle_.Reset(h.angle);
  }
  if (wheels_ready_ && !wheel_latched_ && (first_stale >= 0 || first_fatal >= 0)) {
    wheel_latched_ = true;
    latched_flags_ = first_stale >= 0 ? int32_t{platform_state_t::FLAG_WHEEL_STALE}
                                      : int32_t{platform_state_t::FLAG_WHEEL_FAULT};
    latched_status_ = first_stale >= 0 ? &wheel_silent_status_[first_stale]
                                       : &wheel_fault_status_[first_fatal];
    spdlog::warn("tp-platform: {}", *latched_status_);
    // A latch that only a fault reset clears also needs an enable after it; a module's silence
    // that clears itself after stale_recovery_s of answers resumes like any stale input.
    if (first_stale < 0 || c_.stale_recovery_s <= 0) estop_.RequireEnable(*latched_status_);
  }
  return h;
}

void PlatformNode::UpdateWheelLatch(double now_s, WheelHealth* h) {
  // The CAN transport itself (the interface down, the transmit queue full): no module can be
  // reached, whatever their last answers said. The modules brake by their own setpoint watchdog.
  h->bus_fault = &can_->fault();
  h->bus_down = !h->bus_fault->empty();
  if (h->bus_fault != logged_bus_fault_) {
    if (h->bus_down) {
      spdlog::error("tp-platform: {}: the wheel modules cannot be reached, stopping", *h->bus_fault);
    } else {
      spdlog::warn("tp-platform: CAN {} works again", can_->name());
    }
    logged_bus_fault_ = h->bus_fault;
  }
  h->fault_now = wheels_ready_ && (!h->all_fresh || h->any_fatal || h->bus_down);
  // An e-stop release is refused while a module reports a fault or a latch waits for a fault
  // reset; a module that is only silent for a moment does not refuse it (the platform stays
  // stopped by the silence itself until the module answers again).
  wheel_fault_blocks_release_ =
      h->any_fatal || (wheel_latched_ && (latched_flags_ == platform_state_t::FLAG_WHEEL_FAULT ||
                                          c_.stale_recovery_s <= 0));
  // TP_FAULT_RESET clears a latch once its cause is gone: one that needs the reset is the
  // lifecycle's Fault, cleared only by Lifecycle::Reset; after it, nothing moves until an enable.
  if (reset_requested_.exchange(false) && wheel_latched_ && !h->fault_now &&
      (!life_.fault_latched() || life_.Reset(kStatusFaultReset))) {
    wheel_latched_ = false;
    latched_flags_ = 0;
    estop_.RequireEnable(kStatusFaultReset);
  }
  // A latch from silence (not from a reported fault) may clear by itself after a healthy spell.
  if (!h->fault_now) {
    if (healthy_since_s_ < 0) healthy_since_s_ = now_s;
  } else {
    healthy_since_s_ = -1;
  }
  if (wheel_latched_ && c_.stale_recovery_s > 0 && latched_flags_ == platform_state_t::FLAG_WHEEL_STALE &&
      healthy_since_s_ >= 0 && now_s - healthy_since_s_ >= c_.stale_recovery_s) {
    spdlog::warn("tp-platform: {}; every module answered again for {:.2f} s: resuming",
                 *latched_status_, c_.stale_recovery_s);
    wheel_latched_ = false;
    latched_flags_ = 0;
  }
}

bool PlatformNode::EstimatePose(const WheelHealth& h, double now_s, double dt) {
  // Odometry, then the tracked pose while it is fresh.
  estimator_.Predict(h.angle, h.speed, h.weight, dt);
  bool fused = false;
  if (tracking_.Get(&tracking_sample_)) {
    const tracking_platform_t& m = tracking_sample_.msg;
    const double age = m.age_s + tracking_age_.Update(now_s, tracking_.counters().accepted);
    fused = tracking_watch_.Update(now_s, m.stale ? INFINITY : age);
    if (fused) estimator_.FuseTracking(m.x, m.y, m.psi, age, dt);
  }
  return fused;
}

bool PlatformNode::ReadHandles(double now_s, CycleInput* in) {
  // Handles and the arm mounting they report.
  const bool have_l = left_.Get(&left_sample_), have_r = right_.Get(&right_sample_);
  const bool fresh_l = left_watch_.Update(now_s, have_l ? left_age_.Update(now_s, left_.counters().accepted) : INFINITY);
  const bool fresh_r = right_watch_.Update(now_s, have_r ? right_age_.Update(now_s, right_.counters().accepted) : INFINITY);
  const bool handles_fresh = fresh_l && fresh_r;
  const haptic_state_t& ml = left_sample_.msg;
  const haptic_state_t& mr = right_sample_.msg;
  if (handles_fresh) {
    handles_ready_ = true;
    ArmMounting reported;
    reported.p_PNl = Xy(ml.p_PN_P);
    reported.p_PNr = Xy(mr.p_PN_P);
    const Eigen::Vector2d across = reported.p_PNr - reported.p_PNl;
    if (across.norm() >= 0.05 && across.y() > 0) {  // left base at smaller y_P (DEVELOPING.md)
      mounting_ = reported;
      mounting_from_arms_ = true;
    }
    r_opt_ = 0.5 * (ml.r_opt + mr.r_opt);  // (unused while the handles are stale)
  }
  in->handles_valid = handles_fresh;
  in->p_PL = Xy(ml.p_PE_P);
  in->p_PR = Xy(mr.p_PE_P);
  in->mounting = mounting_;
  in->r_opt = r_opt_;
  return handles_fresh;
}

void PlatformNode::ReadOperator(double now_s, CycleInput* in) {
  if (!operator_.Get(&operator_sample_)) return;
  const tracking_operator_t& m = operator_sample_.msg;
  const double age = m.age_s + operator_age_.Update(now_s, operator_.counters().accepted);
  in->operator_valid = !m.stale && age <= c_.operator_timeout_s;
  const double c = std::cos(estimator_.psi()), s = std::sin(estimator_.psi());
  auto to_P = [&](const double p[3]) {
    const double dx = p[0] - estimator_.x(), dy = p[1] - estimator_.y();
    return Eigen::Vector2d(c * dx + s * dy, -s * dx + c * dy);
  };
  in->p_PSl = to_P(m.p_WSl);
  in->p_PSr = to_P(m.p_WSr);
  in->forward = WrapAngle(m.yaw - estimator_.psi());
  // The feed-forward: the handles carried along by the operator's torso, a rigid motion measured
  // by the tracker. (The arms' own v_WE_W would close a loop: a handle pushed along by the
  // platform, at a wall or by the operator's arm, reports the platform's motion, and feeding that
  // forward kept the platform drifting in the loopback.)
  UpdateTorsoYawRate(now_s - age, in->operator_valid, m.yaw);
  const Eigen::Vector2d p_PT = to_P(m.p_WT);
  const Eigen::Vector2d v_PT(c * m.v_WT[0] + s * m.v_WT[1], -s * m.v_WT[0] + c * m.v_WT[1]);
  auto carried = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d r = p - p_PT;
    return Eigen::Vector2d(v_PT + torso_yaw_rate_ * Eigen::Vector2d(-r.y(), r.x()));
  };
  in->v_PL = carried(in->p_PL);
  in->v_PR = carried(in->p_PR);
  in->handle_velocity_valid = in->handles_valid && in->operator_valid;
}

void PlatformNode::UpdateTorsoYawRate(double sample_s, bool valid, double yaw) {
  if (!valid || torso_sample_prev_s_ < 0 || sample_s - torso_sample_prev_s_ > 0.2) {
    torso_yaw_rate_ = 0;
    torso_sample_prev_s_ = sample_s;
    torso_yaw_prev_ = yaw;
  } else if (sample_s - torso_sample_prev_s_ > 1e-3) {
    const double h = sample_s - torso_sample_prev_s_;
    const double raw = WrapAngle(yaw - torso_yaw_prev_) / h;
    torso_yaw_rate_ += h / (kTorsoYawRateTimeConstantS + h) * (raw - torso_yaw_rate_);
    torso_sample_prev_s_ = sample_s;
    torso_yaw_prev_ = yaw;
  }
}

void PlatformNode::FillState(const CycleOutput& out, const WheelHealth& h, bool fused, int32_t flags) {
  state_.x = estimator_.x();
  state_.y = estimator_.y();
  state_.psi = estimator_.psi();
  const Eigen::Vector3d v_W = estimator_.v_W();
  state_.vx = v_W.x();
  state_.vy = v_W.y();
  state_.psi_dot = v_W.z();
  state_.cmd_vx = out.wheels.v_cmd.x();
  state_.cmd_vy = out.wheels.v_cmd.y();
  state_.cmd_psi_dot = out.wheels.v_cmd.z();
  for (int i = 0; i < kPlatformWheels; ++i) {
    state_.wheel_angle[i] = h.angle[i];
    state_.wheel_speed[i] = h.speed[i];
    state_.wheel_angle_cmd[i] = out.wheels.angle[i];
    state_.wheel_speed_cmd[i] = out.wheels.speed[i];
  }
  state_.tracking_fused = fused;
  state_.flags = flags;
}

void PlatformNode::FillTarget(const CycleOutput& out) {
  const OptimalPose& t = out.target;
  const double c = std::cos(state_.psi), s = std::sin(state_.psi);
  target_.x_rel = t.x;
  target_.y_rel = t.y;
  target_.psi_rel = t.psi;
  target_.x = state_.x + c * t.x - s * t.y;
  target_.y = state_.y + s * t.x + c * t.y;
  target_.psi = WrapAngle(state_.psi + t.psi);
  target_.p_PL_eff[0] = out.p_PL_eff.x();
  target_.p_PL_eff[1] = out.p_PL_eff.y();
  target_.p_PR_eff[0] = out.p_PR_eff.x();
  target_.p_PR_eff[1] = out.p_PR_eff.y();
  target_.n_opt = t.n_opt;
  target_.strategy = static_cast<int8_t>(out.strategy_used);
  target_.flags = out.target_flags;
}

void PlatformNode::UpdateHeartbeatState(const WheelHealth& h, bool estop, bool handles_fresh,
                                        bool arm_holding, const LoopStats& stats) {
  // The most severe condition wins; the lifecycle refuses what an e-stop or a fault forbids.
  if (stats.overrun_fault) {  // latched by the loop
    life_.Fault(kStatusOverrun);
    return;
  }
  FollowEstop(estop_, estop_.reason(), &life_);
  if (estop_.latched()) return;
  if (h.bus_down) {
    life_.SafeStop(*h.bus_fault);
  } else if (wheel_latched_ && wheel_fault_blocks_release_) {
    life_.Fault(*latched_status_);  // a reported fault, or a silence that only a reset clears
  } else if (wheel_latched_) {
    life_.SafeStop(*latched_status_);
  } else if (estop) {
    return;  // holding until an enable (FollowEstop)
  } else if (!wheels_ready_) {
    life_.Deactivate(kStatusWaitWheels);
  } else if (!handles_ready_) {
    life_.Deactivate(kStatusWaitHandles);
  } else if (!handles_fresh) {
    life_.SafeStop(kStatusHandlesStale);
  } else if (arm_holding) {
    life_.SafeStop(kStatusArmHolding);
  } else {
    life_.Activate(kStatusRunning);
  }
}

void PlatformNode::Publish(double now_s, const LoopStats& stats) {
  state_pub_.Publish(state_);
  target_pub_.Publish(target_);
  int64_t stale_events = left_watch_.stale_events() + right_watch_.stale_events() +
                         tracking_watch_.stale_events();
  for (const StaleWatch& w : wheel_watch_) stale_events += w.stale_events();
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats, rx_counters(), stale_events, state_.flags);
}

}  // namespace tp
