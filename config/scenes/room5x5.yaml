# The paper's 5 m x 5 m laboratory room (Sec. 5.1) as the remote world W': origin at the room
# centre, x east, y north, z up, floor z = 0. Meshes are written by make_room5x5.py.
# Object keys: name, mesh (relative to this file), type (static | dynamic | visual), xyz [m],
# rpy_deg [deg], scale, friction, restitution, mass_kg (dynamic only). See teleoperator/README.md.
name: room5x5
objects:
  - name: floor
    mesh: meshes/floor.obj
    type: static
    friction: 0.8
  - name: walls
    mesh: meshes/walls.obj
    type: static
    friction: 0.5
  - name: path
    mesh: meshes/path.obj          # config/scenarios/paper_path.yaml drawn on the floor (Fig. 13)
    type: visual
  - name: table                    # at the start S, south of the robot's start pose
    mesh: meshes/table.obj
    type: static
    xyz: [-1.75, -1.905, 0.0]
    friction: 0.6
  - name: box                      # on the table between the robot's hands at start (2 mm gaps)
    mesh: meshes/box.obj
    type: dynamic
    mass_kg: 3.0
    xyz: [-1.75, -1.79, 0.9005]    # 0.5 mm above the table top
    friction: 0.6
  - name: pillar                   # an obstacle in the south-east corner, off the path
    mesh: meshes/pillar.obj
    type: static
    xyz: [2.1, -2.1, 0.0]
    friction: 0.5
  - name: crate                    # a loose crate in the north-east corner
    mesh: meshes/crate.obj
    type: dynamic
    mass_kg: 4.0
    xyz: [2.1, 2.1, 0.1505]
    friction: 0.5
