# The paper's multi-camera workcell (Fischer & Henrich, ICDSC 2009, Figs. 4, 8, 9): a Staubli
# robot working at the centre of a 4 m x 4 m cell, 6 unknown objects (two people walking, two
# boxes, a barrel, a ball on a stand), and 8 PMD depth cameras placed around the cell. vigil-paper
# uses the first N cameras for a run with N cameras, so the order spreads them: opposite upper
# corners first, then the other corners, then the wall centres. 20 s of scene; vigil-paper loops
# it for longer runs (each frame still gets its own noise). Schema: hal/sim/SCENARIO.md.
duration_s: 20
seed: 2009
monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}

background:
  - {id: floor, min: [-2, -2, -0.05], max: [2, 2, 0], albedo: [0.55, 0.55, 0.5], reflectivity: 0.5, textured: true}
  - {id: wall_north, min: [-2.05, 2, 0], max: [2.05, 2.05, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_south, min: [-2.05, -2.05, 0], max: [2.05, -2, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_east, min: [2, -2, 0], max: [2.05, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}
  - {id: wall_west, min: [-2.05, -2, 0], max: [-2, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}

robot:
  urdf: ../../../shared/robot/urdf/staubli_rx160.urdf
  base: {position: [0, 0, 0], rpy: [0, 0, 0]}
  trajectory:  # the demo's swing, back to its start at 20 s (so the loop is continuous)
    - {t: 0,  q: [0.0,  0.3, 1.2,  0.0, 0.6,  0.0]}
    - {t: 4,  q: [1.2,  0.6, 1.0,  0.5, 0.8,  1.0]}
    - {t: 8,  q: [-1.3, 0.7, 0.9,  0.0, 0.9,  0.0]}
    - {t: 11, q: [-1.5, 0.8, 0.8,  0.0, 0.9,  0.5]}
    - {t: 15, q: [-0.6, 0.2, 1.4, -0.5, 0.5, -1.0]}
    - {t: 20, q: [0.0,  0.3, 1.2,  0.0, 0.6,  0.0]}

cameras:
  - {id: pmd1, type: pmd, position: [1.85, 1.85, 2.85],   look_at: [0, 0, 0.8], fps: 10, level: 3}
  - {id: pmd2, type: pmd, position: [-1.85, -1.85, 2.85], look_at: [0, 0, 0.8], fps: 10, level: 3}
  - {id: pmd3, type: pmd, position: [1.85, -1.85, 2.85],  look_at: [0, 0, 0.8], fps: 10, level: 3}
  - {id: pmd4, type: pmd, position: [-1.85, 1.85, 2.85],  look_at: [0, 0, 0.8], fps: 10, level: 3}
  - {id: pmd5, type: pmd, position: [0, 1.9, 2.9],        look_at: [0, 0, 0.6], fps: 10, level: 3}
  - {id: pmd6, type: pmd, position: [0, -1.9, 2.9],       look_at: [0, 0, 0.6], fps: 10, level: 3}
  - {id: pmd7, type: pmd, position: [1.9, 0, 2.9],        look_at: [0, 0, 0.6], fps: 10, level: 3}
  - {id: pmd8, type: pmd, position: [-1.9, 0, 2.9],       look_at: [0, 0, 0.6], fps: 10, level: 3}

objects:
  - id: person1  # walks up from the south-west corner, waits, walks back
    shape: human
    path:
      - {t: 0,  xyz: [-1.6, -1.6, 0]}
      - {t: 5,  xyz: [-1.2, -1.1, 0]}
      - {t: 12, xyz: [-1.2, -1.1, 0]}
      - {t: 20, xyz: [-1.6, -1.6, 0]}
  - id: person2  # walks along the east side and back
    shape: human
    path:
      - {t: 0,  xyz: [1.4, -1.2, 0]}
      - {t: 10, xyz: [1.4, 1.2, 0]}
      - {t: 20, xyz: [1.4, -1.2, 0]}
  - id: box1
    shape: box
    size: [0.6, 0.4, 0.4]
    path:
      - {t: 0, xyz: [-1.2, 1.4, 0]}
  - id: box2
    shape: box
    size: [0.4, 0.4, 0.8]
    path:
      - {t: 0, xyz: [0.3, -1.5, 0]}
  - id: barrel
    shape: cylinder
    radius: 0.25
    height: 0.9
    path:
      - {t: 0, xyz: [1.3, 1.5, 0]}
  - id: ball
    shape: sphere
    radius: 0.2
    path:
      - {t: 0, xyz: [-1.5, 0.2, 0.2]}
