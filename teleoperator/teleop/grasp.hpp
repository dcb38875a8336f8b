#pragma once
// Bimanual grasp with a controlled internal force (tp-teleop-arm, both sides).
//
// Two position-controlled hands on one held object squeeze it with whatever force their position
// errors make. Here the hands' differential motion is force controlled instead: each arm adds an
// admittance offset to its hand target so that the split of the object's load between the hands
// follows
//   f_L* = f_c + f_int* u,   f_R* = f_c - f_int* u,   f_c = (f_L + f_R) / 2,
// u the unit grasp axis from the left hand to the right one (measured hand positions), f_L, f_R the
// forces the hands exert on the object (wrist sensors). With the differential error
//   e = (f_L - f_R) / 2 - f_int* u
// its component along u is the internal force error (f_int = e.u + f_int*, the squeeze) and its
// component across u the unequal sharing of the object's weight and inertia. The left offset moves
// by -k e dt, the right one by +k e dt: the two move opposite and equal, so the common motion of
// the hands (carrying the object where the handles go) is untouched and each process, reading the
// same REMOTE_STATE and both handle states, computes the same e without talking to the other.
// The handles' own differential motion along u (their separation changing: the operator's hands,
// a lagging platform pulling the handles apart) is taken out of the hand targets while holding
// (feed-forward: each offset moves by half the change of the handles' separation), so the hands'
// separation is set by the force loop alone and a fast handle motion cannot outrun it. Each
// offset returns to zero with time constant return_time_s (the operator's handle, which feels the
// squeeze, then moves to where the hand is) and stays within max_offset_m.
//
// The target comes from the operator's squeeze on the handles (HAPTIC_<S>_STATE f_operator_W, the
// operator's force on each handle, measured on the operator side): s = (f_opL - f_opR).u / 2 over
// force_feedback_gain, so the squeeze fed back (gain times the measured force) balances the
// operator's hands; clamped to [min_n, max_n] (enough to hold the object by friction, well below
// the grip's slip limit).
//
// Phases: kOff (position control only), kHolding (both handles' grip >= engage_grip, both hands
// holding: REMOTE_STATE grasp_left/right), kReleasing (the operator opened a hand while held: the
// target is 0 N and the grip command is held closed until the squeeze is below release_force_n or
// release_timeout_s passed; then the grip opens on an unloaded object). Inputs the cycle cannot
// trust (a stale or invalid handle state of either side, hands closer than 1 cm) freeze the
// offset: the squeeze stays as it is.
#include <cmath>

#include <Eigen/Core>

namespace tp::teleop {

struct GraspForceConfig {
  bool enabled = false;  // shipped off (config/teleop_arm.yaml): see docs/demo_history.md
  double engage_grip = 0.5;         // both handles' grip at least this (and both hands holding)
  double min_n = 30.0;              // internal force target bounds [N]
  double max_n = 100.0;
  double rate_mps_per_n = 0.002;    // admittance: offset rate per newton of force error [m/s/N]
  double max_offset_m = 0.06;       // farthest the offset moves the hand from its handle target
  double return_time_s = 3.0;       // the offset returns to zero with this time constant
  double release_force_n = 5.0;     // opening: grip held closed until the squeeze is below this ...
  double release_timeout_s = 0.5;   // ... or this long at most
};

enum class GraspPhase { kOff = 0, kHolding = 1, kReleasing = 2 };

// What one cycle sees, all in W' (forces in N: the force each hand exerts on the object; the
// operator's forces on the handles rotated into W').
struct GraspInput {
  bool trusted = false;     // both handle states fresh and valid, the remote state fresh
  bool gripping = false;    // both handles' grip >= engage_grip
  bool held = false;        // both hands hold an object (REMOTE_STATE grasp_left && grasp_right)
  Eigen::Vector3d p_left = Eigen::Vector3d::Zero(), p_right = Eigen::Vector3d::Zero();  // hands [m]
  Eigen::Vector3d f_left = Eigen::Vector3d::Zero(), f_right = Eigen::Vector3d::Zero();  // [N]
  Eigen::Vector3d f_op_left = Eigen::Vector3d::Zero(), f_op_right = Eigen::Vector3d::Zero();  // [N]
  Eigen::Vector3d handle_left = Eigen::Vector3d::Zero(), handle_right = Eigen::Vector3d::Zero();  // [m]
  double force_feedback_gain = 1.0;  // the channel's force scale (operator force = gain * remote)
};

struct GraspOutput {
  GraspPhase phase = GraspPhase::kOff;
  double target_n = 0;      // internal force target [N]
  double internal_n = 0;    // measured internal force (squeeze) [N]; 0 when off
  bool hold_grip = false;   // keep the grip command closed (releasing an unloaded object)
  bool clamped = false;     // the operator's squeeze asked for more than max_n or less than min_n
};

// One arm's grasp force controller. Step() allocates nothing.
class GraspForceControl {
 public:
  GraspForceControl(const GraspForceConfig& config, bool left) : c_(config), sign_(left ? 1.0 : -1.0) {}
  // One cycle of dt_s [s]; returns what it did. offset() is this hand's target offset (W').
  const GraspOutput& Step(const GraspInput& in, double dt_s);
  const Eigen::Vector3d& offset() const { return offset_; }
  const GraspOutput& output() const { return out_; }
  void Reset();

 private:
  // The phase transitions of one cycle (kOff, kHolding, kReleasing; see above).
  void UpdatePhase(const GraspInput& in);
  // The internal force target: the operator's squeeze while holding (clamped), else 0.
  void SetTarget(const GraspInput& in, const Eigen::Vector3d& u);

  GraspForceConfig c_;
  double sign_;  // +1 left, -1 right
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  double releasing_s_ = 0;
  double handle_separation_m_ = NAN;  // the handles' separation along u last cycle (NaN: none yet)
  GraspOutput out_;
};

}  // namespace tp::teleop
