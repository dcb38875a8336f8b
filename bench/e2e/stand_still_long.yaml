# Scenario of the end-to-end benchmark (bench/run.sh): the operator grips and stands still at the
# room centre for 10 minutes; tp-bench-e2e stops the stack when its measurement ends.
name: stand_still_long
description: "grip and stand still (end-to-end benchmark)"
start: {xy: [0.0, 0.0], heading_deg: 0}
segments:
  - {type: stand, duration_s: 600.0}
timing: {settle_s: 1.0, grip_at_s: 0.5, grip_ramp_s: 0.3, end_hold_s: 0.0, release_at_end: false}
style: nominal
