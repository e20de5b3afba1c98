# HIL tests (tests/hal/sim/hil): two PMD cameras (cheap to render, so a run keeps up with real
# time on a loaded 2-core machine) at mixed levels (3 and 5), the demo cell and robot program; a
# person walks up close to the working robot, stands, and walks away. Schema: hal/sim/SCENARIO.md.
duration_s: 16
seed: 20091
monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}

background:
  - {id: floor, min: [-2, -2, -0.05], max: [2, 2, 0], albedo: [0.55, 0.55, 0.5], reflectivity: 0.5, textured: true}
  - {id: wall_north, min: [-2.05, 2, 0], max: [2.05, 2.05, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_south, min: [-2.05, -2.05, 0], max: [2.05, -2, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_east, min: [2, -2, 0], max: [2.05, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}
  - {id: wall_west, min: [-2.05, -2, 0], max: [-2, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}

robot:
  urdf: ../../../../../shared/robot/urdf/staubli_rx160.urdf
  base: {position: [0, 0, 0], rpy: [0, 0, 0]}
  trajectory:
    - {t: 0,  q: [0.0,  0.3, 1.2,  0.0, 0.6,  0.0]}
    - {t: 4,  q: [1.2,  0.6, 1.0,  0.5, 0.8,  1.0]}
    - {t: 8,  q: [-1.3, 0.7, 0.9,  0.0, 0.9,  0.0]}
    - {t: 11, q: [-1.5, 0.8, 0.8,  0.0, 0.9,  0.5]}
    - {t: 15, q: [-0.6, 0.2, 1.4, -0.5, 0.5, -1.0]}
    - {t: 20, q: [0.0,  0.3, 1.2,  0.0, 0.6,  0.0]}

cameras:
  - {id: pmd1, type: pmd, position: [1.85, 1.85, 2.85],   look_at: [0, 0, 0.8], fps: 10, level: 3}
  - {id: pmd2, type: pmd, position: [-1.85, -1.85, 2.85], look_at: [0, 0, 0.8], fps: 10, level: 5}

objects:
  - id: person
    shape: human
    path:
      - {t: 0,  xyz: [-1.8, -1.8, 0]}
      - {t: 2,  xyz: [-1.8, -1.8, 0]}
      - {t: 5,  xyz: [-1.0, -1.0, 0]}
      - {t: 8,  xyz: [-1.0, -1.0, 0]}
      - {t: 11, xyz: [-1.8, -0.4, 0]}
      - {t: 13, xyz: [-1.8, 1.6, 0]}
