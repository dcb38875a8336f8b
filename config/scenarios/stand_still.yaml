# Test scenario: the operator grips and stands still at the room centre for 5 s.
name: stand_still
description: "grip and stand still"
start: {xy: [0.0, 0.0], heading_deg: 0}
segments:
  - {type: stand, duration_s: 5.0}
timing: {settle_s: 1.0, grip_at_s: 0.5, grip_ramp_s: 0.3, end_hold_s: 0.0, release_at_end: false}
style: nominal
