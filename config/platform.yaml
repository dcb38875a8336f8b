# tp-platform: position optimisation, platform controller, wheel kinematics and the CAN wheel
# modules (master/platform/README.md). The `wheels` section describes the hardware and is also
# read by the simulated wheel modules in tp-master-sim. Every key is optional (defaults shown).

rate_hz: 250                 # control and CAN cycle [Hz], 250..500; bus load must stay < 60 %

wheels:                      # four steer-and-drive modules, order FL, FR, RL, RR (front = +x_P)
  positions:                 # steering axis positions in P [m]
    fl: [0.35, 0.30]
    fr: [0.35, -0.30]
    rl: [-0.35, 0.30]
    rr: [-0.35, -0.30]
  steer_angle_max: 2.9       # mechanical steering range |phi| [rad]
  steer_rate_max: 3.0        # [rad/s]
  steer_accel_max: 30.0      # [rad/s^2]
  speed_max: 1.8             # wheel ground speed [m/s]
  accel_max: 3.0             # wheel ground acceleration [m/s^2]
  encoder_counts_per_m: 20000

can:
  backend: lcm               # lcm (CAN_PLATFORM_TX/RX, simulation) | socketcan
  interface: can0            # SocketCAN interface (backend socketcan)
  bitrate: 1000000           # [bit/s], for the bus-load check
  status_timeout_s: 0.04     # a module whose STATUS is older than this is stale: the platform stops
  stale_recovery_s: 0.5      # such a stop clears once all modules answered again this long (0: only a reset)

strategy: manipulability     # manipulability (eq. 17-22) | arm_workspace (Fig. 10)

optimisation:
  d_P: 0.4                   # arm base spacing [m], used until both arms report p_PN_P
  n_P: 0.2                   # arm base offset along x_P [m], likewise
  coincident_distance: 0.02  # handles closer than this: keep the heading [m]
  reach_radius: 0.68         # horizontal reach of an arm from its base [m]

arm_workspace:               # semicircle around each shoulder, in front of the torso
  radius: 0.65               # human arm workspace radius [m]
  inner_radius_min: 0.25     # inner region: handles nearer the shoulder are pushed out to here [m]
  inner_radius_max: 0.50     # handles farther out are pulled in to here [m]
  inner_half_angle_deg: 80   # inner region: +-this much from the forward direction

controller:
  gain_translation: 2.0      # [1/s]; a P controller lags a walking operator by v / gain (0.15 m at 0.3 m/s)
  gain_rotation: 2.0         # [1/s]
  deadband_translation: 0.01 # [m]
  deadband_rotation_deg: 1.0
  min_speed: 0.005           # smaller P outputs count as zero: no re-steering to creep [m/s]
  speed_max: 0.8             # translational speed bound [m/s] (platform top speed 1.5 m/s)
  yaw_rate_max: 1.0          # [rad/s]
  accel_max: 2.0             # [m/s^2]; >= gain * speed: the limiter can brake what the P term asks. It steps
                             # from the last demand (not from what the wheels realised, so a demand given
                             # while they turn keeps pointing where the handles go); the steering takes the
                             # demand up at this rate
  yaw_accel_max: 4.0         # [rad/s^2]
  stop_decel: 1.5            # controlled stop (e-stop, stale inputs, wheel fault) [m/s^2]
  stop_yaw_decel: 3.0        # [rad/s^2]
  feedforward: 1.0           # share of the optimal pose's own velocity (the handles carried along by
                             # the operator's tracked torso) added to the P output; 0: the paper's
                             # pure P controller
  feedforward_time_constant_s: 0.1  # low-pass on that velocity [s]

kinematics:
  kappa: 0                   # kappa_G of eq. (11) [1/m]; 0: 1 / largest wheel radius

steering:
  rate_limit: 2.8            # commanded steering rate while moving [rad/s] (<= wheels.steer_rate_max)
  sphere_rate_max: 4.0       # motion of the wheel configuration on the unit sphere [rad/s]
  align_full_error: 0.1      # steering error below which the wheels drive at full speed [rad]
  align_stop_error: 0.5      # steering error at which they stop and wait [rad]
  align_speed: 0.2           # a wheel slower than this counts with its error in proportion to its speed:
                             # the platform slows to where a wheel turning round may be off, not to rest;
                             # every wheel then drives its velocity's projection on its heading
                             # (0: every error counts in full) [m/s]
  park_after_s: 0            # at rest this long: wheels to the x_P translation (0: off; see the note in
                             # wheel_kinematics.hpp: not yet safe with the simulated modules)
  unwind_angle_deg: 100      # slow (below unwind_speed), the wheels keep within +-this: the configuration
  unwind_speed: 0.3          # turns the way that does, and at rest with nothing asked wound wheels turn
                             # round on the spot (0: off; >= 90); where it turns the configuration the long way round while
                             # moving, the platform drives the demand's projection on the present one (the
                             # other way along it, reversing through rest at wheels.accel_max)
  flip_share: 0.45           # a wheel slower than this share of the fastest (the instantaneous centre near
                             # it) turns round (by 180 deg, driving the other way) while the platform moves:
                             # when it is turned past unwind_angle_deg the way its direction turns, or past
                             # 90 deg and at the end of its range within flip_horizon_s; it drives the
                             # projection on its heading meanwhile and counts in the alignment gate only above
                             # this share (fully from twice it); in a translation (every wheel at least twice
                             # this share) all wheels at the end of their range turn round together while
                             # the platform moves on. 0: off (the range's end stops the platform)
  flip_horizon_s: 1.0        # [s]
  flip_rate_time_constant_s: 0.2  # low-pass of each wheel direction's turning rate [s]

odometry:
  tracking_time_constant_s: 0.3  # complementary filter towards TRACKING_PLATFORM [s]
  tracking_max_age_s: 0.1        # older tracked poses are not fused [s]
  reset_distance: 0.5            # a tracked pose this far off resets the estimate [m]
  reset_angle_deg: 30

inputs:
  handle_timeout_s: 0.05     # HAPTIC_<S>_STATE older than this: stop
  operator_timeout_s: 0.2    # TRACKING_OPERATOR older than this: manipulability strategy
