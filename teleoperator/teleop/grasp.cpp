#include "teleoperator/teleop/grasp.hpp"

#include <algorithm>
#include <cmath>

namespace tp::teleop {

void GraspForceControl::Reset() {
  offset_.setZero();
  releasing_s_ = 0;
  handle_separation_m_ = NAN;
  out_ = GraspOutput{};
}

namespace {

// Whether a cycle's geometry can be used: finite forces and positions, the hands (d: from the
// left to the right one) at least 1 cm apart.
bool GeometryUsable(const GraspInput& in, const Eigen::Vector3d& d) {
  return d.allFinite() && d.norm() > 0.01 && in.f_left.allFinite() && in.f_right.allFinite() &&
         in.f_op_left.allFinite() && in.f_op_right.allFinite() && in.handle_left.allFinite() &&
         in.handle_right.allFinite();
}

}  // namespace

const GraspOutput& GraspForceControl::Step(const GraspInput& in, double dt_s) {
  if (!c_.enabled) {
    Reset();
    return out_;
  }
  dt_s = std::clamp(dt_s, 0.0, 0.05);
  out_.clamped = false;
  if (out_.phase == GraspPhase::kReleasing) releasing_s_ += dt_s;
  const Eigen::Vector3d d = in.p_right - in.p_left;
  if (!in.trusted || !GeometryUsable(in, d)) {  // freeze: the squeeze stays as it is
    handle_separation_m_ = NAN;
    if (releasing_s_ >= c_.release_timeout_s) out_.hold_grip = false;
    return out_;
  }
  const Eigen::Vector3d u = d / d.norm();
  const Eigen::Vector3d half_diff = 0.5 * (in.f_left - in.f_right);
  out_.internal_n = half_diff.dot(u);
  UpdatePhase(in);

  const double decay = std::max(0.0, 1.0 - dt_s / c_.return_time_s);
  const double separation = (in.handle_right - in.handle_left).dot(u);
  if (out_.phase == GraspPhase::kOff) {
    out_.target_n = 0;
    offset_ *= decay;
    handle_separation_m_ = NAN;
    return out_;
  }
  // Feed-forward while holding: the handles' change of separation does not reach the hands (when
  // releasing it does: the operator opening his hands helps to unload the object).
  if (out_.phase == GraspPhase::kHolding && std::isfinite(handle_separation_m_))
    offset_ += sign_ * 0.5 * (separation - handle_separation_m_) * u;
  handle_separation_m_ = separation;
  SetTarget(in, u);
  const Eigen::Vector3d e = half_diff - out_.target_n * u;
  offset_ = decay * offset_ - sign_ * c_.rate_mps_per_n * dt_s * e;
  const double n = offset_.norm();
  if (n > c_.max_offset_m) offset_ *= c_.max_offset_m / n;
  return out_;
}

void GraspForceControl::UpdatePhase(const GraspInput& in) {
  switch (out_.phase) {
    case GraspPhase::kOff:
      if (in.held && in.gripping) out_.phase = GraspPhase::kHolding;
      break;
    case GraspPhase::kHolding:
      if (!in.held) {
        out_.phase = GraspPhase::kOff;
      } else if (!in.gripping) {
        out_.phase = GraspPhase::kReleasing;
        out_.hold_grip = true;
        releasing_s_ = 0;
      }
      break;
    case GraspPhase::kReleasing:
      if (in.held && in.gripping) {
        out_.phase = GraspPhase::kHolding;
        out_.hold_grip = false;
      } else if (!in.held) {
        out_.phase = GraspPhase::kOff;
        out_.hold_grip = false;
      } else if (out_.internal_n < c_.release_force_n || releasing_s_ >= c_.release_timeout_s) {
        out_.hold_grip = false;  // unloaded (or given up waiting): the grip opens
      }
      break;
  }
}

void GraspForceControl::SetTarget(const GraspInput& in, const Eigen::Vector3d& u) {
  if (out_.phase != GraspPhase::kHolding) {
    out_.target_n = 0;
    return;
  }
  const double gain = in.force_feedback_gain > 1e-6 ? in.force_feedback_gain : 1.0;
  const double asked = 0.5 * (in.f_op_left - in.f_op_right).dot(u) / gain;
  out_.target_n = std::clamp(asked, c_.min_n, c_.max_n);
  out_.clamped = asked != out_.target_n;
}

}  // namespace tp::teleop
