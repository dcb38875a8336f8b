#pragma once
// How faithfully the remote robot follows the operator, and whether the operator waits for the
// machine: the hand error split by source, the simulation's real-time factor, the grasp (slips and
// squeeze force), the platform's stops while the operator walks and the walk's time against the
// operator's own. Free functions over a session's time series (no I/O). NaN means "no data".
#include <array>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "teleoperator/remote_model/robot_model.hpp"
#include "tools/report/json.hpp"
#include "tools/report/metrics.hpp"
#include "tools/report/session.hpp"

namespace tp::report {

// The remote robot as the hand error's breakdown needs it: its arms' kinematics and where the
// operator's room W lies in the remote world W' (X_W'W, config/teleop_arm.yaml `site_offset`).
struct RemoteGeometry {
  remote::RemoteRobotModel robot;
  Eigen::Isometry3d X_RW = Eigen::Isometry3d::Identity();  // R = W'
};

// The hand error e = hand(t) - handle(t) (both in W') as the sum of three vectors, each the part
// one stage of the chain adds:
//   delay    = handle(t_src) - handle(t): the handle moved since the sample the executed command
//              was computed from (t_src: the last handle sample at or before the command's time;
//              the command: the last REMOTE_<S>_ARM_COMMAND at or before t). Transport both ways,
//              the loops' sampling and the command's age.
//   command  = hand_cmd - handle(t_src): where the command's joints put the hand on the measured
//              base (forward kinematics) against the handle it was computed from: the teleoperator's
//              own offsets (base lag clamp, contact yield, passivity drift, IK and joint limits).
//   tracking = hand(t) - hand_cmd: the arm's tracking error on the robot.
// base_lag is not a part of the sum: the distance between the handle's place on the platform
// mapped onto the measured remote base (X_W'B X_PE) and its place in the world (X_W'W X_WE): how
// far the remote base is from where the platform is, at the hand.
struct HandErrorBreakdown {
  ErrorStats total, delay, command, tracking, base_lag;
  double delay_mean_s = NAN;  // mean of t - t_src
};

// Over every remote sample with a command and a handle within max_gap_s; arm_command and handle
// sorted by time.
HandErrorBreakdown BreakDownHandError(const std::vector<RemoteSample>& remote,
                                      const std::vector<HandleSample>& handle,
                                      const std::vector<ArmCommandSample>& command,
                                      const std::vector<PlatformSample>& platform,
                                      const RemoteGeometry& geometry, int arm, double max_gap_s);

// A pause of the whole machine: the loop's 1 kHz streams (REMOTE_STATE, HAPTIC_<S>_STATE,
// REMOTE_<S>_ARM_COMMAND) all silent at once, by their publishers' clocks, for longer than
// min_gap_s, as when the host of a virtual machine stops its CPUs (a host's CPU bandwidth
// control does so until its next period). [begin_s, end_s]: the last message before it and the
// first after it.
struct MachinePause {
  double begin_s = 0, end_s = 0;
};
// The remote stream's gaps in which every other stream (at least one with samples) was silent
// too and had published within max_gap_s of both ends. A log with only REMOTE_STATE has none, and
// a pause of the remote host alone in a session over two hosts (its streams, not the handles, fall
// silent) is not one: the figures without pauses then still show it.
std::vector<MachinePause> FindMachinePauses(const std::vector<RemoteSample>& remote,
                                            const std::vector<std::vector<double>>& others,
                                            double min_gap_s, double max_gap_s);
// The sample times of the session's other 1 kHz streams (handle states, arm commands).
std::vector<std::vector<double>> LoopStreamTimes(const Session& s);

// The simulation's real-time factor over consecutive windows of window_s of REMOTE_STATE
// (simulated time advanced / wall time between the window's first and last sample). Windows with
// a gap longer than max_gap_s are left out. The figures "without pauses" leave out the windows
// that overlap a machine pause as well: what the simulation itself kept up, apart from the time
// the machine it ran on was stopped (which it catches up, loop.catch_up_backlog_s, but a window
// ending before that is done reads short).
struct RealTimeFactor {
  double worst = NAN, median = NAN;
  int windows = 0;
  int windows_below_0_95 = 0;
  double worst_at_s = NAN;    // start of the worst window
  double worst_without_pauses = NAN;
  double worst_without_pauses_at_s = NAN;
  int windows_with_pauses = 0;
  int machine_pauses = 0;     // over the whole log
  double machine_pause_longest_s = 0, machine_pause_total_s = 0;
  // The simulation's lateness behind the wall clock, (t - t0) - (sim_time - sim_time0) within a
  // stretch without gaps: lag_max_s, the most it rose above its lowest so far (how far behind the
  // simulation fell at worst, caught up or not); lost_s, what it was later at the end of each
  // stretch (its lowest lateness over the last 0.1 s, so a late last sample is not counted) than at
  // its lowest, summed (time not caught up: steps given up).
  double lag_max_s = NAN, lost_s = NAN;
};
RealTimeFactor ComputeRealTimeFactor(const std::vector<RemoteSample>& remote, double window_s,
                                     double max_gap_s, const std::vector<MachinePause>& pauses = {});

// The grasp of the box: slips (a hand lets go while its command still closes the grip) and the
// squeeze, the force between the hands along the line joining them while both grasp:
// ((f_L - f_R) . u) / 2 with u from the left hand to the right one and f the force each hand
// exerts.
struct GraspFigures {
  std::array<int, 2> slips{0, 0};
  std::array<double, 2> first_slip_s{NAN, NAN};
  double squeeze_median_n = NAN, squeeze_max_n = NAN;
  double both_grasp_s = 0;    // time both hands held the object
};
GraspFigures EvaluateGrasp(const std::vector<RemoteSample>& remote,
                           const std::array<std::vector<ArmCommandSample>, 2>& command,
                           double max_gap_s);

// Does the operator wait for the machine? The platform stands (speed below 0.01 m/s and yaw rate
// below 0.02 rad/s) while the operator's torso moves faster than 0.05 m/s (over +-0.1 s), and the
// walk's duration (MASTER_SIM_TRUTH phase WALKING) against the operator model's own time.
struct WaitFigures {
  double longest_platform_stop_s = NAN;   // while the operator walks
  double longest_platform_stop_at_s = NAN;
  int platform_stops_over_0_2_s = 0;
  double steering_wait_s = NAN;           // time with PLATFORM_STATE FLAG_STEERING_WAIT
  double walk_duration_s = NAN, walk_own_time_s = NAN, walk_excess_fraction = NAN;
  double operator_waiting_s = NAN;        // time with the truth's FLAG_WAITING
};
WaitFigures EvaluateWaiting(const std::vector<TorsoSample>& torso,
                            const std::vector<PlatformSample>& platform,
                            const std::vector<TruthSample>& truth, double max_gap_s);

// report.json's keys (tools/report/README.md): hand_error_breakdown, real_time_factor, grasp, waiting.
Json ToJson(const std::array<HandErrorBreakdown, 2>& b);
Json ToJson(const RealTimeFactor& f);
Json ToJson(const GraspFigures& g);
Json ToJson(const WaitFigures& w);

}  // namespace tp::report
