# Test scenario: a short straight, a 90 degree left arc, and a quarter circle walked sideways while
# the object faces the circle's centre.
name: short_turn
description: "straight, left arc, sideways quarter circle"
start: {xy: [-0.8, -1.0], heading_deg: 0}
segments:
  - {type: line, length_m: 0.6}
  - {type: arc, radius_m: 0.6, angle_deg: 90}
  - {type: circle, radius_m: 0.8, angle_deg: 90}   # faces its centre
timing: {settle_s: 2.0, grip_at_s: 0.5, grip_ramp_s: 0.3, end_hold_s: 2.0, release_at_end: true}
style: nominal
