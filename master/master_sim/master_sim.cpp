#include "master/master_sim/master_sim.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "common/config/model_config.hpp"
#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

constexpr double kHeartbeatRateHz = 10.0;
constexpr const char* kSides[2] = {"LEFT", "RIGHT"};

std::string ValidateCommand(const haptic_command_t& m) {
  if (!AllFinite(m.q_ref) || !AllFinite(m.qd_ref)) return "non-finite joint reference";
  return "";
}

void Put3(const Eigen::Vector3d& v, double out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = v[k];
}

}  // namespace

MasterSimConfig LoadMasterSimConfig(const ConfigNode& root, const Scenario& scenario,
                                    const std::string& style_override) {
  MasterSimConfig c;
  c.rate_hz = root.Get("rate_hz", c.rate_hz, Range{100, 10000});
  c.seed = static_cast<uint32_t>(root.Get<int64_t>("seed", c.seed, Range{0, 4294967295.0}));
  c.style = root.GetChoice("style", "", {"", "nominal", "unexperienced", "experienced"});
  if (!style_override.empty()) c.style = style_override;
  if (c.style.empty()) c.style = scenario.style;
  c.max_catch_up_steps = root.Get("max_catch_up_steps", c.max_catch_up_steps, Range{1, 1000});
  c.truth_rate_hz = root.Get("truth_rate_hz", c.truth_rate_hz, Range{1, 1000});
  c.command_timeout_s = root.Get("command_timeout_s", c.command_timeout_s, Range{0.001, 10});

  // The arms' model and mounting from the haptic arm's file, read by the same loaders as
  // tp-haptic-arm (the controller's own sections are its business). "" takes the built-in
  // defaults (for tests without files).
  const std::string arm_file = root.Get<std::string>("haptic_arm_file", "haptic_arm.yaml");
  const ConfigNode arm_root = arm_file.empty()
                                  ? ConfigNode::Empty()
                                  : ConfigNode::LoadFile(ResolveConfigPath(root, arm_file));
  const Vishard7Model model = LoadVishard7Model(arm_root.Child("model"));
  for (int s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "left" : "right";
    c.model[s] = model;
    c.X_PN[s] = LoadVishard7Mounting(arm_root.Child(side).Child("mounting"), side).X_PN();
  }
  c.arm_sim = LoadArmSimConfig(root.Child("arm_sim"));
  c.platform = LoadPlatformSimConfig(root.Child("platform"));
  c.operator_model = LoadOperatorConfig(root.Child("operator"), c.style);
  c.tracker = LoadTrackerSimConfig(root.Child("tracker"));
  const ConfigNode can = root.Child("can");
  c.can_backend = can.GetChoice("backend", c.can_backend, CanBackends());
  c.can_interface = can.Get<std::string>("interface", c.can_interface);
  root.CheckAllKeysUsed();
  return c;
}

MasterSim::MasterSim(Bus& bus, const MasterSimConfig& config, const Scenario& scenario,
                     double midnight_offset_s, DatagramSink sink, EstopConfig estop)
    : config_(config),
      scenario_(scenario),
      op_(config.operator_model, scenario, config.seed),
      platform_(config.platform),
      tracker_(config.tracker, config.seed + 101, midnight_offset_s),
      sink_(std::move(sink)),
      cmd_sub_left_(bus, channels::HapticCommand(kSides[0]), ValidateCommand),
      cmd_sub_right_(bus, channels::HapticCommand(kSides[1]), ValidateCommand),
      sensor_pub_left_(bus, channels::HapticSensor(kSides[0])),
      sensor_pub_right_(bus, channels::HapticSensor(kSides[1])),
      truth_pub_(bus, kMasterSimTruthChannel),
      estop_(bus, "tp-master-sim", std::move(estop)),
      heartbeat_(bus, "tp-master-sim", kHeartbeatRateHz),
      cmd_watch_{StaleWatch(config.command_timeout_s, "HAPTIC_LEFT_COMMAND"),
                 StaleWatch(config.command_timeout_s, "HAPTIC_RIGHT_COMMAND")},
      can_(MakeModuleCanBus(config.can_backend, config.can_interface, bus)) {
  life_.Configure(status_);
  heartbeat_.Report({&cmd_watch_[0], &cmd_watch_[1]});
  for (int s = 0; s < 2; ++s) {
    arms_[s] = std::make_unique<ArmSim>(config.arm_sim, config.model[s], config.seed + 11 + s);
  }
  // Put the platform in front of the operator so that the handles, where the arms start, sit
  // under the operator's hands: P faces the operator (psi_P = yaw_O + pi) and the handles'
  // midpoint meets the hands' midpoint in the floor plane.
  const Eigen::Isometry3d X_WO = op_.X_WO();
  Eigen::Vector3d m_P = Eigen::Vector3d::Zero();
  for (int s = 0; s < 2; ++s) m_P += 0.5 * (config.X_PN[s] * arms_[s]->p_NE_N());
  const Eigen::Vector3d m_W = X_WO * (0.5 * (config.operator_model.p_OLh_O + config.operator_model.p_ORh_O));
  const double psi = WrapAngle(Yaw(X_WO.linear()) + M_PI);
  const Eigen::Vector2d p = m_W.head<2>() - Eigen::Rotation2Dd(psi) * m_P.head<2>();
  platform_.SetPose(p.x(), p.y(), psi);
  UpdateHandles(0.0);

  can_out_.reserve(64);
  datagram_.resize(dtrack::kMaxDatagramBytes);
  status_.reserve(256);
  truth_msg_.scenario = scenario.name;
  truth_msg_.style = config.style;
  truth_msg_.walk_own_time_s = op_.plan().OwnTime();
}

Eigen::Isometry3d MasterSim::X_WP() const {
  return PlanarPose(platform_.x(), platform_.y(), platform_.psi());
}

void MasterSim::UpdateHandles(double dt) {
  const Eigen::Isometry3d X_WP_ = X_WP();
  for (int s = 0; s < 2; ++s) {
    const Eigen::Isometry3d X_NE = ForwardKinematics(config_.model[s], arms_[s]->q());
    r_NE_[s] = X_NE.translation();
    const Eigen::Isometry3d X_WE = X_WP_ * config_.X_PN[s] * X_NE;
    HandleState& h = handle_[s];
    if (dt > 0) {
      h.v_WE = (X_WE.translation() - h.p_WE) / dt;
      const Eigen::AngleAxisd d(X_WE.linear() * h.R_WE.transpose());
      h.w_WE = d.axis() * (d.angle() / dt);
    }
    h.p_WE = X_WE.translation();
    h.R_WE = X_WE.linear();
  }
}

void MasterSim::Step(double dt) {
  if (!(dt > 0)) return;
  t_ += dt;
  const double now = MonotonicSeconds();
  estop_.Update(now);
  ReadInputs(now);
  Move(dt);
  PublishOutputs();
}

void MasterSim::ReadInputs(double now) {
  // The latest joint command of each arm, every CAN frame to the wheel modules.
  Subscriber<haptic_command_t>* subs[2] = {&cmd_sub_left_, &cmd_sub_right_};
  for (int s = 0; s < 2; ++s) {
    Sample<haptic_command_t> cmd;
    if (subs[s]->Get(&cmd)) {
      if (cmd.msg.seq != last_cmd_seq_[s] || cmd.receive_time_s != last_cmd_receive_[s]) {
        last_cmd_seq_[s] = cmd.msg.seq;
        last_cmd_receive_[s] = cmd.receive_time_s;
        arms_[s]->ApplyCommand(cmd.msg);
      }
    }
    cmd_watch_[s].Update(now, subs[s]->Age(now));
  }
  for (int n = kCanBatch; n == kCanBatch;) {
    n = can_->Receive(can_in_.data(), kCanBatch);
    for (int k = 0; k < n; ++k) platform_.OnFrame(can_in_[k]);
  }
}

void MasterSim::Move(double dt) {
  // The operator walks and pushes; the arms and the platform move.
  op_.Step(dt, handle_[0], handle_[1], estop_.stopped());
  const Eigen::Matrix3d R_WP = X_WP().linear();
  for (int s = 0; s < 2; ++s) {
    const Eigen::Matrix3d R_NW = (R_WP * config_.X_PN[s].linear()).transpose();
    const HandWrench& w = op_.wrench(s);
    arms_[s]->SetGrip(op_.grip());
    arms_[s]->Step(dt, R_NW * w.f_W, R_NW * w.tau_W);
  }
  can_out_.clear();
  platform_.Step(dt, &can_out_);
  UpdateHandles(dt);
}

void MasterSim::PublishOutputs() {
  // Sensors every step, CAN status frames as the modules send them, tracker frames at the
  // tracker's rate, truth at its rate.
  Publisher<haptic_sensor_t>* pubs[2] = {&sensor_pub_left_, &sensor_pub_right_};
  for (int s = 0; s < 2; ++s) {
    arms_[s]->FillSensor(&sensor_msg_);
    pubs[s]->Publish(sensor_msg_);
  }
  for (const CanFrame& f : can_out_) can_->Send(f);
  if (tracker_.Due(t_)) {
    const size_t n = tracker_.MakeDatagram(t_, op_.X_WO(), op_.X_WHd(), X_WP(), datagram_.data(),
                                           datagram_.size());
    if (n == 0 || !sink_ || !sink_(datagram_.data(), n)) ++tracker_send_errors_;
  }
  if (t_ + 1e-9 >= next_truth_t_) {
    next_truth_t_ += 1.0 / config_.truth_rate_hz;
    FillTruth(&truth_msg_);
    truth_pub_.Publish(truth_msg_);
  }
}

void MasterSim::FillTruth(master_sim_truth_t* m) const {
  m->sim_time_s = t_;
  m->phase = static_cast<int8_t>(op_.phase());
  const Walker& w = op_.walker();
  m->path_s = w.s();
  m->path_length = op_.plan().length();
  m->distance_walked = w.distance();
  m->speed_scale = op_.speed_scale();
  const Eigen::Isometry3d X_WO = op_.X_WO();
  Put3(X_WO.translation(), m->p_WO);
  m->yaw_WO = w.yaw();
  Put3(op_.v_WO(), m->v_WO);
  Put3(op_.X_WHd().translation(), m->p_WHead);
  Put3(op_.p_WS(0), m->p_WSl);
  Put3(op_.p_WS(1), m->p_WSr);
  Put3(op_.p_des_W(0), m->p_WE_des_left);
  Put3(op_.p_des_W(1), m->p_WE_des_right);
  Put3(handle_[0].p_WE, m->p_WE_left);
  Put3(handle_[1].p_WE, m->p_WE_right);
  Put3(op_.wrench(0).f_W, m->f_hand_left_W);
  Put3(op_.wrench(1).f_W, m->f_hand_right_W);
  m->r_left = r_NE_[0].head<2>().norm();
  m->r_right = r_NE_[1].head<2>().norm();
  m->grip = op_.grip();
  m->platform_x = platform_.x();
  m->platform_y = platform_.y();
  m->platform_psi = platform_.psi();
  m->platform_vx = platform_.vx();
  m->platform_vy = platform_.vy();
  m->platform_psi_dot = platform_.psi_dot();
  m->tracker_frames = static_cast<int64_t>(tracker_.frames());
  m->tracker_dropped = tracker_.dropped_bodies();
  int32_t f = 0;
  if (estop_.stopped()) f |= master_sim_truth_t::FLAG_ESTOP;
  if (op_.out_of_reach(0)) f |= master_sim_truth_t::FLAG_LEFT_OUT_OF_REACH;
  if (op_.out_of_reach(1)) f |= master_sim_truth_t::FLAG_RIGHT_OUT_OF_REACH;
  if (op_.speed_scale() < 1.0 && op_.phase() == OperatorModel::Phase::kWalking)
    f |= master_sim_truth_t::FLAG_WAITING;
  if (op_.wrench(0).force_limited || op_.wrench(1).force_limited)
    f |= master_sim_truth_t::FLAG_HAND_FORCE_LIMIT;
  if (behind_steps_ > 0) f |= master_sim_truth_t::FLAG_BEHIND_REAL_TIME;
  m->flags = f;
}

RxCounters MasterSim::rx_counters() const {
  RxCounters rx = cmd_sub_left_.counters() + cmd_sub_right_.counters();
  const CanBusCounters can = can_->counters();
  rx.accepted += can.received;
  rx.lost += can.rx_lost;
  rx.rejected += can.rx_rejected + arms_[0]->rejected_commands() + arms_[1]->rejected_commands() +
                 platform_.counters().rejected();
  return rx;
}

void MasterSim::Heartbeat(double now_s, const PeriodicLoop* loop, int64_t behind_steps) {
  behind_steps_ = behind_steps;
  if (now_s < next_heartbeat_s_) return;
  next_heartbeat_s_ = now_s + 1.0 / kHeartbeatRateHz;
  char buf[256];
  const auto r = fmt::format_to_n(
      buf, sizeof(buf) - 1, "{} t={:.1f}s phase={} s={:.2f}/{:.2f}m{}{}{}", scenario_.name, t_,
      static_cast<int>(op_.phase()), op_.walker().s(), op_.plan().length(),
      estop_.stopped() ? " stopped: operator stands still" : "",
      behind_steps > 0 ? " behind real time" : "",
      tracker_send_errors_ > 0 ? " tracker send errors" : "");
  status_.assign(buf, r.out);
  FillTruth(&truth_msg_);
  if (FollowEstop(estop_, status_, &life_)) life_.Activate(status_);
  const LoopStats stats = loop ? loop->Stats() : LoopStats{};
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats, rx_counters(),
                    cmd_watch_[0].stale_events() + cmd_watch_[1].stale_events(), truth_msg_.flags);
}

void MasterSim::Shutdown(double now_s, const PeriodicLoop* loop) {
  static const std::string kStatusShutdown = "shut down: the simulated operator side stopped";
  life_.Deactivate(kStatusShutdown);  // refused while an e-stop or a hold latches: that shows
  const LoopStats stats = loop ? loop->Stats() : LoopStats{};
  heartbeat_.PublishOnNextUpdate();
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats, rx_counters(),
                    cmd_watch_[0].stale_events() + cmd_watch_[1].stale_events(), truth_msg_.flags);
}

}  // namespace tp
