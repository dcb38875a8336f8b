#pragma once
// tp-remote-sim's message boundary and the safety logic around any RemoteRobot
// (teleoperator/remote_model/remote_robot.hpp): the Bullet simulation, the kinematic robot, or a
// real robot's driver all speak exactly these channels. Reads REMOTE_LEFT_ARM_COMMAND,
// REMOTE_RIGHT_ARM_COMMAND, REMOTE_BASE_COMMAND and TP_ESTOP; publishes REMOTE_STATE and
// TP_HEARTBEAT. The robots themselves live in teleoperator/remote_sim (Bullet) and
// teleoperator/remote_model (the kinematic robot), the table that picks one in
// teleoperator/remote_app; this folder holds only what is common to them and knows none of them.
//
// Safe behaviour: an arm whose commands are older than timeouts.arm_command_s (or disabled), the
// base when its commands are older than timeouts.base_command_s (or disabled), and everything on
// e-stop (latched until a reset on TP_ESTOP), and a shutdown (Shutdown) make a controlled stop: decelerate at the limits and
// hold with power kept; grips stay as they were, so a held object is not dropped.
// Staleness is measured on the clock passed to Step() (wall clock in the process, simulated time
// in lock-step tests).
#include <memory>
#include <string>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "common/config/config.hpp"
#include "teleoperator/remote_model/remote_robot.hpp"
#include "tp/remote_arm_command_t.hpp"
#include "tp/remote_base_command_t.hpp"
#include "tp/remote_state_t.hpp"

namespace tp::remote {

// The node's own settings, whatever the robot: keys `backend`, `timeouts`, `publish` and `loop` of
// config/remote_sim.yaml.
struct RemoteNodeConfig {
  std::string file;                 // the file it was loaded from ("" for defaults)
  std::string backend = "bullet";   // the robot: a name of the backend table (remote_app)
  double arm_stale_s = 0.02;        // timeouts.arm_command_s
  double base_stale_s = 0.1;        // timeouts.base_command_s
  double state_rate_hz = 1000.0;    // publish.state_rate_hz (at most one per robot period)
  double heartbeat_rate_hz = 10.0;  // publish.heartbeat_rate_hz
  // loop.max_catch_up_steps: robot periods per loop cycle at most when the process woke late
  // (tp-remote-sim follows the wall clock in fixed steps; a longer stall is not caught up).
  int max_catch_up_steps = 2;
  // loop.catch_up_backlog_s: how much of a longer stall stays owed and is caught up over the next
  // cycles (max_catch_up_steps at a time) [s]; beyond it the simulation gives up the steps and
  // runs late. 0: every step beyond max_catch_up_steps is given up (in the demo that left the
  // worst second at 0.32-1.00 of real time, with it at 0.98-1.00: docs/demo_history.md).
  double catch_up_backlog_s = 0.1;
};

// Reads the node's keys of `root` (the others are left to the world and the backends); `backends`
// are the names `backend` may take. Throws ConfigError naming file, key, value and the choices.
RemoteNodeConfig LoadRemoteNodeConfig(const ConfigNode& root, const std::vector<std::string>& backends);

// Validators of the command messages (used by the node; exposed for tests and drivers).
std::string ValidateArmCommand(const RemoteRobotModel& model, Side side, const remote_arm_command_t& m);
std::string ValidateBaseCommand(const remote_base_command_t& m);

class RemoteNode {
 public:
  // Any robot (the simulation, the kinematic robot, a driver); config gives the timeouts and rates.
  RemoteNode(Bus& bus, const RemoteNodeConfig& config, std::unique_ptr<RemoteRobot> robot,
             EstopConfig estop = {}, const std::string& process = "tp-remote-sim");
  // One cycle: reads the latest commands, applies the safe behaviour, steps the world `steps`
  // times (more than one when the process catches up with the wall clock), publishing REMOTE_STATE
  // after each step when due, then the heartbeat. now_s: clock for staleness and heartbeat.
  void Step(double now_s, const LoopStats& loop_stats = {}, int steps = 1);
  // A clean shutdown (SIGINT, SIGTERM): a controlled stop of both arms and the base, stepped until
  // they are at rest (at most max_s of the robot's time), then Deactivate, so the last
  // REMOTE_STATE and heartbeat (published now) say so. Nothing moves after; call Step no more.
  void Shutdown(double now_s, const LoopStats& loop_stats = {}, double max_s = 2.0);

  RemoteRobot& robot() { return *robot_; }
  const Lifecycle& lifecycle() const { return life_; }
  const remote_state_t& state_message() const { return state_; }
  int32_t flags() const { return state_.flags; }
  RxCounters rx() const;

 private:
  struct Input {
    int64_t accepted = 0;   // subscriber count seen last step
    double last_rx_s = -1e300;
  };
  bool Fresh(Input* in, int64_t accepted, double now_s, StaleWatch* watch);
  // The stages of Step, in order.
  struct Commands {
    bool any_stale = false, base_stale = false, any_disabled = false;
  };
  void CommandArms(double now_s, bool estop, Commands* c);
  void CommandBase(double now_s, bool estop, Commands* c);
  void StepRobot(int steps);
  void UpdateLifecycle(const Commands& c);
  void PublishHeartbeat(double now_s, const LoopStats& loop_stats, bool now = false);
  void FillState();
  void LogGraspEvents();

  std::unique_ptr<RemoteRobot> robot_;
  Subscriber<remote_arm_command_t> arm_sub_left_, arm_sub_right_;
  Subscriber<remote_base_command_t> base_sub_;
  EstopGuard estop_;
  Publisher<remote_state_t> state_pub_;
  HeartbeatPublisher heartbeat_;
  remote_state_t state_{};
  Sample<remote_arm_command_t> arm_sample_{};
  Sample<remote_base_command_t> base_sample_{};
  Input arm_in_[2], base_in_;
  StaleWatch arm_watch_[2], base_watch_;
  int publish_every_ = 1;
  int64_t steps_ = 0;
  // Grasp events are logged (who holds what, and why a grasp ended).
  int grasped_[2] = {-1, -1};
  int64_t slips_seen_ = 0;
  const std::string status_ok_ = "", 
                    status_arm_stale_ = "arm commands stale: arms stopped and holding",
                    status_base_stale_ = "base commands stale: base stopped and holding",
                    status_disabled_ = "commands disabled: holding",
                    status_shutdown_ = "shut down: stopped and holding";
  Lifecycle life_;  // the heartbeat state and status
};

}  // namespace tp::remote
