#pragma once
// A recorded session decoded into time series: what tp-report evaluates.
//
// Input is an LCM event log (written by `tp-log record`, lcm-logger or lcm::LogFile) or a session
// folder holding one (`log.lcm`, else the only `*.lcm`) and optionally `manifest.yaml`. Every message
// is decoded with the generated tp types and validated (finite, in range); rejected messages are
// counted per channel and never used. Sample times are the messages' own `utime` (publisher clock),
// in seconds since the first event of the log, so streams from different processes align.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tp/haptic_state_t.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/master_sim_truth_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/platform_target_t.hpp"
#include "tp/remote_arm_command_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/tracking_operator_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp::report {

enum Arm { kLeft = 0, kRight = 1 };
inline const char* ArmName(int arm) { return arm == kLeft ? "left" : "right"; }

struct TorsoSample {
  double t = 0;            // [s] since the session start
  Eigen::Vector3d p_WT = Eigen::Vector3d::Zero();    // torso position in W [m]
  double yaw = 0;          // torso heading in W [rad]
};

struct PlatformSample {
  double t = 0;
  double x = 0, y = 0, psi = 0;  // X_WP [m, m, rad]
  double vx = 0, vy = 0;         // velocity of P in W [m/s]
  bool fused = true;             // tracking_fused: the estimate took in a fresh tracked pose
  double psi_dot = 0;            // yaw rate [rad/s]
  int32_t flags = 0;             // platform_state_t::FLAG_*
};

struct TargetSample {
  double t = 0;
  double x = 0, y = 0, psi = 0;  // optimal platform pose in W
  int strategy = 0;              // platform_target_t::MANIPULABILITY or ARM_WORKSPACE
};

struct HandleSample {
  double t = 0;
  Eigen::Vector3d p_NE_N = Eigen::Vector3d::Zero();      // handle in the arm base frame [m]
  Eigen::Vector3d p_WE_W = Eigen::Vector3d::Zero();      // handle in W [m]
  Eigen::Vector3d p_PN_P = Eigen::Vector3d::Zero();      // arm base in P [m]
  double manipulability = 0;   // eq. (16) smallest singular value [m/s]
  double r_opt = 0;            // [m], 0 when the publisher did not fill it
  int32_t flags = 0;           // haptic_state_t::FLAG_*
};

struct ObjectPose {
  std::string name;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // position in W' [m]
  double yaw = 0;              // heading in W' [rad]
};

using JointVector = Eigen::Matrix<double, 7, 1>;

struct RemoteSample {
  double t = 0;
  double sim_time_s = 0;       // the simulation's (or robot's) own time [s]
  double base_x = 0, base_y = 0, base_psi = 0;  // X_W'B
  std::array<Eigen::Vector3d, 2> p_WH{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // hands in W' [m], [left, right]
  std::array<Eigen::Vector3d, 2> f_W{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};   // force each hand exerts, in W' [N]
  std::array<JointVector, 2> q{JointVector::Zero(), JointVector::Zero()};  // measured joints
  std::array<bool, 2> grasp{false, false};
  std::vector<ObjectPose> objects;
};

// REMOTE_<S>_ARM_COMMAND: what tp-teleop-arm asked of one remote arm.
struct ArmCommandSample {
  double t = 0;
  JointVector q = JointVector::Zero();  // joint references
  double grip = 0;                      // 0 open .. 1 closed
  bool enable = false;
};

// MASTER_SIM_TRUTH (only in simulated sessions): the operator model's own record.
struct TruthSample {
  double t = 0;
  int phase = 0;                 // master_sim_truth_t::SETTLING .. DONE
  double walk_own_time_s = 0;    // the walk's duration when the operator never waits [s]
  bool waiting = false;          // FLAG_WAITING: the operator slows or stops for the handles
};

// One side's passivity ledger of one arm's channel (common/tdpa), as its message carries it:
// HAPTIC_<S>_STATE for the operator side, REMOTE_<S>_WRENCH for the remote side. Cumulative sums
// since the publishing process started, summed over the 6 axes of W [J].
struct EnergySample {
  double t = 0;
  double in_J = 0;           // energy this side put into the channel
  double out_J = 0;          // energy the channel delivered at this side
  double dissipated_J = 0;   // energy this side's passivity controller removed
  double drift_m = 0;        // remote side: |commanded hand - received handle| [m]; 0 on the operator side
};

// Per-channel decode/validation counters.
struct ChannelCount {
  int64_t accepted = 0;
  int64_t rejected = 0;
  std::string last_reject_reason;
};

struct Session {
  std::string log_path;       // the .lcm file read (the first part of a log in parts: log.lcm, log.001.lcm, ...)
  std::string folder;         // the session folder ("" for a bare log)
  std::string manifest_strategy;  // from manifest.yaml (key `strategy`), "" if absent
  std::string manifest_scenario;  // from manifest.yaml (key `scenario`), "" if absent
  int64_t start_utime = 0;    // timestamp of the first log event [us]
  double log_duration_s = 0;  // last minus first event timestamp [s]
  int64_t events = 0;         // events read
  bool truncated = false;     // the log ended in a partial event (e.g. recorder killed)

  std::vector<TorsoSample> torso;
  std::vector<PlatformSample> platform;
  std::vector<TargetSample> target;
  std::array<std::vector<HandleSample>, 2> handle;
  std::vector<RemoteSample> remote;
  std::array<std::vector<ArmCommandSample>, 2> arm_command;
  std::vector<TruthSample> truth;
  // Passivity ledgers per arm, of the whole log (ActivePart keeps them whole).
  std::array<std::vector<EnergySample>, 2> operator_energy, remote_energy;
  std::map<std::string, heartbeat_t> last_heartbeat;  // by process name, the last one in the log
  std::map<std::string, ChannelCount> channels;       // every channel this reader decodes
};

// Validators (empty string: accept, else the reason). Shared by the log reader and the live view.
std::string ValidateTrackingOperator(const tracking_operator_t& m);
std::string ValidatePlatformState(const platform_state_t& m);
std::string ValidatePlatformTarget(const platform_target_t& m);
std::string ValidateHapticState(const haptic_state_t& m);
std::string ValidateRemoteState(const remote_state_t& m);
std::string ValidateHeartbeat(const heartbeat_t& m);
std::string ValidateWrench(const wrench_t& m);
std::string ValidateArmCommand(const remote_arm_command_t& m);
std::string ValidateTruth(const master_sim_truth_t& m);

// Conversions from messages to samples (t in seconds relative to start_utime).
TorsoSample ToSample(const tracking_operator_t& m, int64_t start_utime);
PlatformSample ToSample(const platform_state_t& m, int64_t start_utime);
TargetSample ToSample(const platform_target_t& m, int64_t start_utime);
HandleSample ToSample(const haptic_state_t& m, int64_t start_utime);
RemoteSample ToSample(const remote_state_t& m, int64_t start_utime);
ArmCommandSample ToSample(const remote_arm_command_t& m, int64_t start_utime);
TruthSample ToSample(const master_sim_truth_t& m, int64_t start_utime);
EnergySample ToEnergySample(const haptic_state_t& m, int64_t start_utime);
EnergySample ToEnergySample(const wrench_t& m, int64_t start_utime);

// Finds the log inside a session folder (log.lcm, else the single *.lcm), or returns `path` if it is a
// file. Throws std::runtime_error naming the path when there is none or several candidates.
std::string FindLogFile(const std::string& path);

// Reads and decodes a session folder or a bare log. Throws std::runtime_error when the file cannot
// be opened or holds no event.
Session LoadSession(const std::string& path);

}  // namespace tp::report
