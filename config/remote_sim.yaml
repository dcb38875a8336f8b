# tp-remote-sim: the remote robot's process. Paths are relative to this file.
# The world (every backend): the robot model, the scene, where the base starts.
robot_file: remote_robot.yaml       # robot model, shared with tp-teleop-arm
scene_file: scenes/room5x5.yaml     # environment (meshes, poses, masses)
base:
  # X_W'B at start: x [m], y [m], psi [deg]. Where tp-master-sim puts the platform for
  # config/scenarios/paper_path.yaml (facing the operator at S, south), with the box between the hands.
  initial_pose: [-1.75, -1.19, -90]
# The node (the safety around any robot).
backend: bullet                     # the robot, one of the sections below: bullet (the physics) or
                                    # kinematic (ideal tracking within the limits, no contact: tests,
                                    # dry runs); a driver adds its name and its own section
timeouts:                           # stale commands -> controlled stop and hold
  arm_command_s: 0.02
  base_command_s: 0.1
publish:
  state_rate_hz: 1000               # REMOTE_STATE
  heartbeat_rate_hz: 10
loop:
  max_catch_up_steps: 2             # robot periods per cycle at most when behind real time (a late
                                    # wake-up is caught up over the next cycles, not in one long cycle)
  catch_up_backlog_s: 0.1           # of a longer stall, this much stays owed and is caught up over
                                    # the next cycles; the rest is given up (the simulation runs late)
# Each backend's own settings; only the selected one's section is read.
bullet:
  physics:
    time_step_s: 0.001              # one step per cycle (1 kHz)
    solver_iterations: 50           # sequential-impulse iterations per step
    solver_residual_threshold: 1.0e-10  # ... at most: it stops early once converged this far (0: never);
                                    # free steps stop after ~13, but holding the box it is never
                                    # reached and every step runs all 50 (BENCHMARKS.md, RemoteSimJammed)
    gravity_mps2: 9.81
    dynamic_margin_m: 0.001         # convex hulls of dynamic objects are inflated by this
    box_primitives: true            # a dynamic mesh that is a box collides as a box primitive (the
                                    # box-box detector, exact size; in the jammed bench its step costs
                                    # less than the hull's, BENCHMARKS.md); false: always the hull
    static_margin_m: 0.0            # static triangle meshes are exact
    profile_log_s: 0                # every this many simulated seconds log what the steps cost
                                    # (thread CPU per step, solver iterations and rows, contact
                                    # points, wall-clock real-time factor); 0: never
  arms:
    motor_time_constant_s: 0.01     # joint servo: position error decays with this time constant
  grasp:
    engage_grip: 0.5                # a touching hand grasps when grip >= this
    release_grip: 0.4               # and lets go when grip < this
    contact_tolerance_m: 0.005      # hand surface within this of an object counts as touching
    max_force_n: 300                # grip force of one hand beyond which the object slips out
    bandwidth_hz: 5                 # grip natural frequency for the held object (spring-damper);
                                    # stiffer grips destabilise the bilateral loop (teleop_arm.yaml)
    rotation_bandwidth_hz: 3        # ... for its orientation (a palm grip is soft in rotation)
    damping_ratio: 0.7
    max_torque_nm: 30               # grip torque beyond which the object slips out
  wrist_sensor:                     # Gaussian noise on the simulated wrist force/torque sensor
    noise_force_n: 0.05
    noise_torque_nm: 0.002
    seed: 1
kinematic:
  period_s: 0.001                   # one step per cycle (1 kHz)
