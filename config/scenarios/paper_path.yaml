# The evaluation path of the paper (Sec. 5, Fig. 13), laid out in the 5 m x 5 m room (W origin at
# the room centre, x east, y north): from the start S straight walking, arcs of different
# curvature, a zig-zag with abrupt changes of the walking direction, and a full circle on which the
# carried object stays turned towards the end point E at the circle's centre, so the operator walks
# sideways; the path ends at E. Fig. 13 itself gives no dimensions: these are ours, chosen so that
# the presets give distances and times like the paper's (21.2 m / 74 s unexperienced,
# 16.0 m / 81 s experienced) and the platform, about 0.9 m in front of the operator, stays inside
# the room.
name: paper_path
description: "Fig. 13: straight, arcs, zig-zag, circle facing E"
start: {xy: [-1.75, -2.13], heading_deg: 90}    # S, facing north
points:
  # End point, centre of the circle: where the segments below put it. The zig-zag advances
  # 6 x 0.5 m x cos 55 deg = 1.72073 m, so the centre is at y = 0.92 - 1.72073 - 0.5 + 1.0.
  # (With 45 deg legs it advanced 2.12 m: the platform, 0.9 m ahead of the operator facing south
  # on the following arc, came to 0.2 m of the south wall, and the remote base, 0.6 m square,
  # was pinned against it in every run. With S at y = -1.8 the platform, 0.9 m ahead of the
  # operator on the first arc, took its 0.6 m footprint 0.16 m past the north pilasters: the remote
  # base was pinned against the north wall for 2 s and the hands lagged the handles by up to 25 cm.
  # Now S is at y = -2.13, and in the demo's runs the footprint keeps 0.17 m from every wall.)
  E: [0.7, -0.30072930905314]
segments:
  - {type: line, length_m: 2.6}                 # straight walking
  - {type: arc, radius_m: 0.9, angle_deg: -90}  # wide right turn, now facing east
  - {type: line, length_m: 0.6}
  - {type: arc, radius_m: 0.45, angle_deg: -90} # tight right turn, now facing south
  - {type: zigzag, legs: 6, leg_length_m: 0.5, angle_deg: 55}   # abrupt changes of direction
  - {type: arc, radius_m: 0.5, angle_deg: 90}   # left turn, now facing east again
  - {type: circle, radius_m: 1.0, angle_deg: 360, face: E}      # sideways, object towards E
  - {type: line_to, point: E}                   # into the end point
timing:
  settle_s: 3.0          # stand at S while arms and platform settle
  grip_at_s: 1.0         # close the grip trigger
  grip_ramp_s: 0.3
  lift_m: 0.1            # then lift the box 10 cm off the table, over lift_s
  lift_s: 0.8
  end_hold_s: 2.0
  release_at_end: false  # the box is still held at E (a drop anywhere is a failure)
style: unexperienced
