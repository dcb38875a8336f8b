# tp-teleop-base: the remote base mirrors the operator platform. Every key is optional.
robot_file: remote_robot.yaml   # base limits come from the robot model; relative to this file
site_offset: {x_m: 0, y_m: 0, yaw_deg: 0}   # X_W'W, as in teleop_arm.yaml
rate_hz: 200
platform_stale_s: 0.1           # PLATFORM_STATE older than this: the base stops
platform_max_age_s: 1.0         # PLATFORM_STATE sent longer ago than this (through the clock offset tp-bridge
                                # estimates, less its uncertainty): the base stops; no bridge, no check
remote_stale_s: 0.1
gain_translation: 2.0           # P gain on the base pose error [1/s] (plus the platform's velocity)
gain_rotation: 2.0
limits:                         # at most the robot's own limits (remote_robot.yaml base.*)
  max_speed_mps: 1.0
  max_accel_mps2: 2.0           # the platform's accelerations (platform.yaml controller.*), so the base keeps up
  max_yaw_rate_radps: 1.5
  max_yaw_accel_radps2: 4.0
