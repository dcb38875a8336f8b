#pragma once
// Reference shaping shared by the remote robot (tp-remote-sim) and its controllers: a
// second-order joint reference that follows a target within speed and acceleration limits, a
// controlled stop, and a planar velocity limiter for the base. Allocation free, never throws.
#include <algorithm>
#include <cmath>

namespace tp::remote {

struct AxisLimits {
  double max_velocity = 1.0;      // > 0 [unit/s]
  double max_acceleration = 1.0;  // > 0 [unit/s^2]
};

// One step of length dt of a reference (*q, *v) that follows q_target moving at v_target:
// |v| <= max_velocity, |dv/dt| <= max_acceleration, and no overshoot on a target at rest (it
// brakes so it stops on the target). Non-finite targets are treated as a stop.
inline void TrackStep(double q_target, double v_target, const AxisLimits& lim, double dt,
                      double* q, double* v) {
  const double a = lim.max_acceleration;
  double v_des = 0.0;
  if (std::isfinite(q_target) && std::isfinite(v_target)) {
    const double e = q_target - *q;
    // Largest speed from which braking at `a` in steps of dt ends on the target:
    // d = v^2 / (2a) + v dt / 2  =>  v = a (sqrt(dt^2/4 + 2 d / a) - dt/2); and never more than
    // what closes the gap in one step.
    const double d = std::abs(e);
    const double v_brake =
        std::min(a * (std::sqrt(0.25 * dt * dt + 2.0 * d / a) - 0.5 * dt), d / dt);
    v_des = std::clamp(v_target, -lim.max_velocity, lim.max_velocity) + std::copysign(v_brake, e);
  }
  v_des = std::clamp(v_des, -lim.max_velocity, lim.max_velocity);
  *v += std::clamp(v_des - *v, -a * dt, a * dt);
  *q += *v * dt;
}

// One step of a controlled stop: decelerate at max_acceleration to zero speed, then hold.
inline void StopStep(const AxisLimits& lim, double dt, double* q, double* v) {
  const double dv = lim.max_acceleration * dt;
  *v = std::abs(*v) <= dv ? 0.0 : *v - std::copysign(dv, *v);
  *q += *v * dt;
}

struct PlanarLimits {
  double max_speed = 1.0;       // |(vx, vy)| [m/s]
  double max_accel = 1.0;       // |d(vx, vy)/dt| [m/s^2]
  double max_yaw_rate = 1.5;    // [rad/s]
  double max_yaw_accel = 2.0;   // [rad/s^2]
};

struct PlanarVelocity {
  double vx = 0, vy = 0, psi_dot = 0;  // [m/s, m/s, rad/s]
};

// Flags raised by LimitPlanarVelocity.
enum PlanarLimitFlag : unsigned {
  kPlanarSpeedLimited = 1u << 0,
  kPlanarAccelLimited = 1u << 1,
};

// Moves `current` one step dt towards `desired` within the limits; returns the new velocity.
// Non-finite desired values are treated as zero (stop). *flags (if given) gets PlanarLimitFlag bits.
inline PlanarVelocity LimitPlanarVelocity(PlanarVelocity desired, const PlanarVelocity& current,
                                          const PlanarLimits& lim, double dt,
                                          unsigned* flags = nullptr) {
  unsigned f = 0;
  if (!std::isfinite(desired.vx) || !std::isfinite(desired.vy) || !std::isfinite(desired.psi_dot))
    desired = PlanarVelocity{};
  const double speed = std::hypot(desired.vx, desired.vy);
  if (speed > lim.max_speed) {
    desired.vx *= lim.max_speed / speed;
    desired.vy *= lim.max_speed / speed;
    f |= kPlanarSpeedLimited;
  }
  if (std::abs(desired.psi_dot) > lim.max_yaw_rate) {
    desired.psi_dot = std::copysign(lim.max_yaw_rate, desired.psi_dot);
    f |= kPlanarSpeedLimited;
  }
  PlanarVelocity out = desired;
  const double dvx = desired.vx - current.vx, dvy = desired.vy - current.vy;
  const double dv = std::hypot(dvx, dvy), dv_max = lim.max_accel * dt;
  if (dv > dv_max) {
    out.vx = current.vx + dvx * dv_max / dv;
    out.vy = current.vy + dvy * dv_max / dv;
    f |= kPlanarAccelLimited;
  }
  const double dw = desired.psi_dot - current.psi_dot, dw_max = lim.max_yaw_accel * dt;
  if (std::abs(dw) > dw_max) {
    out.psi_dot = current.psi_dot + std::copysign(dw_max, dw);
    f |= kPlanarAccelLimited;
  }
  if (flags) *flags = f;
  return out;
}

// First-order low-pass coefficient for a cutoff frequency at sample time dt (exact
// discretisation of 1/(tau s + 1)): y += alpha (x - y). cutoff <= 0 gives 1 (no filtering).
inline double LowPassAlpha(double cutoff_hz, double dt) {
  return cutoff_hz <= 0 ? 1.0 : 1.0 - std::exp(-2.0 * M_PI * cutoff_hz * dt);
}

}  // namespace tp::remote
