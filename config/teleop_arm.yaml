# tp-teleop-arm --side left|right: one remote arm follows one haptic handle. Every key is optional.
robot_file: remote_robot.yaml   # the remote robot model (shared with tp-remote-sim); relative to this file
site_offset: {x_m: 0, y_m: 0, yaw_deg: 0}   # X_W'W: where the operator room W lies in the remote world W'
rate_hz: 1000
clock: input                    # input: a cycle starts as a handle state or remote state arrives (the
                                # round trip waits for no timer slot here); timer: cycles at rate_hz
handle_stale_s: 0.02            # HAPTIC_<S>_STATE older than this: the remote arm holds
handle_max_age_s: 1.0           # HAPTIC_<S>_STATE sent longer ago than this (its utime through the clock
                                # offset tp-bridge estimates, less its uncertainty): the remote arm holds;
                                # without a bridge (one host, one LAN) there is no estimate and no check
remote_stale_s: 0.05            # REMOTE_STATE older than this: hold, feedback marked invalid
wrench_cutoff_hz: 40            # low-pass of the fed-back wrist wrench
wrench_force_max_n: 400         # bound of the fed-back force (the haptic arm bounds it again)
wrench_torque_max_nm: 40
velocity_scale: 1.0             # fraction of the remote joint speed/acceleration limits used
velocity_feedforward: true      # the joint references follow the hand target moving at the handle's
                                # velocity (HAPTIC_<S>_STATE v_WE_W, w_WE_W, less the remote base's
                                # motion); false: as a target at rest (they brake onto it and lag it by
                                # a distance growing with the square of the speed)
force_feedback_gain: 0.25       # scale of the fed-back wrench: the bilateral loop stays stable against
                                # stiff contacts when K * gain < 2 b / T (haptic damping b, loop delay T)
contact_yield:                  # contact force limit of the remote hand (0: off): beyond it the hand
  force_limit_n: 150            # target yields along the wrist force, so a squeeze or push settles at
  rate_mps_per_n: 0.002         # the limit (an integral limiter: offset rate per newton of excess)
  max_offset_m: 0.1             # farthest the hand target yields from the handle
  return_time_s: 1.0            # back to the handle with this time constant below the limit
grasp_force:                    # bimanual grasp (teleoperator/teleop/grasp.hpp): while both handles grip and
  enabled: false                # both hands hold the object, the squeeze between the hands (internal force
                                # along the hand-to-hand axis) follows the operator's squeeze on the handles
                                # (f_operator_W of both HAPTIC_<S>_STATE) / force_feedback_gain, and the
                                # object's weight and inertia are shared equally: each hand target gets an
                                # admittance offset, opposite and equal on the two sides. Off by default:
                                # on paper_path it doubled the remote hand error (docs/demo_history.md)
  engage_grip: 0.5              # both handles' grip at least this (remote_sim.yaml bullet.grasp.engage_grip)
  min_n: 30                     # squeeze target bounds [N]: 30 N holds the 3 kg box by friction (mu 0.6:
  max_n: 100                    # m g / 2 mu = 25 N); 100 N plus its weight and inertia stays well below the
                                # 300 N grip slip limit and below contact_yield's 150 N
  rate_mps_per_n: 0.002         # offset rate per newton of force error (as contact_yield: stable on the grip)
  max_offset_m: 0.06            # farthest the squeeze offset moves a hand from its handle target
  return_time_s: 3.0            # the offset returns with this time constant (the handle follows the hand)
  release_force_n: 5            # the operator opens: the grip command stays closed until the squeeze is
  release_timeout_s: 0.5        # below this (the object unloaded), or this long at most
base_lag_max_m: 0.15            # the hand follows the handle in the world, but at most this far from the
                                # handle's place on the platform mapped onto the measured remote base: a
                                # lagging base carries the hands along (0: world only)
passivity:                      # time-domain passivity of the channel to the handle (common/tdpa)
  enabled: true                 # admittance passivity controller: the hand target's motion is shortened per
                                # axis of W where it would give the environment more energy than the
                                # operator side put into the channel (false: energies observed only)
  drift_time_s: 0.5             # the target's drift from the handle returns with this time constant,
  drift_max_rate_mps: 0.1       # no faster than this, and only with energy the channel holds
  drift_max_rate_radps: 0.5
