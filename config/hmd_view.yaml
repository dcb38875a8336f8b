# tp-hmd-view: what the operator sees in the head-mounted display (paper Sec. 5: 1280 x 1024 at
# 30 Hz, according to his tracked position and gaze). Every key is optional; paths are relative to
# this file.
remote_sim_config: remote_sim.yaml  # its scene_file and robot_file are the world and robot drawn
teleop_config: teleop_arm.yaml      # its site_offset (X_W'W) maps the head into the remote world
                                    # as tp-teleop-arm maps the hands
image:
  width_px: 1280
  height_px: 1024
  fov_h_deg: 90                     # horizontal field of view (vertical follows from the aspect)
  near_m: 0.03                      # clip planes
  far_m: 50
rate_hz: 30                         # live frames per second and the video's frame rate
eye:                                # head target Hd as tracked (x forward, y left, z up)
  offset_m: [0.08, 0.0, -0.10]      # the eyes from the head target, in Hd
  height_m: 0                       # > 0: the eyes at this height above the floor instead
  gaze_pitch_deg: 30                # gaze below the head's x axis (he looks at his hands)
stale:                              # live: older inputs are drawn with a note in the picture
  head_s: 0.5
  remote_state_s: 0.5
video:
  codec: mp4v                       # head_view.mp4: mp4v (MPEG-4 part 2, 5 ms a frame here; plays in
                                    # VLC, mpv, ffplay, not in browsers) or avc1 (H.264, ~55 ms a frame)
sky_rgb: [0.78, 0.84, 0.90]
colours:                            # by scene object and robot part name, RGB 0..1 (others grey)
  floor: [0.55, 0.55, 0.52]
  walls: [0.86, 0.82, 0.74]
  path: [0.25, 0.45, 0.80]
  table: [0.55, 0.36, 0.20]
  box: [0.95, 0.55, 0.10]
  pillar: [0.50, 0.50, 0.55]
  crate: [0.60, 0.48, 0.30]
  chassis: [0.20, 0.24, 0.30]
  column: [0.35, 0.38, 0.42]
  carriage: [0.40, 0.42, 0.46]
  link2: [0.75, 0.77, 0.80]
  link3: [0.75, 0.77, 0.80]
  wrist: [0.45, 0.47, 0.50]
  hand_left: [0.20, 0.45, 0.85]
  hand_right: [0.85, 0.25, 0.20]
