# unbalanced bracket
# Demo workcell (issue 2): a Staubli RX160 at the centre of a 4 m x 4 m cell, two PMD and two
# colour cameras in the upper corners, a person who walks up to the robot, stands, and walks away,
# and a box on the floor. Schema: hal/sim/SCENARIO.md. SI units: metres, seconds, radians.
duration_s: 20
seed: 20091
monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3}

background:
  - {id: floor, min: [-2, -2, -0.05], max: [2, 2, 0], albedo: [0.55, 0.55, 0.5], reflectivity: 0.5, textured: true}
  - {id: wall_north, min: [-2.05, 2, 0], max: [2.05, 2.05, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_south, min: [-2.05, -2.05, 0], max: [2.05, -2, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_east, min: [2, -2, 0], max: [2.05, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}
  - {id: wall_west, min: [-2.05, -2, 0], max: [-2, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}
  - {id: table, center: [1.6, 1.6, 0.375], size: [0.7, 0.7, 0.75], albedo: [0.45, 0.3, 0.2], reflectivity: 0.4}

robot:
  urdf: ../../../../shared/robot/urdf/staubli_rx160.urdf
  base: {position: [0, 0, 0], rpy: [0, 0, 0]}
  # Joint vector [joint_1 .. joint_6] in rad; a pick-and-place-like swing, well inside the
  # limits (+-2.79, +-2.40, +-2.62, +-4.71, -1.83..2.09, +-4.71) and speed limits.
  trajectory:
    - {t: 0,  q: [0.0,  0.3, 1.2,  0.0, 0.6,  0.0]}
    - {t: 4,  q: [1.2,  0.6, 1.0,  0.5, 0.8,  1.0]}
    - {t: 8,  q: [-1.3, 0.7, 0.9,  0.0, 0.9,  0.0]}
    - {t: 11, q: [-1.5, 0.8, 0.8,  0.0, 0.9,  0.5]}
    - {t: 15, q: [-0.6, 0.2, 1.4, -0.5, 0.5, -1.0]}
    - {t: 20, q: [0.0,  0.3, 1.2,  0.0, 0.6,  0.0]}

cameras:
  - {id: pmd1, type: pmd,    position: [1.85, 1.85, 2.85],   look_at: [0, 0, 0.8], fps: 10, level: 3}
  - {id: pmd2, type: pmd,    position: [-1.85, -1.85, 2.85], look_at: [0, 0, 0.8], fps: 10, level: 5}
  - {id: col1, type: colour, position: [1.85, -1.85, 2.85],  look_at: [0, 0, 0.8], fps: 30, level: 3}
  - {id: col2, type: colour, position: [-1.85, 1.85, 2.85],  look_at: [0, 0, 0.8], fps: 30, level: 5}

objects:
  # Walks in from the south-west corner, stands near the robot while it works on that side (the
  # true distance to the arm gets down to about 0.8 m, at t = 11 s), then leaves along the west
  # wall. xyz is the bottom centre (on the floor).
  - id: person
    shape: human
    path:
      - {t: 0,  xyz: [-1.7, -1.7, 0]}
      - {t: 2,  xyz: [-1.7, -1.7, 0]}
      - {t: 5,  xyz: [-1.2, -1.2, 0]}
      - {t: 12, xyz: [-1.2, -1.2, 0]}
      - {t: 15, xyz: [-1.7, -1.0, 0]}
      - {t: 18, xyz: [-1.7, 0.8, 0]}
  - id: box  # on the floor in the north-west, clear of the arm's swing
    shape: box
    size: [0.6, 0.4, 0.4]
    path:
      - {t: 0, xyz: [-1.2, 1.5, 0]}
