# Test scenario: 1.2 m straight ahead, facing east from the west side of the room.
name: short_straight
description: "1.2 m straight walk"
start: {xy: [-1.0, 0.0], heading_deg: 0}
segments:
  - {type: line, length_m: 1.2}
timing: {settle_s: 2.0, grip_at_s: 0.5, grip_ramp_s: 0.3, end_hold_s: 2.0, release_at_end: true}
style: nominal
