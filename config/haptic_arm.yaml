# tp-haptic-arm: both ViSHaRD7 arms (tp-haptic-arm --side left|right --config config/haptic_arm.yaml).
# Every key is optional; the values below are the built-in defaults. SI units unless the key names
# another unit. Frames: docs/DEVELOPING.md (P platform, N_L/N_R arm bases, E handles). The operator
# simulation (tp-master-sim) reads this file too, for the model and the mountings
# (tp::LoadHapticArmConfig in master/haptic_arm/haptic_arm_config.hpp).

model:                      # tp::Vishard7Model (common/kinematics/vishard7.hpp)
  # Table 1 link lengths. l1 = stroke of the linear axis (sets the q1 limits below); the wrist
  # lengths only place the joint frames: the axes of joints 4-7 meet in the handle point E.
  l1_m: 0.6
  l2_m: 0.35
  l3_m: 0.35
  l4h_m: 0.2155
  l4v_m: 0.3411
  l5_m: 0.082
  l6_m: 0.2155
  l7_m: 0.0654
  lead_m_per_rev: 0.01      # eq. (4): q1 = 2 pi / 0.01 * z
  q4_0_rad: 0.0             # decoupling q4 = q4_0 - (q2 + q3)
  joints:
    # q1 in metres of handle travel (converted with eq. 4): the stroke l1 centred on z_N = 0,
    # 0.895 m/s = 5370 rpm x 10 mm/rev (Sec. 3.1), 9.2 m/s^2 (Table 2).
    q1: {min_m: -0.3, max_m: 0.3, v_max_m_s: 0.895, a_max_m_s2: 9.2}
    # SCARA. q3 is eq. (6) modulo 2 pi: q3 = 0 stretched (Fig. 3), the working elbow has q3 < 0.
    # Speed limits: only their ratio sets r_opt. qd3/qd2 = 1.61 gives r_opt = 0.420 m (Fig. 8);
    # the scale is chosen so that sigma_min(r_opt) = 1.10 m/s, Table 2's horizontal speed.
    # Acceleration limits in the same ratio give 13.5 m/s^2 at r_opt (Table 2).
    q2: {min_deg: -95, max_deg: 180, v_max_rad_s: 3.7, a_max_rad_s2: 45.5}
    q3: {min_deg: -165, max_deg: -10, v_max_rad_s: 5.95, a_max_rad_s2: 73.2}
    q4: {min_deg: -95, max_deg: 180, v_max_rad_s: 10.0, a_max_rad_s2: 120}
    # Wrist (Table 2, rot. workspace/velocity/acceleration): q5 = alpha (pitch), q6 = 90 - beta
    # (yaw +-60 deg keeps away from the singularity cos(beta) = 0), q7 = gamma (roll).
    q5: {min_deg: -360, max_deg: 360, v_max_rad_s: 4.3, a_max_rad_s2: 183}
    q6: {min_deg: 30, max_deg: 150, v_max_rad_s: 4.3, a_max_rad_s2: 183}
    q7: {min_deg: -360, max_deg: 360, v_max_rad_s: 8.9, a_max_rad_s2: 318}
  workspace:                # half cylinder (Sec. 3.1), intersected with the joint limits
    r_min_m: 0.10           # keeps away from x = y = 0
    r_max_m: 0.69
    x_min_m: 0.0            # x_N >= 0: the half facing the operator
  peak:                     # Table 2
    force_horizontal_N: 155
    force_vertical_N: 533
    torque_pitch_yaw_Nm: 11
    torque_roll_Nm: 4.8
    v_horizontal_m_s: 1.1
    v_vertical_m_s: 0.895
    w_pitch_yaw_rad_s: 4.3
    w_roll_rad_s: 8.9
    a_horizontal_m_s2: 13.5
    a_vertical_m_s2: 9.2
    wdot_pitch_yaw_rad_s2: 183
    wdot_roll_rad_s2: 318

admittance:                 # eq. (1) with damping; Euler's equations in E (x roll, y pitch, z yaw)
  mass_horizontal_kg: 3.0
  mass_vertical_kg: 3.0
  damping_horizontal_Ns_m: 25.0
  damping_vertical_Ns_m: 25.0
  inertia_kgm2: [0.02, 0.02, 0.02]
  damping_rot_Nms_rad: [0.1, 0.1, 0.1]

walls:                      # springs in a band inside the workspace boundary and joint limits
  margin_m: 0.03
  stiffness_N_m: 3000
  damping_Ns_m: 150
  margin_rad: 0.15
  stiffness_Nm_rad: 20
  damping_Nms_rad: 1.0

sensor:                     # JR3 force/torque sensor in the handle frame E
  dead_band_N: 0.5
  dead_band_Nm: 0.02
  handle_mass_kg: 0.3       # mass beyond the sensor (gravity compensation)
  handle_com_E_m: [0, 0, 0]
  offset_force_N: [0, 0, 0] # used as is when tare_on_start is false
  offset_torque_Nm: [0, 0, 0]
  tare_on_start: true       # average the offset at start (the handle must be free meanwhile)
  tare_duration_s: 0.2
  gravity_m_s2: 9.81

timeouts:
  sensor_s: 0.02            # stale HAPTIC_<S>_SENSOR: hold (a real in-process driver: ~0.003)
  platform_s: 0.05          # stale PLATFORM_STATE: keep the last pose, zero platform velocity
  feedback_s: 0.05          # stale REMOTE_<S>_WRENCH: drop the feedback term

passivity:                  # time-domain passivity of the channel to the remote hand (common/tdpa)
  enabled: true             # impedance passivity controller: scales the rendered remote wrench down per
                            # axis of W where it would give the handle more energy than the remote side
                            # put into the channel (REMOTE_<S>_WRENCH energy_in_J)

device:                     # the arm behind tp-haptic-arm (master/haptic_arm/device.hpp)
  backend: sim              # sim: HAPTIC_<S>_SENSOR / HAPTIC_<S>_COMMAND over LCM (tp-master-sim);
                            # ideal: in-process, joints follow the commands within the limits,
                            # no operator input (tests; loop.clock falls back to timer)

loop:
  period_s: 0.001
  clock: sensor             # sensor: a cycle starts as each HAPTIC_<S>_SENSOR arrives (device-clocked,
                            # no waiting for a timer slot); timer: the loop's own 1 kHz clock
  heartbeat_hz: 10
  rate_limit_margin: 1.2    # q_ref moves at most 1.2 x qd_max x dt per cycle

# Arm bases in P (DEVELOPING.md): N_L at (n_P, -d_P/2), N_R at (n_P, +d_P/2), d_P = 0.5 m,
# n_P = 0.15 m, base height 0.95 m, axes parallel to P. q1 = 0 puts the handle at the base height;
# the sim starts on the circle r_opt straight ahead (HomeConfiguration).
left:
  mounting: {p_PN_P_m: [0.15, -0.25, 0.95], yaw_PN_rad: 0.0}
right:
  mounting: {p_PN_P_m: [0.15, 0.25, 0.95], yaw_PN_rad: 0.0}
