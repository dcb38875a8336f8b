# Test scenario: a short straight, a 90 degree right arc, and a quarter circle walked sideways while
# the object faces the circle's centre.
name: short_turn
description: "straight, right arc, sideways quarter circle"
start: {xy: [-1.75, -2.13], heading_deg: 90}   # S of paper_path: the box is on the table in front
segments:
  - {type: line, length_m: 0.6}
  - {type: arc, radius_m: 0.6, angle_deg: -90}   # right, towards the room centre
  - {type: circle, radius_m: 0.8, angle_deg: 90}   # faces its centre
timing: {settle_s: 2.0, grip_at_s: 0.5, grip_ramp_s: 0.3, lift_m: 0.1, lift_s: 0.5, end_hold_s: 2.0,
         release_at_end: false}   # lift the box 10 cm and carry it to the end
style: nominal
