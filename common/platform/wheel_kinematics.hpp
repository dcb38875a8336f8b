#pragma once
// Wheel kinematics of the omnidirectional platform with four steered and driven wheels
// (section 4.2, eq. 11): a platform velocity (xdot, ydot, psidot) in P is written as an admissible
// wheel configuration (eta, zeta, omega) on the unit sphere, from which each wheel's steering angle
// phi_i and speed v_i follow. The inverse (least squares from the wheel velocity vectors) is the
// odometry. SteeringCoordinator keeps the commanded configuration admissible while the wheels
// turn.
#include <array>

#include <Eigen/Core>

#include "common/platform/platform_geometry.hpp"

namespace tp {

using WheelArray = std::array<double, kPlatformWheels>;

// Admissible wheel configuration: azimuth eta (direction of translation) [rad], altitude zeta
// (share of rotation, +-pi/2 = pure rotation) [rad], generalised velocity omega >= 0 [m/s].
struct SphereVelocity {
  double eta = 0, zeta = 0, omega = 0;
};

// (xdot, ydot, psidot) -> (eta, zeta, omega) with omega = |(xdot, ydot, psidot / kappa)|, so
// |omega| = |v| for translations and |kappa omega| = |psidot| for rotations. kappa > 0 [1/m].
SphereVelocity ToSphere(const Eigen::Vector3d& v, double kappa);
Eigen::Vector3d FromSphere(const SphereVelocity& s, double kappa);

// eq. (11): velocity vector v_i (cos phi_i, sin phi_i) of the wheel at p_PW (in P).
Eigen::Vector2d WheelVelocity(const SphereVelocity& s, const Eigen::Vector2d& p_PW, double kappa);

// The same from (xdot, ydot, psidot) directly: (xdot - psidot y, ydot + psidot x).
Eigen::Vector2d WheelVelocity(const Eigen::Vector3d& v, const Eigen::Vector2d& p_PW);

// Steering angle and speed that realise wheel velocity w, choosing among phi + k pi (k = -2..2)
// the angle nearest `phi_prev` within [-phi_max, phi_max] (a wheel drives backwards rather than
// turn by 180 deg); returns false and keeps phi_prev (speed 0) when |w| < min_speed.
bool WheelAngleAndSpeed(const Eigen::Vector2d& w, double phi_prev, double phi_max,
                        double min_speed, double* phi, double* speed);

// Least-squares platform velocity (xdot, ydot, psidot) in P from the wheels' measured angles and
// speeds (weight 0 drops a wheel; at least two wheels with weight > 0 are needed, else zero and
// false). *residual_rms [m/s]: RMS misfit of the wheel velocity vectors (slip, non-admissible
// configuration), if given.
bool PlatformVelocityFromWheels(const WheelGeometry& g, const WheelArray& angle,
                                const WheelArray& speed, const WheelArray& weight,
                                Eigen::Vector3d* v, double* residual_rms = nullptr);

// Instantaneous centre of rotation in P of a motion with psidot != 0; false for translations.
bool InstantaneousCentre(const Eigen::Vector3d& v, Eigen::Vector2d* c);

// kappa_G default: 1 / (largest wheel distance from the centre), so the fastest wheel runs at
// |omega| in pure rotation as in pure translation.
double DefaultKappa(const WheelGeometry& g);

struct SteeringConfig {
  double rate_limit = 2.8;         // commanded steering rate of any wheel while moving [rad/s]
  double sphere_rate_max = 4.0;    // bound on the configuration's motion on the sphere [rad/s]
  double align_full_error = 0.1;   // measured-vs-commanded steering error for full speed [rad]
  double align_stop_error = 0.5;   // error at which the wheels stop driving [rad]
  // A wheel slower than this counts in the alignment gate in proportion to its speed, so that a
  // slow wheel far from its command (turning round) slows the platform to the speed at which its
  // error is allowed instead of stopping it; then every wheel drives the projection of its velocity
  // on the heading it has. 0: every error counts in full at any speed [m/s].
  double align_speed = 0.2;
  double rest_speed = 0.01;        // |omega| below which the platform counts as resting [m/s]
  // After resting this long with nothing asked of it, the platform parks its wheels in the
  // translation configuration along x_P (steering angle 0 or pi), from which it follows an
  // operator walking towards or away from it at once (driving backwards needs no steering).
  // 0: the wheels stay where the last motion left them. Off by default: in the closed loop with
  // the simulated modules, resuming after parking moved the platform backwards by about 0.2 m in
  // one step (test/platform EstopDecelerates... with park_after_s 0.5); not understood yet.
  double park_after_s = 0.0;
  // Unwinding: a wheel steered far round (past unwind_angle of its +-steer_angle_max) must sooner
  // or later turn by 180 deg to go on, and when the range runs out that stops the platform at
  // whatever speed it has. While the platform is slow (|omega| < unwind_speed) the coordinator
  // therefore turns the configuration the other way (driving backwards) when that keeps every
  // wheel within +-unwind_angle and the usual way does not, and at rest with nothing asked it
  // turns wound wheels to their other angle (phi -+ pi) on the spot (at rest while a motion is
  // asked they take the shortest way within the whole range). 0: off. unwind_angle must be >= pi/2 (every
  // wheel direction has an angle within +-pi/2).
  double unwind_angle = 1.75;  // [rad] (100 deg)
  double unwind_speed = 0.3;   // [m/s]
  // Turning a wheel round while moving. A wheel next to the instantaneous centre of rotation is
  // slow: its share of the fastest wheel's speed is small. Such a light wheel (share below
  // flip_share) can turn round (by pi, driving the other way) without the platform waiting: its
  // drive speed is the desired wheel velocity projected on its measured heading, so meanwhile it
  // misdirects at most its own small velocity. Planning ahead for the range: a light wheel whose
  // direction is turning (towards one end of the range, at its low-passed rate) and that has less
  // than pi of range left that way is turned round to its other angle, which has pi more, so
  // that it is not caught at the end of its range when it is fast (where the platform would have
  // to stop). Wheels below flip_share also do not limit the configuration's steering rate, and
  // their steering error counts in the alignment gate only in proportion to how far above
  // flip_share their share is (fully from 2 flip_share). A wheel that would leave its range is
  // turned round while moving if its share is below 2 flip_share. In a translation (every wheel's
  // share at least 2 flip_share) all wheels are turned round together, each driving the projection
  // of its velocity on its heading: they stay parallel, so the platform goes on along their common
  // heading at the speed the alignment gate allows, slowing to rest only as they pass the right
  // angle. Otherwise a heavier wheel at the end of its range stops the platform, which turns it
  // round at rest. 0: off (every wheel counts fully; the range's end stops the platform). < 0.5.
  double flip_share = 0.45;
  double flip_horizon_s = 1.0;             // ... or turned past 90 deg and at the end of its range
                                           // within this time at its present rate [s]
  double flip_rate_time_constant_s = 0.2;  // low-pass of a wheel direction's turning rate [s]
  // The speed |omega| grows by at most this per second, so that a demand given while the wheels
  // were still turning is taken up at the controller's acceleration once they are round.
  // PlatformCycle sets controller.accel_max. 0: unbounded. (A reversal always brakes through
  // rest at the wheels' accel_max.)
  double accel_max = 0.0;  // [m/s^2]
};

struct WheelCommand {
  WheelArray angle{};   // steering angles phi_i [rad]
  WheelArray speed{};   // wheel ground speeds v_i [m/s]
  Eigen::Vector3d v_cmd = Eigen::Vector3d::Zero();  // platform velocity these realise, in P
  bool steering_wait = false;  // slowed or held because the wheels have not turned yet
  bool speed_limited = false;  // scaled down so no wheel exceeds its speed limit
  bool braking = false;        // no rate-limited step to the demand: braking to rest to turn there
  int gate_wheel = -1;         // the wheel whose steering error slowed the platform (-1: none)
};

// Turns desired platform velocities into wheel setpoints that stay an admissible configuration
// (all wheel normals through one point) at every cycle:
//  - the commanded configuration u (unit vector (cos zeta cos eta, cos zeta sin eta, sin zeta))
//    moves towards the desired one along a great circle, by at most sphere_rate_max dt and so
//    that no wheel's steering angle changes faster than rate_limit; when the desired direction
//    is more than 90 deg away the platform drives it backwards (omega < 0) instead of steering;
//  - at rest it moves the same way (so a demand that keeps changing direction still gets the
//    platform going); only where no rate-limited step exists (a wheel next to the instantaneous
//    centre) it jumps at rest and the wheels turn on the spot, and a moving platform brakes to
//    rest (at accel_max) to get there; after park_after_s at rest with nothing asked, it goes to
//    the x_P translation (parking);
//  - the speed is the desired speed projected on u (negative, the other way along u, while u
//    turns towards a demand more than 90 deg away), growing at most at accel_max and reversing
//    through rest at the wheels' acceleration, scaled down while any wheel's measured angle
//    lags its command (full speed below align_full_error, zero above align_stop_error; a wheel
//    slower than align_speed counts in proportion to its speed, so the platform slows to the
//    speed at which the error is allowed), and so that no wheel exceeds geometry.speed_max.
// Never allocates or throws.
class SteeringCoordinator {
 public:
  SteeringCoordinator(const WheelGeometry& geometry, double kappa, const SteeringConfig& config);
  // Initialises the commanded angles from measured ones (the first command turns from there).
  void Reset(const WheelArray& measured_angle);
  // v_des: desired (xdot, ydot, psidot) in P; measured steering angles; dt > 0 [s].
  WheelCommand Update(const Eigen::Vector3d& v_des, const WheelArray& measured_angle, double dt);
  const Eigen::Vector3d& configuration() const { return u_; }  // the unit vector u
  double omega() const { return omega_; }

 private:
  // Wheel angles of configuration u relative to the previous commanded angles; returns the
  // largest angle change [rad]. signs_: +1 forward, -1 backward per wheel, valid_: |w_i| > 0.
  // *out_of_range (if given): some valid wheel, followed continuously, would leave the steering
  // range (its angle within the range is the other one, about pi away).
  // Wheels whose share of the fastest wheel's speed is below flip_share are left out of the
  // largest change and of *out_of_range (they may turn round while moving); *share (if given):
  // each wheel's share. In a translation whose wheels can all turn round together
  // (TurnRoundTogether) the angles are those turned round, the change is 0 and nothing is out of
  // range.
  double Angles(const Eigen::Vector3d& u, WheelArray* angle, WheelArray* sign,
                std::array<bool, kPlatformWheels>* valid, bool* out_of_range = nullptr,
                WheelArray* share = nullptr) const;
  // Whether the wheels' shares of the fastest wheel's speed are those of a translation, or
  // nearly: every one at least 2 flip_share (the centre of rotation far away; false when
  // flip_share is 0).
  bool Translation(const WheelArray& share) const;
  // A translation whose wheels would leave their range turns them all round together while
  // moving: each valid wheel not round already to its other angle (by pi, driving the other way),
  // if that is within the range for all of them (else false, nothing changed).
  bool TurnRoundTogether(const std::array<bool, kPlatformWheels>& valid, WheelArray* angle,
                         WheelArray* sign) const;
  // Planning ahead over the range: turns light wheels round that are running out of range in
  // the direction they turn (SteeringConfig::flip_share). Updates the direction rates.
  void PlanTurnRounds(const Eigen::Vector3d& u, const WheelArray& share,
                      const WheelArray& measured_angle, double dt, WheelArray* angle,
                      WheelArray* sign);
  // Whether the wheels, followed continuously from their present commanded angles along the
  // great circle from u_ to `to`, stay within +-limit all the way (false for a path of ~180 deg,
  // whose great circle is not defined).
  bool PathStaysWithin(const Eigen::Vector3d& to, double limit) const;

  // What one cycle asks for: the unit configuration to drive and the signed speed along it.
  struct Demand {
    Eigen::Vector3d u = Eigen::Vector3d::UnitX();  // desired configuration (unit vector)
    double omega = 0;      // signed speed along u [m/s] (< 0: u driven backwards)
    double magnitude = 0;  // |v_des| on the sphere [m/s] (<= 1e-9: nothing asked)
  };
  // The wheels of the commanded configuration, as Angles() computes them.
  struct WheelSet {
    WheelArray angle{}, sign{}, share{};
    std::array<bool, kPlatformWheels> valid{};
    bool translation = false;  // every wheel at least 2 flip_share of the fastest
  };
  // The stages of Update(), in order:
  // the desired configuration, or its opposite driven backwards when that is nearer u_;
  Demand DesiredConfiguration(const Eigen::Vector3d& v_des) const;
  // unwinding (SteeringConfig::unwind_angle): the other way round when only that keeps the
  // wheels within range while slow; sets the steering range of this cycle (range_);
  void ApplyUnwinding(bool resting, Demand* demand);
  // moves u_ towards the demand at the rate the wheels can follow (or parks it); false when no
  // rate-limited step exists (a wheel next to the instantaneous centre or at its range's end);
  bool StepConfiguration(const Demand& demand, bool resting, double dt);
  // the speed's change: growth at accel_max, a reversal braking through rest;
  double RampSpeed(double omega, double dt) const;
  // brakes |omega| to rest at the wheels' acceleration (moving while no step exists);
  double BrakeToRest(double omega, double dt) const;
  // the alignment gate: 1 while the measured angles follow, down to 0 at align_stop_error;
  double AlignmentScale(const WheelSet& wheels, const WheelArray& measured_angle, double omega,
                        int* gate_wheel) const;
  // limits omega so no wheel exceeds speed_max and writes the wheel setpoints; returns omega.
  double DriveWheels(double omega, const WheelSet& wheels, const WheelArray& measured_angle,
                     WheelCommand* out) const;
  // How much a wheel's steering error counts in the gate, from its share (flip_share).
  double ErrorWeight(double share) const;

  WheelGeometry g_;
  double kappa_;
  SteeringConfig c_;
  Eigen::Vector3d u_{1, 0, 0};
  double omega_ = 0;
  double rest_s_ = 0;   // time at rest with nothing asked [s]
  WheelArray angle_{};  // previous commanded angles
  double range_ = 0;    // steering range the angles are chosen in this cycle [rad]
  WheelArray direction_{};       // each wheel's direction followed continuously [rad]
  WheelArray direction_rate_{};  // its low-passed turning rate [rad/s]
  bool direction_known_ = false;
  bool backward_ = false;        // the last demand was driven backwards (omega < 0)
};

}  // namespace tp
