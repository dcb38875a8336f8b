# The remote mobile teleoperator: omnidirectional base B with two ViSHaRD7-like arms.
# Shared by tp-remote-sim (its physics model) and tp-teleop-arm (its inverse kinematics), so a
# controller and the robot it drives always agree. A real robot driver ships its own copy.
# Units: SI; angles in degrees where the key says _deg. Frames: docs/DEVELOPING.md.
base:
  length_m: 0.6            # chassis footprint along x_B
  width_m: 0.6             # along y_B
  top_m: 0.5               # chassis top above the floor
  clearance_m: 0.02        # chassis bottom above the floor (wheels are not modelled)
  mass_kg: 80              # chassis without the arms
  max_speed_mps: 1.0       # drive limits the robot enforces on REMOTE_BASE_COMMAND
  max_accel_mps2: 2.0      # as the operator platform's (platform.yaml controller.accel_max), so the base
  max_yaw_rate_radps: 1.5  # keeps up with it (with 1.0 and 2.0 it lagged; docs/demo_history.md, issue 20)
  max_yaw_accel_radps2: 4.0
  max_force_n: 1500        # drive force limit per axis x, y (what the base pushes an obstacle with)
  max_torque_nm: 600       # drive yaw torque limit
mounting:                  # like the operator's haptic arms: A_L/A_R at (n_P, -/+ d_P/2) in B
  height_m: 0.9            # base height of the arm frames A above the floor
  spacing_m: 0.5           # d_P
  offset_m: 0.15           # n_P
arm:                       # both arms; the right arm mirrors the elbow side
  l2_m: 0.35               # SCARA links (Tab. 1)
  l3_m: 0.35
  wrist_drop_m: 0.20       # SCARA plane above the hand point H (vertical wrist link)
  q4_0_deg: 0              # wrist yaw q2 + q3 + q4 held by the inverse function
  elbow: outward           # outward | inward (left elbow towards -y_B when outward)
  reach_min_m: 0.10        # admissible distance of H from the q2 axis (off the x = y = 0 singularity)
  reach_max_m: 0.68        # (off the stretched singularity at l2 + l3)
  wrist_beta_max_deg: 80   # |q6| the inverse function clamps to (wrist singularity at 90 deg)
  linear_axis_m: [-0.35, 0.35]                 # q1 range = hand height relative to A
  joint_min_deg: [-170, -170, -360, -360, -85, -360]   # q2..q7
  joint_max_deg: [170, 170, 360, 360, 85, 360]
  max_velocity: [0.9, 2.5, 3.0, 4.3, 4.3, 4.3, 8.9]            # q1 [m/s], q2..q7 [rad/s]
  max_acceleration: [9.2, 30, 40, 120, 183, 183, 318]          # [m/s^2, rad/s^2]
  max_effort: [600, 150, 80, 20, 11, 11, 4.8]                  # motor limits [N, N m]
  link_mass_kg: [3.0, 4.0, 3.0, 1.0, 0.5, 0.5, 1.0]            # carriage, links 2-3, wrist, hand
  home_hand_m: [0.45, 0.0, 0.05]           # left hand in A at start-up; the right hand mirrors y
hand:                      # a sphere around H; contact force = stiffness * penetration (+ damping)
  radius_m: 0.04
  contact_stiffness_npm: 20000
  contact_damping_nspm: 200
  friction: 1.0
