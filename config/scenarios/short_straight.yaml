# Test scenario: 1.2 m straight ahead, facing east from the west side of the room.
name: short_straight
description: "1.2 m straight walk"
start: {xy: [-1.75, -2.13], heading_deg: 90}   # S of paper_path: the box is on the table in front
segments:
  - {type: line, length_m: 1.2}
timing: {settle_s: 2.0, grip_at_s: 0.5, grip_ramp_s: 0.3, lift_m: 0.1, lift_s: 0.5, end_hold_s: 2.0,
         release_at_end: false}   # lift the box 10 cm and carry it to the end
style: nominal
