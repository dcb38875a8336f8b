#pragma once
// The teleoperator-side controllers (paper Sec. 2, Fig. 1): the remote arms follow the operator's
// handles, the remote base mirrors the operator platform, and the remote contact wrenches go back to
// the haptic arms. Both controllers speak only LCM channels, so they drive tp-remote-sim or a real
// robot driver alike.
//
// Frames: W is the operator room, W' the remote world. X_W'W (site offset, planar) maps operator
// poses into the remote world; identity when both rooms coincide (loopback).
//
// tp-teleop-arm --side S: HAPTIC_<S>_STATE (handle pose in W) -> X_W'E -> hand target in the arm
// base A through the measured remote base pose (REMOTE_STATE) -> the paper's inverse function
// (teleoperator/remote_model) -> joint references shaped within the joint speed and acceleration
// limits -> REMOTE_<S>_ARM_COMMAND. REMOTE_STATE's wrist wrench (hand on environment, W') is
// rotated to W, low-pass filtered and published as REMOTE_<S>_WRENCH.
//
// tp-teleop-base: PLATFORM_STATE (X_WP, velocity) -> X_W'P -> REMOTE_BASE_COMMAND: the platform's
// velocity as feed-forward plus a P term on the pose error of the measured base, within the base's
// speed and acceleration limits.
//
// Passivity (common/tdpa, remote side, admittance type): the hand target moves by the received
// handle displacement (W), shortened per axis where its work against the fed-back wrench would
// exceed the energy the operator side put into the channel (HAPTIC_<S>_STATE energy_in_J); the
// shortfall is a drift of the target from the handle that returns when the channel's energy
// allows. This side's energies go back in REMOTE_<S>_WRENCH.
//
// Bounded age: a handle state certainly older than handle_max_age_s (its utime, the bridge's
// clock offset estimate and the local wall clock) makes the arm hold like a stale one.
//
// Safe behaviour: stale inputs (handle state older than handle_stale_s, platform state older than
// platform_stale_s, remote state older than remote_stale_s), a latched e-stop, or a handle in its
// hold state send enable = false: the robot decelerates at its limits and holds with power kept. On
// resume the references restart from the measured configuration (no jump).
#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "common/config/config.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "common/tdpa/tdpa.hpp"
#include "teleoperator/remote_model/robot_model.hpp"
#include "teleoperator/teleop/grasp.hpp"
#include "tp/bridge_stats_t.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/remote_arm_command_t.hpp"
#include "tp/remote_base_command_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp::teleop {

// Planar map from the operator room W to the remote world W'.
struct SiteOffset {
  double x = 0, y = 0, psi = 0;  // X_W'W [m, m, rad]
  Eigen::Isometry3d X_RW() const;  // R = W'
};

// Contact force limit of the remote hand: beyond force_limit_n of wrist force the hand target
// yields along the force (an integral force limiter: the offset grows at rate_mps_per_n per newton
// of excess, so the hand settles where the force equals the limit), at most max_offset_m from the
// handle, and returns to the handle with time constant return_time_s once the force is below the
// limit. It bounds the squeeze of two hands on a held object and the push on an obstacle whatever
// the operator's handles do (a lagging platform that pulls the handles apart, an oscillating grip
// loop), and bounds nothing else: below the limit the hand follows the handle exactly.
// force_limit_n = 0 turns it off.
struct ContactYieldConfig {
  double force_limit_n = 150.0;
  double rate_mps_per_n = 0.002;
  double max_offset_m = 0.1;
  double return_time_s = 1.0;
};

// One cycle of the contact force limiter: f is the wrench force the hand exerts on its
// environment (W), *offset the hand target's offset from the handle (W), updated in place.
// Returns true while the force exceeds the limit (the hand is yielding).
bool UpdateContactYield(const ContactYieldConfig& c, const Eigen::Vector3d& f, double dt_s,
                        Eigen::Vector3d* offset);

struct TeleopArmConfig {
  remote::RemoteRobotModel robot;
  SiteOffset site;
  double rate_hz = 1000.0;
  // "timer": cycles at rate_hz; "input": a cycle starts as a handle state or a remote state
  // arrives (the command goes out when a handle state was new, the wrench when a remote state
  // was), at most 2 / rate_hz apart.
  std::string clock = "input";
  double handle_stale_s = 0.02;     // HAPTIC_<S>_STATE older than this: hold
  // HAPTIC_<S>_STATE whose age exceeds this: hold. The age counts from the handle's utime (the
  // operator site's clock) through the clock offset the site's tp-bridge estimates
  // (TP_BRIDGE_STATS clock_offset_ms, less its uncertainty: only a state certainly older holds);
  // without a bridge (one host or one LAN) there is no offset estimate and no check.
  double handle_max_age_s = 1.0;
  double remote_stale_s = 0.05;     // REMOTE_STATE older than this: hold, feedback invalid
  double wrench_cutoff_hz = 40.0;   // first-order low-pass on the fed-back wrist wrench
  double wrench_force_max_n = 400;  // fed-back force bound (norm) [N]
  double wrench_torque_max_nm = 40; // fed-back torque bound (norm) [N m]
  double velocity_scale = 1.0;      // fraction of the joint speed/acceleration limits used (0, 1]
  // The joint references follow the hand target moving with the handle's velocity (its twist in
  // HAPTIC_<S>_STATE, less the motion of the arm's mounting on the remote base) instead of as a
  // target at rest, which they reach by braking onto it: no lag growing with the speed.
  bool velocity_feedforward = true;
  // Scale of the fed-back wrench (force feedback gain, 0..1]. The operator's admittance with its
  // damping b against an environment of stiffness K through the loop delay T stays passive for
  // roughly K * gain < 2 b / T; a gain below 1 trades transparency for that margin.
  double force_feedback_gain = 0.25;
  ContactYieldConfig yield;
  // The hand follows the handle in the world (X_W'W X_WE), but never farther than this from where
  // the handle is on the platform mapped onto the measured remote base (X_W'B X_PE, B = P): a remote
  // base lagging the platform (its acceleration bounds, a simulation behind real time) carries the
  // hands along instead of stretching the arms across the base. 0: world only. [m]
  double base_lag_max_m = 0.15;
  bool passivity = true;            // false: the energies are observed only
  tdpa::DriftConfig drift;
  GraspForceConfig grasp;           // bimanual internal force control (grasp.hpp)
};

struct TeleopBaseConfig {
  remote::RemoteRobotModel robot;
  SiteOffset site;
  double rate_hz = 200.0;
  double platform_stale_s = 0.1;
  // PLATFORM_STATE certainly older than this (through the bridge's clock offset, as
  // TeleopArmConfig::handle_max_age_s): the base stops; no check without a bridge.
  double platform_max_age_s = 1.0;
  double remote_stale_s = 0.1;
  double gain_translation = 2.0;  // [1/s]
  double gain_rotation = 2.0;     // [1/s]
  remote::PlanarLimits limits;    // default: the robot's base limits
};

// Loaders (config/teleop_arm.yaml, config/teleop_base.yaml); unknown keys and bad values throw
// ConfigError naming file and key.
TeleopArmConfig LoadTeleopArmConfig(const ConfigNode& root);
TeleopBaseConfig LoadTeleopBaseConfig(const ConfigNode& root);

std::string ValidateHapticState(const haptic_state_t& m);
std::string ValidatePlatformState(const platform_state_t& m);
std::string ValidateRemoteState(const remote_state_t& m);

// Flags in the heartbeat of tp-teleop-arm.
// The age of messages from the other site [s] from their utime and the site's tp-bridge estimate of
// the other site's clock (TP_BRIDGE_STATS): its lower bound (estimate less uncertainty), so a bound
// on it holds only what is certainly too old. NaN without an estimate (no bridge: one host or one
// LAN), or when the last TP_BRIDGE_STATS is older than 5 s.
class RemoteClock {
 public:
  explicit RemoteClock(Bus& bus);
  // Reads the latest TP_BRIDGE_STATS; call once per cycle before Age().
  void Update(double now_s, int64_t now_utime);
  double Age(int64_t peer_utime) const;

 private:
  Subscriber<bridge_stats_t> sub_;
  Sample<bridge_stats_t> stats_{};
  bool valid_ = false;
  int64_t now_utime_ = 0;
};

enum TeleopArmFlag : int32_t {
  kArmHandleStale = 1,
  kArmRemoteStale = 2,
  kArmEstop = 4,
  kArmHolding = 8,       // the handle is in its hold state (haptic FLAG_HOLDING / FLAG_ESTOP)
  kArmIkClamped = 16,    // the target was outside the remote arm's workspace or joint limits
  kArmWristSingular = 32,
  kArmWrenchLimited = 64,
  kArmContactYielding = 128,  // the wrist force exceeds the contact force limit: the hand yields
  kArmBaseLagClamped = 256,   // the world target was more than base_lag_max_m off the base-relative one
  kArmPassivity = 512,        // the passivity controller shortened the commanded motion this cycle
  kArmHandleTooOld = 1024,    // the handle state is older than handle_max_age_s (bounded age)
  kArmGraspHolding = 2048,    // both hands hold the object: the internal force is controlled
  kArmGraspReleasing = 4096,  // the operator opened: the object is unloaded before the grip opens
  kArmGraspClamped = 8192,    // the operator's squeeze asked for more (or less) than the grip's bounds
};

class TeleopArmNode {
 public:
  TeleopArmNode(Bus& bus, const TeleopArmConfig& config, remote::Side side, EstopConfig estop = {});
  // One cycle at monotonic time now_s with step dt_s (now_utime: the wall clock [us], 0: read it).
  // With clock "input" the command is published when the handle state is new (or a period passed
  // without one) and the wrench when the remote state is new (likewise); with "timer" both every
  // cycle.
  void Step(double now_s, double dt_s, const LoopStats& stats = {}, int64_t now_utime = 0);
  // Sends enable = false once (on shutdown).
  void SendHold();
  // A clean shutdown (SIGINT, SIGTERM): SendHold, Deactivate, the heartbeat published at once.
  void Shutdown(double now_s, const LoopStats& stats = {});
  const Lifecycle& lifecycle() const { return life_; }

  const remote_arm_command_t& command() const { return cmd_; }
  const wrench_t& wrench() const { return wrench_; }
  int32_t flags() const { return flags_; }
  bool engaged() const { return engaged_; }
  const Eigen::Vector3d& yield_offset() const { return yield_offset_; }  // hand target - handle (W)
  const std::string& status() const { return status_; }
  const GraspForceControl& grasp() const { return grasp_; }
  const tdpa::Ledger& passivity() const { return tdpa_ledger_; }
  const tdpa::Axes& drift() const { return tdpa_drift_; }  // hand target - handle pose (W)
  // Age of the latest handle state from its utime and the bridge's clock offset [s] (its lower
  // bound: estimate less uncertainty); NaN without an offset estimate.
  double handle_age_s() const { return handle_age_s_; }

 private:
  // What a cycle read: the inputs' freshness and the reasons to hold.
  struct CycleInputs {
    bool have_handle = false, have_remote = false, handle_fresh = false, remote_fresh = false;
    bool other_fresh = false;  // the other arm's handle state (for the grasp force)
    bool estop = false, handle_holding = false, handle_too_old = false;
    bool follow = false;       // the hand follows the handle this cycle
  };
  // The stages of Step(), in order.
  CycleInputs ReadInputs(double now_s, int64_t now_utime);      // subscriptions, watches, flags
  void StepGrasp(const CycleInputs& in, double dt_s);           // the internal force offset
  void FollowHandle(double dt_s);                                // target, IK, shaped references
  // Joint velocities that move the hand at q with the handle relative to the arm's mounting
  // (zero where the passivity controller, the base-lag bound or the IK's clamps changed the
  // target this cycle).
  remote::ArmVector TargetJointVelocity(const Eigen::Isometry3d& X_AH, const remote::ArmVector& q) const;
  void Hold(const CycleInputs& in);                              // references at the measured joints
  void PublishCommand(const CycleInputs& in, double now_s);      // REMOTE_<S>_ARM_COMMAND
  void FeedBack(const CycleInputs& in, double dt_s, double now_s);  // REMOTE_<S>_WRENCH
  // The hand target X_AH: the handle through the passivity drift, the base-lag bound, the contact
  // yield and the grasp force offsets.
  Eigen::Isometry3d HandTarget(double dt_s);
  // The handle pose X_WE with the passivity drift applied; updates the channel's ledger.
  Eigen::Isometry3d PassiveTarget(const Eigen::Isometry3d& X_WE, double dt_s);

  TeleopArmConfig c_;
  remote::Side side_;
  Subscriber<haptic_state_t> handle_sub_;
  Subscriber<haptic_state_t> other_handle_sub_;  // the other arm's handle (the operator's squeeze)
  Subscriber<remote_state_t> remote_sub_;
  RemoteClock clock_;
  EstopGuard estop_;
  Publisher<remote_arm_command_t> cmd_pub_;
  Publisher<wrench_t> wrench_pub_;
  HeartbeatPublisher heartbeat_;
  StaleWatch handle_watch_, remote_watch_;
  Sample<haptic_state_t> handle_{};
  Sample<haptic_state_t> other_handle_{};
  Sample<remote_state_t> remote_{};
  double handle_age_s_ = NAN;
  GraspForceControl grasp_;
  std::string status_too_old_;
  remote_arm_command_t cmd_{};
  wrench_t wrench_{};
  remote::ArmVector q_ref_ = remote::ArmVector::Zero(), qd_ref_ = remote::ArmVector::Zero();
  Eigen::Matrix<double, 6, 1> wrench_filtered_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d yield_offset_ = Eigen::Vector3d::Zero();
  tdpa::PeerEnergy tdpa_peer_;
  tdpa::Ledger tdpa_ledger_;
  tdpa::Axes tdpa_drift_ = tdpa::Axes::Zero();
  bool tdpa_have_pose_ = false;
  Eigen::Isometry3d tdpa_X_WE_ = Eigen::Isometry3d::Identity();  // the handle pose of the last cycle
  bool engaged_ = false;   // references are following the handle
  bool have_wrench_ = false;
  // Input-clocked: what was last sent, so each output goes out once per new input of its own.
  double sent_handle_t_ = NAN, sent_remote_t_ = NAN, sent_cmd_s_ = -INFINITY, sent_wrench_s_ = -INFINITY;
  int32_t flags_ = 0;
  std::string status_;
  Lifecycle life_;  // the heartbeat state; its reason is status_
};

enum TeleopBaseFlag : int32_t {
  kBasePlatformStale = 1,
  kBaseRemoteStale = 2,
  kBaseEstop = 4,
  kBaseSpeedLimited = 8,
  kBaseAccelLimited = 16,
  kBasePlatformTooOld = 32,  // the platform state is older than platform_max_age_s (bounded age)
};

class TeleopBaseNode {
 public:
  TeleopBaseNode(Bus& bus, const TeleopBaseConfig& config, EstopConfig estop = {});
  // now_utime: the wall clock [us], 0: read it.
  void Step(double now_s, double dt_s, const LoopStats& stats = {}, int64_t now_utime = 0);
  void SendHold();
  // A clean shutdown (SIGINT, SIGTERM): SendHold, Deactivate, the heartbeat published at once.
  void Shutdown(double now_s, const LoopStats& stats = {});
  const Lifecycle& lifecycle() const { return life_; }

  const remote_base_command_t& command() const { return cmd_; }
  int32_t flags() const { return flags_; }
  const std::string& status() const { return status_; }

 private:
  // What a cycle read: the inputs' freshness and the reasons to stop.
  struct CycleInputs {
    bool platform_fresh = false, remote_fresh = false, estop = false, too_old = false;
    bool follow = false;  // the remote base follows the platform this cycle
  };
  // The stages of Step(), in order.
  CycleInputs ReadInputs(double now_s, int64_t now_utime);  // subscriptions, watches, flags
  remote::PlanarVelocity FollowPlatform();  // the velocity that tracks the platform; references
  // REMOTE_BASE_COMMAND: the desired velocity within the limits, zero while not following.
  void PublishCommand(const CycleInputs& in, const remote::PlanarVelocity& desired, double dt_s);

  TeleopBaseConfig c_;
  Subscriber<platform_state_t> platform_sub_;
  Subscriber<remote_state_t> remote_sub_;
  RemoteClock clock_;
  EstopGuard estop_;
  Publisher<remote_base_command_t> cmd_pub_;
  HeartbeatPublisher heartbeat_;
  StaleWatch platform_watch_, remote_watch_;
  Sample<platform_state_t> platform_{};
  Sample<remote_state_t> remote_{};
  remote_base_command_t cmd_{};
  remote::PlanarVelocity v_{};
  int32_t flags_ = 0;
  std::string status_;
  Lifecycle life_;  // the heartbeat state; its reason is status_
};

}  // namespace tp::teleop
