#include "teleoperator/remote_node/remote_node.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

namespace tp::remote {

RemoteNodeConfig LoadRemoteNodeConfig(const ConfigNode& root, const std::vector<std::string>& backends) {
  RemoteNodeConfig c;
  c.file = root.file();
  c.backend = root.GetChoice("backend", c.backend, backends);
  const ConfigNode timeouts = root.Child("timeouts");
  c.arm_stale_s = timeouts.Get("arm_command_s", c.arm_stale_s, Range{1e-3, 10.0});
  c.base_stale_s = timeouts.Get("base_command_s", c.base_stale_s, Range{1e-3, 10.0});
  const ConfigNode publish = root.Child("publish");
  c.state_rate_hz = publish.Get("state_rate_hz", c.state_rate_hz, Range{1.0, 1e5});
  c.heartbeat_rate_hz = publish.Get("heartbeat_rate_hz", c.heartbeat_rate_hz, Range{0.1, 100.0});
  const ConfigNode loop = root.Child("loop");
  c.max_catch_up_steps = loop.Get("max_catch_up_steps", c.max_catch_up_steps, Range{1, 100});
  c.catch_up_backlog_s = loop.Get("catch_up_backlog_s", c.catch_up_backlog_s, Range{0.0, 1.0});
  for (const ConfigNode* section : {&timeouts, &publish, &loop}) section->CheckAllKeysUsed();
  return c;
}

std::string ValidateArmCommand(const RemoteRobotModel& model, Side side,
                               const remote_arm_command_t& m) {
  if (!AllFinite(m.q) || !AllFinite(m.qd) || !std::isfinite(m.grip)) return "non-finite value";
  if (m.grip < 0.0 || m.grip > 1.0) return "grip outside [0, 1]";
  const ArmKinematics& k = model.kinematics(side);
  for (int j = 0; j < kArmDofs; ++j) {
    if (m.q[j] < k.q_min[j] - 1e-6 || m.q[j] > k.q_max[j] + 1e-6)
      return "joint " + std::to_string(j + 1) + " outside its limits";
    if (std::abs(m.qd[j]) > 10.0 * k.qd_max[j])
      return "joint " + std::to_string(j + 1) + " velocity beyond 10x its limit";
  }
  return "";
}

std::string ValidateBaseCommand(const remote_base_command_t& m) {
  if (!AllFinite({m.vx, m.vy, m.psi_dot, m.x_ref, m.y_ref, m.psi_ref})) return "non-finite value";
  if (std::hypot(m.vx, m.vy) > 10.0 || std::abs(m.psi_dot) > 10.0) return "velocity out of range";
  return "";
}

RemoteNode::RemoteNode(Bus& bus, const RemoteNodeConfig& config, std::unique_ptr<RemoteRobot> robot,
                       EstopConfig estop, const std::string& process)
    : robot_(std::move(robot)),
      arm_sub_left_(bus, channels::RemoteArmCommand("LEFT"),
                    [model = robot_->model()](const remote_arm_command_t& m) {
                      return ValidateArmCommand(model, Side::kLeft, m);
                    }),
      arm_sub_right_(bus, channels::RemoteArmCommand("RIGHT"),
                     [model = robot_->model()](const remote_arm_command_t& m) {
                       return ValidateArmCommand(model, Side::kRight, m);
                     }),
      base_sub_(bus, channels::kRemoteBaseCommand, ValidateBaseCommand),
      estop_(bus, process, std::move(estop)),
      state_pub_(bus, channels::kRemoteState),
      heartbeat_(bus, process, config.heartbeat_rate_hz),
      arm_watch_{StaleWatch(config.arm_stale_s, "REMOTE_LEFT_ARM_COMMAND"),
                 StaleWatch(config.arm_stale_s, "REMOTE_RIGHT_ARM_COMMAND")},
      base_watch_(config.base_stale_s, "REMOTE_BASE_COMMAND") {
  heartbeat_.Report({&arm_watch_[0], &arm_watch_[1], &base_watch_});
  life_.Configure(status_ok_);
  publish_every_ = std::max(1, static_cast<int>(std::lround(1.0 / (config.state_rate_hz * robot_->period_s()))));
  const auto& objects = robot_->objects();
  state_.num_objects = static_cast<int32_t>(objects.size());
  state_.objects.resize(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) state_.objects[i].name = objects[i].name;
  FillState();
}

RxCounters RemoteNode::rx() const {
  return arm_sub_left_.counters() + arm_sub_right_.counters() + base_sub_.counters();
}

bool RemoteNode::Fresh(Input* in, int64_t accepted, double now_s, StaleWatch* watch) {
  if (accepted != in->accepted) {
    in->accepted = accepted;
    in->last_rx_s = now_s;
  }
  return watch->Update(now_s, now_s - in->last_rx_s);
}

void RemoteNode::Step(double now_s, const LoopStats& loop_stats, int steps) {
  estop_.Update(now_s);
  const bool estop = estop_.stopped();
  Commands c;
  CommandArms(now_s, estop, &c);
  CommandBase(now_s, estop, &c);
  int32_t flags = 0;
  if (estop) flags |= remote_state_t::FLAG_ESTOP;
  if (c.any_stale) flags |= remote_state_t::FLAG_ARM_STALE;
  if (c.base_stale) flags |= remote_state_t::FLAG_BASE_STALE;
  if (estop || c.any_stale || c.base_stale || c.any_disabled) flags |= remote_state_t::FLAG_HOLDING;
  state_.flags = flags;
  StepRobot(steps);
  UpdateLifecycle(c);
  PublishHeartbeat(now_s, loop_stats);
}

// Each arm follows its latest command while it is fresh, enabled and no e-stop latches; else it
// makes a controlled stop.
void RemoteNode::CommandArms(double now_s, bool estop, Commands* c) {
  Subscriber<remote_arm_command_t>* subs[2] = {&arm_sub_left_, &arm_sub_right_};
  for (Side s : kSides) {
    const int i = Index(s);
    const bool fresh = Fresh(&arm_in_[i], subs[i]->counters().accepted, now_s, &arm_watch_[i]);
    const bool have = subs[i]->Get(&arm_sample_);
    c->any_stale |= !fresh;
    if (estop || !fresh || !have || !arm_sample_.msg.enable) {
      c->any_disabled |= fresh && have && !arm_sample_.msg.enable;
      robot_->StopArm(s);
      continue;
    }
    ArmCommand command;
    for (int j = 0; j < kArmDofs; ++j) {
      command.q[j] = arm_sample_.msg.q[j];
      command.qd[j] = arm_sample_.msg.qd[j];
    }
    command.grip = arm_sample_.msg.grip;
    robot_->CommandArm(s, command);
  }
}

void RemoteNode::CommandBase(double now_s, bool estop, Commands* c) {
  const bool fresh = Fresh(&base_in_, base_sub_.counters().accepted, now_s, &base_watch_);
  const bool have = base_sub_.Get(&base_sample_);
  c->base_stale = !fresh;
  if (estop || !fresh || !have || !base_sample_.msg.enable) {
    c->any_disabled |= fresh && have && !base_sample_.msg.enable;
    robot_->StopBase();
  } else {
    robot_->CommandBase(PlanarVelocity{base_sample_.msg.vx, base_sample_.msg.vy, base_sample_.msg.psi_dot});
  }
}

// `steps` robot periods, each state published when due (also when catching up).
void RemoteNode::StepRobot(int steps) {
  for (int i = 0; i < steps; ++i) {
    robot_->Step();
    ++steps_;
    LogGraspEvents();
    if (steps_ % publish_every_ == 0) {
      FillState();
      state_pub_.Publish(state_);
    }
  }
}

// The most severe cause first: the e-stop, stale arm commands, stale base commands.
void RemoteNode::UpdateLifecycle(const Commands& c) {
  if (!FollowEstop(estop_, estop_.reason(), &life_)) return;
  if (c.any_stale) {
    life_.SafeStop(status_arm_stale_);
  } else if (c.base_stale) {
    life_.SafeStop(status_base_stale_);
  } else {
    life_.Activate(c.any_disabled ? status_disabled_ : status_ok_);
  }
}

void RemoteNode::PublishHeartbeat(double now_s, const LoopStats& loop_stats, bool now) {
  if (now) heartbeat_.PublishOnNextUpdate();
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), loop_stats, rx(),
                    arm_watch_[0].stale_events() + arm_watch_[1].stale_events() + base_watch_.stale_events(),
                    state_.flags);
}

void RemoteNode::Shutdown(double now_s, const LoopStats& loop_stats, double max_s) {
  for (Side s : kSides) robot_->StopArm(s);
  robot_->StopBase();
  state_.flags |= remote_state_t::FLAG_HOLDING;
  auto at_rest = [&] {
    bool rest = robot_->base().v_ref.vx == 0 && robot_->base().v_ref.vy == 0 && robot_->base().v_ref.psi_dot == 0;
    for (Side s : kSides) rest = rest && robot_->arm(s).qd_ref.isZero();
    return rest;
  };
  const int max_steps = static_cast<int>(std::ceil(max_s / robot_->period_s()));
  for (int i = 0; i < max_steps && !at_rest(); ++i) StepRobot(1);
  FillState();
  state_pub_.Publish(state_);
  life_.Deactivate(status_shutdown_);  // refused while an e-stop or a fault latches: that shows
  PublishHeartbeat(now_s, loop_stats, true);
}

void RemoteNode::FillState() {
  const BaseState& b = robot_->base();
  state_.sim_time_s = robot_->time();
  state_.base_x = b.x;
  state_.base_y = b.y;
  state_.base_psi = b.psi;
  state_.base_vx = b.vx;
  state_.base_vy = b.vy;
  state_.base_psi_dot = b.psi_dot;
  for (Side s : kSides) {
    const ArmState& a = robot_->arm(s);
    double* q = s == Side::kLeft ? state_.q_left : state_.q_right;
    double* qd = s == Side::kLeft ? state_.qd_left : state_.qd_right;
    double* p = s == Side::kLeft ? state_.p_WH_left : state_.p_WH_right;
    double* w = s == Side::kLeft ? state_.wrench_left : state_.wrench_right;
    for (int j = 0; j < kArmDofs; ++j) {
      q[j] = a.q[j];
      qd[j] = a.qd[j];
    }
    for (int j = 0; j < 3; ++j) p[j] = a.X_WH.translation()[j];
    for (int j = 0; j < 6; ++j) w[j] = a.wrench_W[j];
    (s == Side::kLeft ? state_.grasp_left : state_.grasp_right) = a.grasped >= 0;
  }
  const auto& objects = robot_->objects();
  for (size_t i = 0; i < objects.size(); ++i) {
    remote_object_t& o = state_.objects[i];
    const Eigen::Vector3d p = objects[i].X_WO.translation();
    const Eigen::Quaterniond q(objects[i].X_WO.linear());
    for (int j = 0; j < 3; ++j) o.p[j] = p[j];
    o.quat[0] = q.w();
    o.quat[1] = q.x();
    o.quat[2] = q.y();
    o.quat[3] = q.z();
  }
}

void RemoteNode::LogGraspEvents() {
  const int64_t slips = robot_->slip_events();
  for (Side s : kSides) {
    const int i = Index(s);
    const ArmState& a = robot_->arm(s);
    if (a.grasped != grasped_[i]) {
      if (a.grasped >= 0) {
        spdlog::info("tp-remote-sim: {} hand grasped '{}'", SideName(s), robot_->objects()[a.grasped].name);
      } else if (slips > slips_seen_) {
        spdlog::warn("tp-remote-sim: '{}' slipped out of the {} hand (grip force {:.0f} N, torque {:.1f} N m "
                     "beyond the robot's grip limits)",
                     robot_->objects()[grasped_[i]].name, SideName(s), a.slip_wrench_W.head<3>().norm(),
                     a.slip_wrench_W.tail<3>().norm());
      } else {
        spdlog::info("tp-remote-sim: {} hand released '{}' (grip {:.2f})", SideName(s),
                     robot_->objects()[grasped_[i]].name, a.grip);
      }
      grasped_[i] = a.grasped;
    }
  }
  slips_seen_ = slips;
}

}  // namespace tp::remote
