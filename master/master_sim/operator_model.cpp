#include "master/master_sim/operator_model.hpp"

#include <algorithm>
#include <cmath>

namespace tp {
namespace {

Eigen::Vector3d ReadVector(const ConfigNode& n, const std::string& key, const Eigen::Vector3d& v,
                           Range range) {
  const auto l = n.GetList(key, {v.x(), v.y(), v.z()}, 3, range);
  return Eigen::Vector3d(l[0], l[1], l[2]);
}

Eigen::Vector3d ClampNorm(const Eigen::Vector3d& v, double max, bool* limited) {
  const double n = v.norm();
  if (n <= max) return v;
  *limited = true;
  return v * (max / n);
}

}  // namespace

Eigen::Vector3d ClampToArmWorkspace(const ArmReach& r, const Eigen::Vector3d& p_OS_O,
                                    const Eigen::Vector3d& p_OH_O, bool* clamped) {
  // The workspace A = {d : d.x >= -behind, reach_min <= |d| <= reach_max} (d from the shoulder) is
  // not convex (the inner ball is cut out), so a fixed sequence of projections is not the nearest
  // point (projecting onto the frontal plane first and then onto the outer sphere, say, misses the
  // edge circle). The nearest point lies in A's interior (the target itself), on a face (outer
  // sphere, inner sphere, frontal plane: the target's projection onto it) or on an edge (the
  // circles where the plane cuts the spheres: the point in the target's lateral direction).
  // Take the nearest of those candidates that are admissible.
  const Eigen::Vector3d d = p_OH_O - p_OS_O;
  if (InArmWorkspace(r, p_OS_O, p_OH_O)) {
    if (clamped) *clamped = false;
    return p_OH_O;
  }
  if (clamped) *clamped = true;
  const double n = d.norm();
  const Eigen::Vector2d lateral(d.y(), d.z());
  const Eigen::Vector2d lateral_dir =
      lateral.norm() > 1e-12 ? Eigen::Vector2d(lateral.normalized()) : Eigen::Vector2d(1, 0);
  auto circle = [&](double radius) {  // where the frontal plane cuts the sphere of this radius
    const Eigen::Vector2d l = lateral_dir * std::sqrt(std::max(0.0, radius * radius - r.behind_m * r.behind_m));
    return Eigen::Vector3d(-r.behind_m, l.x(), l.y());
  };
  Eigen::Vector3d candidates[5];
  int count = 0;
  const Eigen::Vector3d dir = n > 1e-12 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitX();
  candidates[count++] = dir * r.reach_max_m;              // outer sphere
  candidates[count++] = dir * r.reach_min_m;              // inner sphere
  candidates[count++] = Eigen::Vector3d(-r.behind_m, d.y(), d.z());  // frontal plane
  candidates[count++] = circle(r.reach_max_m);            // outer edge
  candidates[count++] = circle(r.reach_min_m);            // inner edge
  Eigen::Vector3d best = candidates[3];  // always admissible
  double best_dist = (best - d).norm();
  for (int k = 0; k < count; ++k) {
    if (!InArmWorkspace(r, Eigen::Vector3d::Zero(), candidates[k])) continue;
    const double dist = (candidates[k] - d).norm();
    if (dist < best_dist) {
      best = candidates[k];
      best_dist = dist;
    }
  }
  return p_OS_O + best;
}

bool InArmWorkspace(const ArmReach& r, const Eigen::Vector3d& p_OS_O, const Eigen::Vector3d& p_OH_O,
                    double tol) {
  const Eigen::Vector3d d = p_OH_O - p_OS_O;
  const double n = d.norm();
  return d.x() >= -r.behind_m - tol && n <= r.reach_max_m + tol && n >= r.reach_min_m - tol;
}

OperatorConfig LoadOperatorConfig(const ConfigNode& n, const std::string& style_name) {
  OperatorConfig c;
  c.torso_height_m = n.Get("torso_height_m", c.torso_height_m, Range{0.5, 2.2});
  const Range body{-1.5, 1.5};
  c.p_OSl_O = ReadVector(n, "p_OSl_O", c.p_OSl_O, body);
  c.p_OSr_O = ReadVector(n, "p_OSr_O", c.p_OSr_O, body);
  c.p_OHd_O = ReadVector(n, "p_OHd_O", c.p_OHd_O, body);
  c.p_OLh_O = ReadVector(n, "p_OLh_O", c.p_OLh_O, body);
  c.p_ORh_O = ReadVector(n, "p_ORh_O", c.p_ORh_O, body);
  c.reach.reach_max_m = n.Get("reach.reach_max_m", c.reach.reach_max_m, Range{0.2, 1.2});
  c.reach.reach_min_m = n.Get("reach.reach_min_m", c.reach.reach_min_m, Range{0.0, 0.6});
  c.reach.behind_m = n.Get("reach.behind_m", c.reach.behind_m, Range{0.0, 0.5});
  if (c.reach.reach_min_m >= c.reach.reach_max_m) {
    n.Fail("reach.reach_min_m", "must be smaller than reach.reach_max_m");
  }
  c.hand_stiffness_N_m = n.Get("hand_stiffness_N_m", c.hand_stiffness_N_m, Range{1, 1e5});
  c.hand_damping_Ns_m = n.Get("hand_damping_Ns_m", c.hand_damping_Ns_m, Range{0, 1e4});
  c.hand_force_max_N = n.Get("hand_force_max_N", c.hand_force_max_N, Range{1, 500});
  c.wrist_stiffness_Nm_rad = n.Get("wrist_stiffness_Nm_rad", c.wrist_stiffness_Nm_rad, Range{0, 1e3});
  c.wrist_damping_Nms_rad = n.Get("wrist_damping_Nms_rad", c.wrist_damping_Nms_rad, Range{0, 1e2});
  c.wrist_torque_max_Nm = n.Get("wrist_torque_max_Nm", c.wrist_torque_max_Nm, Range{0, 50});
  c.squeeze_m = n.Get("squeeze_m", c.squeeze_m, Range{0.0, 0.2});
  c.wait_error_start_m = n.Get("wait_error_start_m", c.wait_error_start_m, Range{0.005, 2});
  c.wait_error_stop_m = n.Get("wait_error_stop_m", c.wait_error_stop_m, Range{0.01, 3});
  if (c.wait_error_stop_m <= c.wait_error_start_m) {
    n.Fail("wait_error_stop_m", "must be larger than wait_error_start_m");
  }
  c.style = LoadWalkStyle(n.Child("style"), WalkStylePreset(style_name));
  for (const Eigen::Vector3d* hand : {&c.p_OLh_O, &c.p_ORh_O}) {
    const Eigen::Vector3d& s = hand == &c.p_OLh_O ? c.p_OSl_O : c.p_OSr_O;
    if (!InArmWorkspace(c.reach, s, *hand)) {
      n.Fail(hand == &c.p_OLh_O ? "p_OLh_O" : "p_ORh_O",
             "the hand's holding position is outside the arm workspace of its shoulder "
             "(reach.reach_min_m .. reach.reach_max_m, not behind the shoulder)");
    }
  }
  return c;
}

HandWrench HandSpring(const OperatorConfig& c, const Eigen::Vector3d& p_des_W,
                      const Eigen::Vector3d& v_des_W, const Eigen::Matrix3d& R_des_W,
                      const Eigen::Vector3d& w_des_W, const Eigen::Vector3d& p_WE,
                      const Eigen::Vector3d& v_WE, const Eigen::Matrix3d& R_WE,
                      const Eigen::Vector3d& w_WE) {
  HandWrench h;
  h.f_W = c.hand_stiffness_N_m * (p_des_W - p_WE) + c.hand_damping_Ns_m * (v_des_W - v_WE);
  const Eigen::AngleAxisd e(R_des_W * R_WE.transpose());
  h.tau_W = c.wrist_stiffness_Nm_rad * e.angle() * e.axis() + c.wrist_damping_Nms_rad * (w_des_W - w_WE);
  h.f_W = ClampNorm(h.f_W, c.hand_force_max_N, &h.force_limited);
  h.tau_W = ClampNorm(h.tau_W, c.wrist_torque_max_Nm, &h.force_limited);
  return h;
}

OperatorModel::OperatorModel(const OperatorConfig& config, const Scenario& scenario, uint32_t seed)
    : config_(config), scenario_(scenario), plan_(scenario, config.style, seed), walker_(plan_) {
  R_OE_[0] = R_OE_[1] = Eigen::Matrix3d::Identity();
  p_des_W_[0] = X_WO() * config_.p_OLh_O;
  p_des_W_[1] = X_WO() * config_.p_ORh_O;
}

Eigen::Isometry3d OperatorModel::X_WO() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(walker_.yaw(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(walker_.p().x(), walker_.p().y(), config_.torso_height_m);
  return X;
}

Eigen::Isometry3d OperatorModel::X_WHd() const {
  Eigen::Isometry3d X = X_WO();
  X.translation() = X * config_.p_OHd_O;
  return X;
}

Eigen::Vector3d OperatorModel::p_WS(int side) const {
  return X_WO() * (side == 0 ? config_.p_OSl_O : config_.p_OSr_O);
}

Eigen::Vector3d OperatorModel::v_WO() const {
  return Eigen::Vector3d(walker_.v().x(), walker_.v().y(), 0.0);
}

void OperatorModel::Step(double dt, const HandleState& left, const HandleState& right, bool stop) {
  if (!(dt > 0)) return;
  AdvanceTime(dt);
  Walk(dt, stop);
  const double lift = UpdateGrip();
  HoldHandles(left, right, lift);
}

void OperatorModel::AdvanceTime(double dt) {
  // Compensated (Kahan) sum: after n steps of dt the time is n * dt rounded once, not n rounding
  // errors (plain t_ += 0.001 is 0.5000000000000003 after 500 steps, so the grip would already
  // be opening at exactly grip_at_s, and the drift grows with the run).
  const double y = dt - t_err_;
  const double t = t_ + y;
  t_err_ = (t - t_) - y;
  t_ = t;
}

void OperatorModel::Walk(double dt, bool stop) {
  const ScenarioTiming& tm = scenario_.timing;
  switch (phase_) {
    case Phase::kSettling:
      walker_.Step(dt, 1.0, /*frozen=*/true);
      if (t_ >= tm.settle_s) phase_ = Phase::kWalking;
      break;
    case Phase::kWalking:
      walker_.Step(dt, speed_scale_, stop);
      if (walker_.done()) {
        phase_ = Phase::kHolding;
        hold_until_ = t_ + tm.end_hold_s;
      }
      break;
    case Phase::kHolding:
      walker_.Step(dt, 0.0, stop);
      if (t_ >= hold_until_) phase_ = Phase::kDone;
      break;
    case Phase::kDone:
      walker_.Step(dt, 0.0, true);
      break;
  }
}

double OperatorModel::UpdateGrip() {
  const ScenarioTiming& tm = scenario_.timing;
  // Grip trigger: closes at grip_at_s over grip_ramp_s, opens again at the end if asked to.
  const bool release = tm.release_at_end && phase_ == Phase::kDone;
  if (release) {
    grip_ = 0.0;
  } else if (t_ >= tm.grip_at_s) {
    grip_ = tm.grip_ramp_s > 0 ? std::min(1.0, (t_ - tm.grip_at_s) / tm.grip_ramp_s) : 1.0;
  }

  // Lift: once the grip is closed the hands rise by lift_m (smoothly, over lift_s).
  const double u = std::clamp((t_ - tm.grip_at_s - tm.grip_ramp_s) / tm.lift_s, 0.0, 1.0);
  return release ? 0.0 : tm.lift_m * u * u * (3.0 - 2.0 * u);
}

void OperatorModel::HoldHandles(const HandleState& left, const HandleState& right, double lift) {
  const Eigen::Isometry3d X = X_WO();
  const Eigen::Matrix3d& R_WO = X.linear();
  const HandleState* handles[2] = {&left, &right};
  if (!have_grip_pose_) {  // the hands take the handles as they find them
    for (int i = 0; i < 2; ++i) R_OE_[i] = R_WO.transpose() * handles[i]->R_WE;
    have_grip_pose_ = true;
  }
  const Eigen::Vector3d w_W(0, 0, walker_.yaw_rate());
  const Eigen::Vector3d v_O = v_WO();
  double worst = 0;
  for (int i = 0; i < 2; ++i) {
    // Left hand at +y_O, right at -y_O: squeezing moves each towards the other.
    const Eigen::Vector3d hold = (i == 0 ? config_.p_OLh_O : config_.p_ORh_O) +
                                 Eigen::Vector3d(0, (i == 0 ? -1.0 : 1.0) * config_.squeeze_m * grip_, lift);
    const Eigen::Vector3d& shoulder = i == 0 ? config_.p_OSl_O : config_.p_OSr_O;
    const Eigen::Vector3d target_O = ClampToArmWorkspace(config_.reach, shoulder, hold);
    p_des_W_[i] = X * target_O;
    const Eigen::Vector3d v_des = v_O + w_W.cross(R_WO * target_O);
    const HandleState& h = *handles[i];
    wrench_[i] = HandSpring(config_, p_des_W_[i], v_des, R_WO * R_OE_[i], w_W, h.p_WE, h.v_WE,
                            h.R_WE, h.w_WE);
    out_of_reach_[i] = !InArmWorkspace(config_.reach, shoulder, X.inverse() * h.p_WE, 0.01);
    worst = std::max(worst, (p_des_W_[i] - h.p_WE).norm());
  }
  // The operator slows down, and finally waits, when the handles lag behind the hands.
  speed_scale_ = std::clamp((config_.wait_error_stop_m - worst) /
                                (config_.wait_error_stop_m - config_.wait_error_start_m),
                            0.0, 1.0);
}

}  // namespace tp
