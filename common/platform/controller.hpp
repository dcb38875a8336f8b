#pragma once
// Platform controller (section 4.4): a linear P-controller from the optimal relative pose to the
// desired platform velocity, with a small dead band and velocity and acceleration limiters. Beyond
// the paper, the optimal pose's own velocity (the operator walking) can be fed forward
// (PlatformCycle), so the platform does not lag a walking operator by v / gain.
// Velocities are (xdot, ydot, psidot) of P expressed in P [m/s, m/s, rad/s].
#include <Eigen/Core>

namespace tp {

struct ControllerConfig {
  double gain_translation = 2.0;     // [1/s]
  double gain_rotation = 2.0;        // [1/s]
  double deadband_translation = 0.01;  // [m]
  double deadband_rotation = 0.0175;   // [rad] (1 deg)
  double min_speed = 0.005;          // P outputs with |(xdot, ydot, psidot / kappa)| below this
                                     // count as zero, so the wheels are not re-steered to creep
                                     // the last millimetres out of the dead band [m/s]
  double speed_max = 0.8;            // translational speed bound [m/s], <= kPlatformTopSpeed
  double yaw_rate_max = 1.0;         // [rad/s]
  double accel_max = 2.0;            // translational acceleration bound [m/s^2]
  double yaw_accel_max = 4.0;        // [rad/s^2]
  double stop_decel = 1.5;           // deceleration of a controlled stop [m/s^2]
  double stop_yaw_decel = 3.0;       // [rad/s^2]
  double feedforward = 1.0;          // share of the optimal pose's velocity added to the P output
                                     // (0: the paper's pure P-controller)
  double feedforward_time_constant = 0.1;  // first-order low-pass on that velocity [s]
};

// P-controller with a continuous dead band: the translation error e (x, y) gives
// K_t max(0, |e| - db_t) e/|e|, the heading error likewise with K_r and db_r, so the output is
// zero inside the band and continuous at its border. *in_deadband: both errors inside.
Eigen::Vector3d PoseToVelocity(const Eigen::Vector3d& rel_pose, const ControllerConfig& c,
                               bool* in_deadband);

// Bounds |(xdot, ydot)| <= speed_max (direction kept) and |psidot| <= yaw_rate_max. *limited
// tells whether anything was cut.
Eigen::Vector3d LimitVelocity(const Eigen::Vector3d& v, double speed_max, double yaw_rate_max,
                              bool* limited);

// Bounds the change from v_prev over dt: |d(xdot, ydot)| <= accel dt (as a vector),
// |d psidot| <= yaw_accel dt. dt > 0.
Eigen::Vector3d LimitAcceleration(const Eigen::Vector3d& v, const Eigen::Vector3d& v_prev,
                                  double dt, double accel, double yaw_accel, bool* limited);

}  // namespace tp
