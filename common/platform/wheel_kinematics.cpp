#include "common/platform/wheel_kinematics.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace tp {
namespace {

constexpr double kMinWheelFactor = 1e-3;  // |w_i| of a unit configuration below which phi_i is undefined
// Band of u . u_desired around 0 (a right angle, +-11.5 deg) within which the choice between
// driving forwards and backwards stays as it was.
constexpr double kReverseHysteresis = 0.2;

// The angle of direction `raw` (mod pi) nearest `prev`: a wheel followed continuously, range aside.
double ContinuousAngle(double raw, double prev) { return raw + M_PI * std::round((prev - raw) / M_PI); }

// The great circle from unit vector `from` to `to`: its angle (atan2, well conditioned near 0) and
// the unit tangent t at `from` (zero when the angle is below 1e-9); the point at s along it is
// cos(s) from + sin(s) t.
struct GreatCircle {
  double angle;
  Eigen::Vector3d t;
};
GreatCircle Towards(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const double cos_a = std::clamp(from.dot(to), -1.0, 1.0);
  const double a = std::atan2(from.cross(to).norm(), cos_a);
  return {a, a < 1e-9 ? Eigen::Vector3d::Zero() : Eigen::Vector3d((to - cos_a * from).normalized())};
}

// Wheel velocity of the unit configuration u (omega = 1), eq. (11).
Eigen::Vector2d UnitWheelVelocity(const Eigen::Vector3d& u, const Eigen::Vector2d& p, double kappa) {
  return {u.x() - kappa * p.y() * u.z(), u.y() + kappa * p.x() * u.z()};
}

}  // namespace

SphereVelocity ToSphere(const Eigen::Vector3d& v, double kappa) {
  SphereVelocity s;
  const double trans = std::hypot(v.x(), v.y());
  const double rot = v.z() / kappa;
  s.omega = std::hypot(trans, rot);
  s.eta = trans > 0 ? std::atan2(v.y(), v.x()) : 0.0;
  s.zeta = s.omega > 0 ? std::atan2(rot, trans) : 0.0;
  return s;
}

Eigen::Vector3d FromSphere(const SphereVelocity& s, double kappa) {
  return {s.omega * std::cos(s.zeta) * std::cos(s.eta), s.omega * std::cos(s.zeta) * std::sin(s.eta),
          kappa * s.omega * std::sin(s.zeta)};
}

Eigen::Vector2d WheelVelocity(const SphereVelocity& s, const Eigen::Vector2d& p, double kappa) {
  const double cz = std::cos(s.zeta), sz = std::sin(s.zeta);
  return s.omega * Eigen::Vector2d(cz * std::cos(s.eta) - kappa * p.y() * sz,
                                   cz * std::sin(s.eta) + kappa * p.x() * sz);  // eq. (11)
}

Eigen::Vector2d WheelVelocity(const Eigen::Vector3d& v, const Eigen::Vector2d& p) {
  return {v.x() - v.z() * p.y(), v.y() + v.z() * p.x()};
}

bool WheelAngleAndSpeed(const Eigen::Vector2d& w, double phi_prev, double phi_max,
                        double min_speed, double* phi, double* speed) {
  const double mag = w.norm();
  if (!(mag >= min_speed) || mag == 0) {
    *phi = phi_prev;
    *speed = 0;
    return false;
  }
  const double raw = std::atan2(w.y(), w.x());
  double best = std::clamp(raw, -phi_max, phi_max);
  double best_sign = 1;
  double best_dist = INFINITY;
  for (int k = -2; k <= 2; ++k) {
    const double cand = raw + k * M_PI;
    if (std::abs(cand) > phi_max) continue;
    const double dist = std::abs(cand - phi_prev);
    if (dist < best_dist) {
      best_dist = dist;
      best = cand;
      best_sign = (k % 2 == 0) ? 1.0 : -1.0;
    }
  }
  *phi = best;
  *speed = best_sign * mag;
  return true;
}

bool PlatformVelocityFromWheels(const WheelGeometry& g, const WheelArray& angle,
                                const WheelArray& speed, const WheelArray& weight,
                                Eigen::Vector3d* v, double* residual_rms) {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  int used = 0;
  double wsum = 0;
  for (int i = 0; i < kPlatformWheels; ++i) {
    if (!(weight[i] > 0)) continue;
    Eigen::Matrix<double, 2, 3> A;
    A << 1, 0, -g.p_PW[i].y(), 0, 1, g.p_PW[i].x();
    const Eigen::Vector2d b = speed[i] * Eigen::Vector2d(std::cos(angle[i]), std::sin(angle[i]));
    N.noalias() += weight[i] * A.transpose() * A;
    r.noalias() += weight[i] * A.transpose() * b;
    wsum += weight[i];
    ++used;
  }
  if (used < 2) {
    v->setZero();
    if (residual_rms) *residual_rms = 0;
    return false;
  }
  *v = N.ldlt().solve(r);
  if (residual_rms) {
    double sq = 0;
    for (int i = 0; i < kPlatformWheels; ++i) {
      if (!(weight[i] > 0)) continue;
      const Eigen::Vector2d b = speed[i] * Eigen::Vector2d(std::cos(angle[i]), std::sin(angle[i]));
      sq += weight[i] * (WheelVelocity(*v, g.p_PW[i]) - b).squaredNorm();
    }
    *residual_rms = std::sqrt(sq / wsum);
  }
  return true;
}

bool InstantaneousCentre(const Eigen::Vector3d& v, Eigen::Vector2d* c) {
  if (std::abs(v.z()) < 1e-12) return false;
  *c = Eigen::Vector2d(-v.y() / v.z(), v.x() / v.z());
  return true;
}

double DefaultKappa(const WheelGeometry& g) {
  double r = 0;
  for (const auto& p : g.p_PW) r = std::max(r, p.norm());
  return 1.0 / r;
}

SteeringCoordinator::SteeringCoordinator(const WheelGeometry& geometry, double kappa,
                                         const SteeringConfig& config)
    : g_(geometry), kappa_(kappa), c_(config), range_(geometry.steer_angle_max) {}

void SteeringCoordinator::Reset(const WheelArray& measured_angle) {
  angle_ = measured_angle;
  omega_ = 0;
  backward_ = false;
  direction_rate_ = {};
  direction_known_ = false;
}

double SteeringCoordinator::Angles(const Eigen::Vector3d& u, WheelArray* angle, WheelArray* sign,
                                   std::array<bool, kPlatformWheels>* valid, bool* out_of_range,
                                   WheelArray* share) const {
  std::array<Eigen::Vector2d, kPlatformWheels> w;
  double f_max = 0;
  for (int i = 0; i < kPlatformWheels; ++i) {
    w[i] = UnitWheelVelocity(u, g_.p_PW[i], kappa_);
    f_max = std::max(f_max, w[i].norm());
  }
  const double light = c_.flip_share * f_max;  // slower wheels may turn round while moving
  WheelArray shares{};
  for (int i = 0; i < kPlatformWheels; ++i) shares[i] = f_max > 0 ? w[i].norm() / f_max : 0.0;
  if (share) *share = shares;
  double max_change = 0;
  bool together = false;  // wheels too fast to turn round on their own leave the range
  if (out_of_range) *out_of_range = false;
  for (int i = 0; i < kPlatformWheels; ++i) {
    const double f = w[i].norm();
    double speed = 0;
    (*valid)[i] = WheelAngleAndSpeed(w[i], angle_[i], range_, kMinWheelFactor, &(*angle)[i], &speed);
    (*sign)[i] = speed < 0 ? -1.0 : 1.0;
    if (!(*valid)[i]) continue;
    // Followed continuously the wheel would leave its range: the angle chosen is the other one.
    const double followed = ContinuousAngle(std::atan2(w[i].y(), w[i].x()), angle_[i]);
    const bool turns_round = std::abs(followed - (*angle)[i]) > M_PI / 2;
    if (turns_round) {
      if (f >= 2 * light) together = true;  // too fast to turn round on the way
    } else if (f >= light) {
      max_change = std::max(max_change, std::abs((*angle)[i] - angle_[i]));
    }
  }
  if (together && Translation(shares) && TurnRoundTogether(*valid, angle, sign)) return 0.0;
  if (together && out_of_range) *out_of_range = true;
  return max_change;
}

bool SteeringCoordinator::Translation(const WheelArray& share) const {
  return c_.flip_share > 0 && std::all_of(share.begin(), share.end(),
                                          [&](double s) { return s >= 2 * c_.flip_share; });
}

bool SteeringCoordinator::TurnRoundTogether(const std::array<bool, kPlatformWheels>& valid,
                                            WheelArray* angle, WheelArray* sign) const {
  WheelArray turned = *angle;
  for (int i = 0; i < kPlatformWheels; ++i) {
    if (!valid[i] || std::abs((*angle)[i] - angle_[i]) > M_PI / 2) continue;  // round already
    turned[i] -= std::copysign(M_PI, turned[i]);
    if (std::abs(turned[i]) > range_) return false;
  }
  for (int i = 0; i < kPlatformWheels; ++i) {
    if (turned[i] != (*angle)[i]) (*sign)[i] = -(*sign)[i];
  }
  *angle = turned;
  return true;
}

void SteeringCoordinator::PlanTurnRounds(const Eigen::Vector3d& u, const WheelArray& share,
                                         const WheelArray& measured_angle, double dt,
                                         WheelArray* angle, WheelArray* sign) {
  constexpr double kMinTurningRate = 0.1;  // [rad/s] a direction turning slower: no plan
  constexpr double kJump = 0.5;            // [rad] a direction changing more in one cycle jumped
  const double tau = c_.flip_rate_time_constant_s;
  // A wheel turned round from beyond turn_angle is within pi - turn_angle < turn_angle of 0, so
  // it is not turned back should its direction turn the other way.
  const double turn_angle = std::max(c_.unwind_angle, M_PI / 2 + 0.05);
  for (int i = 0; i < kPlatformWheels; ++i) {
    const Eigen::Vector2d w = UnitWheelVelocity(u, g_.p_PW[i], kappa_);
    if (w.norm() < kMinWheelFactor) continue;
    const double d = direction_known_ ? ContinuousAngle(std::atan2(w.y(), w.x()), direction_[i])
                                      : (*angle)[i];
    const double step = d - direction_[i];
    if (!direction_known_ || std::abs(step) > kJump) {
      direction_rate_[i] = 0;
    } else {
      direction_rate_[i] += (tau > 0 ? std::min(1.0, dt / tau) : 1.0) * (step / dt - direction_rate_[i]);
    }
    direction_[i] = d;
    if (!(share[i] < c_.flip_share) || std::abs(direction_rate_[i]) < kMinTurningRate) continue;
    if (std::abs(measured_angle[i] - (*angle)[i]) > M_PI / 2) continue;  // turning round already
    const double ahead = std::copysign(1.0, direction_rate_[i]);
    const double other = (*angle)[i] - ahead * M_PI;
    const double gone = ahead * (*angle)[i];  // how far it has turned that way [rad]
    const double range_end_s = (range_ - gone) / std::abs(direction_rate_[i]);
    if ((gone > turn_angle || (gone > M_PI / 2 && range_end_s < c_.flip_horizon_s)) &&
        std::abs(other) <= range_) {
      (*angle)[i] = other;
      (*sign)[i] = -(*sign)[i];
    }
  }
  direction_known_ = true;
}

bool SteeringCoordinator::PathStaysWithin(const Eigen::Vector3d& to, double limit) const {
  constexpr int kSteps = 8;  // a wheel's direction turns by well under 90 deg per step
  const GreatCircle arc = Towards(u_, to);
  if (arc.angle > M_PI - 0.05) return false;
  WheelArray phi = angle_;
  for (int k = 1; k <= kSteps; ++k) {
    const double s = arc.angle * k / kSteps;
    const Eigen::Vector3d u = std::cos(s) * u_ + std::sin(s) * arc.t;
    for (int i = 0; i < kPlatformWheels; ++i) {
      const Eigen::Vector2d w = UnitWheelVelocity(u, g_.p_PW[i], kappa_);
      if (w.norm() < kMinWheelFactor) continue;
      phi[i] = ContinuousAngle(std::atan2(w.y(), w.x()), phi[i]);
      if (std::abs(phi[i]) > limit) return false;
    }
  }
  return true;
}

WheelCommand SteeringCoordinator::Update(const Eigen::Vector3d& v_des,
                                         const WheelArray& measured_angle, double dt) {
  const bool resting = std::abs(omega_) < c_.rest_speed;
  Demand demand = DesiredConfiguration(v_des);
  ApplyUnwinding(resting, &demand);
  if (demand.magnitude > 1e-9) backward_ = demand.omega < 0;
  const bool stepped = StepConfiguration(demand, resting, dt);
  // No rate-limited step possible (a wheel next to the instantaneous centre): at rest the wheels
  // turn on the spot to the desired configuration (the alignment gate below holds the speed).
  if (!stepped && resting) u_ = demand.u;
  WheelSet wheels;
  Angles(u_, &wheels.angle, &wheels.sign, &wheels.valid, nullptr, &wheels.share);
  wheels.translation = Translation(wheels.share);
  if (c_.flip_share > 0) {
    PlanTurnRounds(u_, wheels.share, measured_angle, dt, &wheels.angle, &wheels.sign);
  }

  WheelCommand out;
  // The demand's projection on the configuration: while the wheels turn towards a demand behind
  // it (more than 90 deg away: unwinding chose the long way round), the other way along it.
  double omega = RampSpeed(demand.omega * u_.dot(demand.u), dt);
  out.braking = !stepped && !resting;
  if (out.braking) omega = BrakeToRest(omega, dt);
  const double scale = AlignmentScale(wheels, measured_angle, omega, &out.gate_wheel);
  out.steering_wait = scale < 1 && omega != 0;
  omega *= scale;
  omega = DriveWheels(omega, wheels, measured_angle, &out);
  angle_ = wheels.angle;
  omega_ = omega;
  return out;
}

SteeringCoordinator::Demand SteeringCoordinator::DesiredConfiguration(
    const Eigen::Vector3d& v_des) const {
  Demand d;
  const Eigen::Vector3d s(v_des.x(), v_des.y(), v_des.z() / kappa_);
  d.magnitude = s.norm();
  d.u = u_;
  if (d.magnitude > 1e-9) {
    d.u = s / d.magnitude;
    d.omega = d.magnitude;
    // Drive the current configuration backwards instead of steering round; the way chosen last
    // is kept within the hysteresis of a right angle, so that a demand there does not flip it
    // every cycle (the configuration turning to and fro).
    if (d.u.dot(u_) < (backward_ ? kReverseHysteresis : -kReverseHysteresis)) {
      d.u = -d.u;
      d.omega = -d.magnitude;
    }
  }
  return d;
}

void SteeringCoordinator::ApplyUnwinding(bool resting, Demand* d) {
  // Unwinding while slow: the way round that keeps every wheel within +-unwind_angle, if only
  // the backward one does; at rest with nothing asked, wound wheels are turned round on the spot
  // (the narrower range makes their other angle the only one; the rate-limited step fails and
  // the rest branch of Update() jumps, the alignment gate holding the platform until they are
  // round).
  const bool unwinding = c_.unwind_angle > 0 && c_.unwind_angle < g_.steer_angle_max;
  if (unwinding && d->magnitude > 1e-9 && std::abs(omega_) < c_.unwind_speed &&
      !PathStaysWithin(d->u, c_.unwind_angle) && PathStaysWithin(-d->u, c_.unwind_angle)) {
    d->u = -d->u;
    d->omega = -d->omega;
  }
  // At rest with nothing asked the range narrows, so wound wheels turn round on the spot; at rest
  // while a motion is asked they turn the shortest way within the whole range (turning them round
  // then would hold the platform below walking pace while the operator walks on).
  const bool idle = resting && d->magnitude <= 1e-9;
  range_ = unwinding && idle ? c_.unwind_angle : g_.steer_angle_max;
}

bool SteeringCoordinator::StepConfiguration(const Demand& d, bool resting, double dt) {
  // At rest, too, the configuration moves towards the desired one at the steering rate the wheels
  // can follow, and the platform drives the projection meanwhile. Jumping to the desired
  // configuration and waiting for the wheels instead never moves when the demand keeps changing
  // direction (the loopback: the target swinging with the operator's torso kept the wheels
  // chasing for seconds while the operator waited for the handles).
  rest_s_ = resting && d.magnitude <= 1e-9 ? rest_s_ + dt : 0.0;
  if (resting && c_.park_after_s > 0 && rest_s_ >= c_.park_after_s) {
    u_ = Eigen::Vector3d(1, 0, 0);
    return true;
  }
  const GreatCircle arc = Towards(u_, d.u);
  if (arc.angle < 1e-9) {
    u_ = d.u;
    return true;
  }
  WheelArray angle{}, sign{};
  std::array<bool, kPlatformWheels> valid{};
  double step = std::min(arc.angle, c_.sphere_rate_max * dt);
  const double limit = c_.rate_limit * dt;
  for (int k = 0; k < 12; ++k, step *= 0.5) {
    const Eigen::Vector3d cand = std::cos(step) * u_ + std::sin(step) * arc.t;
    bool out_of_range = false;
    const double change = Angles(cand, &angle, &sign, &valid, &out_of_range);
    // A wheel at the end of its range: smaller steps would only creep up to it (the platform
    // driving a configuration short of the one asked for, for as long as that is asked);
    // instead no step, so the platform brakes to rest and the wheels turn round there.
    if (out_of_range) return false;
    if (change <= limit) {
      u_ = cand.normalized();
      return true;
    }
  }
  return false;
}

double SteeringCoordinator::RampSpeed(double omega, double dt) const {
  if (omega * omega_ < 0) {  // a reversal brakes through rest at the wheels' acceleration
    return std::copysign(std::max(0.0, std::abs(omega_) - g_.accel_max * dt), omega_);
  }
  if (!(c_.accel_max > 0)) return omega;
  return std::copysign(std::min(std::abs(omega), std::abs(omega_) + c_.accel_max * dt), omega);
}

double SteeringCoordinator::BrakeToRest(double omega, double dt) const {
  // Moving, and the way to the desired configuration passes a singular one: brake to rest (at
  // the wheels' acceleration), where the wheels turn on the spot.
  return std::copysign(
      std::min(std::abs(omega), std::max(0.0, std::abs(omega_) - g_.accel_max * dt)), omega);
}

double SteeringCoordinator::ErrorWeight(double share) const {
  return c_.flip_share > 0 ? std::clamp((share - c_.flip_share) / c_.flip_share, 0.0, 1.0) : 1.0;
}

double SteeringCoordinator::AlignmentScale(const WheelSet& w, const WheelArray& measured_angle,
                                           double omega, int* gate_wheel) const {
  WheelArray error{}, speed{};  // each wheel's weighted steering error [rad], its speed at omega [m/s]
  for (int i = 0; i < kPlatformWheels; ++i) {
    if (!w.valid[i]) continue;
    const double weight = ErrorWeight(w.share[i]);
    double e = std::abs(measured_angle[i] - w.angle[i]);
    // A wheel that drives its projection (DriveWheels) misdirects by the angle between its heading
    // and its line, driven either way: turning round by pi it is aligned again at the start.
    if (weight < 1 || w.translation) e = std::min(e, std::abs(M_PI - e));
    error[i] = weight * e;
    speed[i] = std::abs(omega) * UnitWheelVelocity(u_, g_.p_PW[i], kappa_).norm();
  }
  // The gate at speed scale s: 1 while the errors are small, down to 0 at align_stop_error; a
  // wheel slower than align_speed at s counts in proportion to its speed.
  auto gate = [&](double s, int* which) {
    double err = 0;
    for (int i = 0; i < kPlatformWheels; ++i) {
      const double slow = c_.align_speed > 0 ? std::min(1.0, s * speed[i] / c_.align_speed) : 1.0;
      if (error[i] * slow > err) {
        err = error[i] * slow;
        *which = i;
      }
    }
    if (err <= c_.align_full_error) *which = -1;
    return std::clamp((c_.align_stop_error - err) / (c_.align_stop_error - c_.align_full_error), 0.0, 1.0);
  };
  const double full = gate(1.0, gate_wheel);
  if (full >= 1 || !(c_.align_speed > 0)) return full;
  // The largest s the gate allows (s <= gate(s); the gate falls as s grows).
  double lo = 0, hi = 1;
  for (int k = 0; k < 30; ++k) {
    const double mid = 0.5 * (lo + hi);
    (gate(mid, gate_wheel) >= mid ? lo : hi) = mid;
  }
  gate(lo, gate_wheel);
  return lo;
}

double SteeringCoordinator::DriveWheels(double omega, const WheelSet& w,
                                        const WheelArray& measured_angle, WheelCommand* out) const {
  double factor_max = 0;
  WheelArray factor{};
  for (int i = 0; i < kPlatformWheels; ++i) {
    factor[i] = w.valid[i] ? UnitWheelVelocity(u_, g_.p_PW[i], kappa_).norm() : 0.0;
    factor_max = std::max(factor_max, factor[i]);
  }
  if (std::abs(omega) * factor_max > g_.speed_max) {
    omega = std::copysign(g_.speed_max / factor_max, omega);
    out->speed_limited = true;
  }
  for (int i = 0; i < kPlatformWheels; ++i) {
    out->angle[i] = w.angle[i];
    out->speed[i] = omega * w.sign[i] * factor[i];
    // A wheel whose error does not fully count drives the component of its velocity along the
    // heading it has (backwards while it is more than 90 deg from its command, turning round).
    // So does every wheel when slow wheels may be off (align_speed): none is dragged along a heading
    // it does not have.
    // So does every wheel of a translation, whose wheels all turn round together at the range's end.
    if (ErrorWeight(w.share[i]) < 1 || c_.align_speed > 0 || w.translation) {
      out->speed[i] *= std::cos(measured_angle[i] - w.angle[i]);
    }
  }
  out->v_cmd = omega * Eigen::Vector3d(u_.x(), u_.y(), kappa_ * u_.z());
  return omega;
}

}  // namespace tp
