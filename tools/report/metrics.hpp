#pragma once
// The evaluation's arithmetic as free functions over time series (no I/O), so each can be tested
// against an analytic answer. NaN means "no data".
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/kinematics/vishard7.hpp"
#include "tools/report/session.hpp"

namespace tp::report {

// Path length of a noisy position track.
struct PathFilter {
  double window_s = 0.2;  // centred moving-average window [s] (0: no smoothing)
  double step_m = 0.01;   // decimation step: a point is kept once it is >= step_m from the last kept one
};

struct PathResult {
  double length_m = 0;       // sum of the decimated segment lengths, plus the last partial step [m]
  double t_start = NAN;      // time of the first kept step [s] (NaN: never moved one step)
  double t_end = NAN;        // time of the last kept step [s]
  std::vector<Eigen::Vector2d> points;  // decimated polyline, starting at the first smoothed sample
};

// Centred (zero-phase) moving average over +-window_s/2 in time, the window shrunk symmetrically at
// the ends of the track; tolerates irregular sampling and gaps.
std::vector<Eigen::Vector2d> CentredMovingAverage(const std::vector<double>& t,
                                                  const std::vector<Eigen::Vector2d>& p,
                                                  double window_s);

// Smooths, then decimates to steps >= step_m, and sums the step lengths. t must be non-decreasing.
PathResult FilteredPathLength(const std::vector<double>& t, const std::vector<Eigen::Vector2d>& p,
                              const PathFilter& filter);

// Workspace of one haptic arm in its base frame N, as used for the workspace-limit metric: the
// SCARA's radial reach r = |(x, y)| in [r_min, r_max], the linear axis' z range, and the half
// cylinder x >= x_min (Sec. 3.1: "almost a half cylinder"). Usually WorkspaceFromModel().
struct ArmWorkspace {
  double r_min_m = 0, r_max_m = 0;  // [m]
  double z_min_m = 0, z_max_m = 0;  // [m]
  double x_min_m = 0;               // [m]
};

// The workspace of the arm controller's model: the radial bounds of its workspace section
// intersected with the radii its q3 limits allow, z from the q1 limits (eq. 4), x_min.
ArmWorkspace WorkspaceFromModel(const Vishard7Model& model);

// Distance of p_NE_N to the nearest boundary of `ws` [m]: positive inside, negative outside.
double DistanceToWorkspaceBoundary(const ArmWorkspace& ws, const Eigen::Vector3d& p_NE_N);

// Time-weighted statistics of a sampled scalar: linear interpolation between samples (trapezoid),
// intervals longer than max_gap_s count as no data. min/max are over the samples.
struct SignalStats {
  double min = NAN, mean = NAN, max = NAN;
  double covered_s = 0;  // time covered by intervals <= max_gap_s [s]
  size_t samples = 0;
};
SignalStats TimeWeightedStats(const std::vector<double>& t, const std::vector<double>& v,
                              double max_gap_s);

// Fraction of time a boolean signal is true, holding each sample until the next one; intervals longer
// than max_gap_s count as no data. NaN when no interval is covered.
double TimeFraction(const std::vector<double>& t, const std::vector<bool>& on, double max_gap_s);

// Fraction of time at least one of two signals is true (each held as in TimeFraction); time counts when
// at least one of the two has data. NaN when neither has data.
double EitherTimeFraction(const std::vector<double>& ta, const std::vector<bool>& a,
                          const std::vector<double>& tb, const std::vector<bool>& b, double max_gap_s);

// The platform's poses: its estimate starts at W's origin and takes its first pose from the
// tracking (common/platform PoseEstimator), so the samples before the first fused one are no pose
// (a trail would start with a jump from the origin). Without any fused sample (odometry only)
// every sample is kept.
std::vector<PlatformSample> FromFirstFix(const std::vector<PlatformSample>& platform);

// Handle position in W at time t, linearly interpolated between the samples around t; nullopt when t is
// outside the samples or they are more than max_gap_s apart.
std::optional<Eigen::Vector3d> HandleAt(const std::vector<HandleSample>& handle, double t,
                                        double max_gap_s);

struct ErrorStats {
  double rms_m = NAN, max_m = NAN;
  size_t samples = 0;
};
// Root mean square and maximum of distances, added one at a time.
class ErrorSum {
 public:
  void Add(double d);
  ErrorStats Stats() const;

 private:
  double sum_sq_ = 0, max_ = 0;
  size_t n_ = 0;
};

// When the remote arm first followed its handle: the first enabled REMOTE_<S>_ARM_COMMAND. Before it
// the arm waits where the robot started (for the e-stop's release and an enable), which is no
// tracking. -inf for a log without arm commands (everything counts), +inf if none was enabled.
double FirstFollowTime(const std::vector<ArmCommandSample>& command);

// Distance between the remote hand (REMOTE_STATE, W' = W) and the operator's handle interpolated to the
// remote sample's time, over every remote sample from the arm's first follow time on (FirstFollowTime
// of `command`) that has a handle within max_gap_s.
ErrorStats HandError(const std::vector<RemoteSample>& remote, const std::vector<HandleSample>& handle,
                     const std::vector<ArmCommandSample>& command, int arm, double max_gap_s);

// Carrying the box. See README: the box is "carried" when higher than z_rest + lift_m; a come-down
// below z_rest + down_m counts as a drop unless a hand still grasps it at that moment or it is within
// goal_radius_m of the goal; a carried box that ends down farther than goal_radius_m from the goal
// (when a goal is known) also counts as dropped, and so does a carried box falling (coming down
// faster than fall_speed_mps) anywhere.
struct BoxConfig {
  std::string name = "box";    // object name in REMOTE_STATE
  double lift_m = 0.05;        // carried when this much above its resting height [m]
  double down_m = 0.02;        // down again when less than this above its resting height [m]
  double goal_radius_m = 0.5;  // horizontal distance from the goal that counts as "at the goal" [m]
  // A carried box coming down faster than this is falling: a drop wherever it is and whatever the
  // grasp flags say (a hand re-grasping the falling box for a step, a slip right at the goal); a
  // set-down is far slower. [m/s]
  double fall_speed_mps = 0.9;
};

struct BoxResult {
  bool found = false;          // the object appeared in REMOTE_STATE
  bool lifted = false;         // it was carried at some time
  bool dropped = false;
  int drops = 0;               // come-downs that counted as drops
  double first_drop_time_s = NAN;
  std::string reason;          // why it counts as dropped ("" when not)
  double rest_height_m = NAN;  // z in the first sample
  double final_height_m = NAN;
  Eigen::Vector2d final_xy = Eigen::Vector2d::Constant(NAN);
  double final_goal_distance_m = NAN;  // NaN without a goal
};
BoxResult EvaluateBox(const std::vector<RemoteSample>& remote, const BoxConfig& config,
                      const std::optional<Eigen::Vector2d>& goal_xy);

// The object called `name` in a remote sample, or nullptr.
const ObjectPose* FindObject(const RemoteSample& s, const std::string& name);

}  // namespace tp::report
