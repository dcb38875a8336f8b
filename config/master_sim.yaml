# tp-master-sim: the operator side's physical world at 1 kHz (master/master_sim/README.md).
# Every key is optional; the values below are the defaults.
rate_hz: 1000                  # physics step rate
seed: 1                        # noise, drop-outs, path deviations (--seed overrides)
style: ""                      # walking style preset: nominal | unexperienced | experienced;
                               # "" = the scenario's (--style overrides)
max_catch_up_steps: 20         # steps per loop cycle at most when the process fell behind
truth_rate_hz: 100             # MASTER_SIM_TRUTH rate
command_timeout_s: 0.05        # HAPTIC_<S>_COMMAND older than this counts as a stale stream
haptic_arm_file: haptic_arm.yaml   # ViSHaRD7 model and mountings X_PN (as tp-haptic-arm); "" = defaults

arm_sim:                       # ViSHaRD7 mechanics and sensors (master/arm_sim/arm_sim.hpp)
  joint_bandwidth_hz: 25.0
  command_timeout_s: 0.05
  ft_noise_force_N: 0.05
  ft_noise_torque_Nm: 0.002

platform:                      # wheel modules (master/wheel_sim/platform_sim.hpp)
  platform_file: platform.yaml # wheel geometry and limits, shared with tp-platform
  steer_time_constant_s: 0.03
  drive_time_constant_s: 0.05
  setpoint_timeout_s: 0.1

can:                           # the wheel modules' end of the CAN bus
  backend: lcm                 # lcm (CAN_PLATFORM_TX/RX) | socketcan (with tp-platform on the same interface)
  interface: vcan0             # SocketCAN interface (backend socketcan)

operator:                      # the simulated human (frames: O torso, x forward, y left, z up)
  torso_height_m: 1.30         # tracked torso target above the floor
  p_OSl_O: [0.0, 0.19, 0.15]   # shoulders, as tp-tracking's body_model
  p_OSr_O: [0.0, -0.19, 0.15]
  p_OHd_O: [0.0, 0.0, 0.40]    # head target
  p_OLh_O: [0.37, 0.25, -0.35] # where the hands hold the handles
  p_ORh_O: [0.37, -0.25, -0.35]
  reach:                       # human arm workspace (Fig. 10a): half ball in front of each shoulder
    reach_max_m: 0.65
    reach_min_m: 0.15
    behind_m: 0.05
  hand_stiffness_N_m: 400      # hand spring-damper between hand target and handle
  hand_damping_Ns_m: 40
  hand_force_max_N: 80
  wrist_stiffness_Nm_rad: 6
  wrist_damping_Nms_rad: 0.2
  wrist_torque_max_Nm: 3
  squeeze_m: 0.015            # gripping, the hands aim this much closer together: they press the box
  wait_error_start_m: 0.08     # the operator slows down when a handle lags this far ...
  wait_error_stop_m: 0.20      # ... and waits when it lags this far
  style: {facing_window_m: 2.0}  # overrides of the style preset (speed_mps, corner_cut_m, ...): the
                               # torso turns over 2 m of path (into the circle facing E: 90 deg)

tracker:                       # simulated DTrack system -> tp-tracking over UDP
  rate_hz: 60
  host: 127.0.0.1              # tp-tracking's address (or a multicast group)
  port: 5000                   # tp-tracking's udp.port (--dtrack-port overrides)
  multicast_ttl: 0
  X_WT: {xyz: [-2.5, -2.5, 0.0], rpy_deg: [0, 0, 0]}   # must match config/tracking.yaml
  resolution_m: 0.001          # Sec. 5.1: tracking resolution about 1 mm
  position_noise_m: 0.0003
  angle_noise_rad: 0.001
  dropout_probability: 0.01    # per body and frame
  occlusion_rate_hz: 0.05      # per body: occlusions per second ...
  occlusion_duration_s: 0.15   # ... this long
  report_untracked: false      # list missing bodies with quality -1 instead of leaving them out
  ids: {operator_torso: 0, operator_head: 1, platform: 2}   # must match config/tracking.yaml
  X_PB: {xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}               # platform target in P (tracking X_RB)
