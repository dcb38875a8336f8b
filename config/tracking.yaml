# tp-tracking: ART DTrack ASCII UDP receiver -> TRACKING_OPERATOR, TRACKING_PLATFORM, TRACKING_BODIES.
# Every key is optional; the values below are the defaults. See master/tracking/README.md.
udp:
  port: 5000                   # DTrack's output port (Settings > Output in DTrack)
  bind_address: 0.0.0.0        # unicast: local address to listen on
  multicast_group: ""          # e.g. 239.0.0.5 when DTrack sends to a multicast group; "" = unicast
  multicast_interface: 0.0.0.0 # local interface address for the multicast join
output_rate_hz: 100            # fixed publishing rate of the three TRACKING_* channels
stale_limit_s: 0.2             # a body not seen for longer is flagged stale (its age keeps growing)
X_WT:                          # the tracker frame T in the room W (room centre, z up)
  xyz: [-2.5, -2.5, 0.0]       # T's origin in the south-west floor corner of the 5 m x 5 m room [m]
  rpy_deg: [0, 0, 0]
bodies:                        # DTrack body ids (0-based, as sent) -> roles
  - {id: 0, role: operator_torso}   # torso target: x forward, y to the left, z up
  - {id: 1, role: operator_head}
  - {id: 2, role: platform}         # X_RB: the target in the platform frame P (default identity)
outliers:
  max_speed_mps: 3.0           # faster apparent motion than this (+ noise floor) is a jump
  max_angular_speed_radps: 12.0
  noise_floor_m: 0.01
  noise_floor_rad: 0.05
  reacquire_after: 5           # jumps in a row after which the body is re-acquired at its new place
velocity:
  time_constant_s: 0.05        # first-order filter on the finite-difference velocity
body_model:                    # shoulders in the torso frame O [m]
  p_OSl_O: [0.0, 0.19, 0.15]
  p_OSr_O: [0.0, -0.19, 0.15]
