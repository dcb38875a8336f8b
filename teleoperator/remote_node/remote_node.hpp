#pragma once
// tp-remote-sim's message boundary and the safety logic around any RemoteRobot
// (teleoperator/remote_model/remote_robot.hpp): the Bullet simulation, the kinematic robot, or a
// real robot's driver all speak exactly these channels. Reads REMOTE_LEFT_ARM_COMMAND,
// REMOTE_RIGHT_ARM_COMMAND, REMOTE_BASE_COMMAND and TP_ESTOP; publishes REMOTE_STATE and
// TP_HEARTBEAT. The robots themselves live in teleoperator/remote_sim (Bullet) and
// teleoperator/remote_model (the kinematic robot); this folder holds only what is common to them.
//
// Safe behaviour: an arm whose commands are older than timeouts.arm_command_s (or disabled), the
// base when its commands are older than timeouts.base_command_s (or disabled), and everything on
// e-stop (latched until a reset on TP_ESTOP) make a controlled stop: decelerate at the limits and
// hold with power kept; grips stay as they were, so a held object is not dropped.
// Staleness is measured on the clock passed to Step() (wall clock in the process, simulated time
// in lock-step tests).
#include <memory>
#include <string>

#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "teleoperator/remote_sim/remote_sim.hpp"
#include "tp/remote_arm_command_t.hpp"
#include "tp/remote_base_command_t.hpp"
#include "tp/remote_state_t.hpp"

namespace tp::remote {

// Validators of the command messages (used by the node; exposed for tests and drivers).
std::string ValidateArmCommand(const RemoteRobotModel& model, Side side, const remote_arm_command_t& m);
std::string ValidateBaseCommand(const remote_base_command_t& m);

class RemoteNode {
 public:
  // The robot the config names (MakeRemoteRobot: `backend`).
  RemoteNode(Bus& bus, const RemoteSimConfig& config, EstopConfig estop = {},
                const std::string& process = "tp-remote-sim");
  // Any robot (a driver, the kinematic robot); config gives the timeouts, rates and grasp limits.
  RemoteNode(Bus& bus, const RemoteSimConfig& config, std::unique_ptr<RemoteRobot> robot,
                EstopConfig estop = {}, const std::string& process = "tp-remote-sim");
  // One cycle: reads the latest commands, applies the safe behaviour, steps the world `steps`
  // times (more than one when the process catches up with the wall clock), publishing REMOTE_STATE
  // after each step when due, then the heartbeat. now_s: clock for staleness and heartbeat.
  void Step(double now_s, const LoopStats& loop_stats = {}, int steps = 1);

  RemoteRobot& robot() { return *robot_; }
  const remote_state_t& state_message() const { return state_; }
  int32_t flags() const { return state_.flags; }
  RxCounters rx() const;

 private:
  struct Input {
    int64_t accepted = 0;   // subscriber count seen last step
    double last_rx_s = -1e300;
  };
  bool Fresh(Input* in, int64_t accepted, double now_s, StaleWatch* watch);
  void FillState();
  void LogGraspEvents();

  std::unique_ptr<RemoteRobot> robot_;
  double grasp_max_force_n_, grasp_max_torque_nm_;  // for the slip message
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
                    status_disabled_ = "commands disabled: holding";
  Lifecycle life_;  // the heartbeat state and status
};

}  // namespace tp::remote
