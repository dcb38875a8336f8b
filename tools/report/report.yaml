# tp-report configuration: every key is optional; the values below are the defaults.
# Use: tp-report SESSION --config tools/report/report.yaml   (unknown keys are errors)

path:                      # operator path length (distance_m, duration_s, avg_speed_mps)
  smoothing_window_s: 0.2  # centred moving average of the torso track [s] (0: none)
  step_m: 0.01             # decimation step: a point counts once it is this far from the last one [m]

arm_config: ""             # haptic-arm config whose `model:` gives the arm model (map, r_opt, workspace);
                           # "" = $TP_ROOT/config/haptic_arm.yaml if it exists, else built-in defaults

workspace:                 # arm workspace in the arm base frame N (workspace_limit_fraction)
  # r_min_m, r_max_m, z_min_m, z_max_m, x_min_m: default from the arm model (r 0.10..0.69 m,
  # z -0.3..0.3 m, x_N >= 0 with the shipped config/haptic_arm.yaml); set them here to override.
  limit_margin_m: 0.02     # "within 2 cm of the boundary" [m]

max_gap_s: 0.2             # a longer gap in a stream counts as no data [s]

hand_error:
  max_gap_s: 0.1           # largest gap between handle samples to interpolate across [s]

remote_config: ""          # teleop-arm config whose robot_file and site_offset give the remote robot
                           # (hand_error_breakdown); "" = $TP_ROOT/config/teleop_arm.yaml if it exists

real_time_factor:
  window_s: 1.0            # the simulation's real-time factor over windows of this length [s]
  machine_pause_min_s: 0.01  # the loop's 1 kHz streams all silent this long: the machine stopped (the
                           # windows overlapping it are left out of worst_without_pauses) [s]

box:                       # box_dropped
  name: box                # object name in REMOTE_STATE
  lift_m: 0.05             # carried when this much above its resting height [m]
  down_m: 0.02             # down again when less than this above its resting height [m]
  goal_radius_m: 0.5       # "at the goal": within this horizontal distance [m]
  # goal_xy: [2.0, 2.0]    # overrides the goal from the scenario (the path's end point)

room:                      # drawing: the room, centred on W's origin
  size_x_m: 5.0
  size_y_m: 5.0

platform:                  # drawing: platform footprint
  length_m: 0.9            # along x_P
  width_m: 0.7             # along y_P
