# Benchmark variant of the demo workcell (hal/sim/scenarios/demo.yaml): the same cell, robot,
# trajectory and cameras, with six unknown objects that all stand in the view of pmd2 (the demo's
# level-5 PMD camera, whose 40 x 30 deg view covers little more than the robot and the floor
# behind it): the person, the box and four more boxes and cylinders, 0.25 to 0.75 m from the arm
# at their closest. Issue 3's speed target is stated for a PMD frame with the robot and six
# objects (tests/shared/pipeline/bench_camera_pipeline.cpp). The arm hides one of them in some
# frames (15 of 200 at 10 fps); the benchmark uses only frames that show all six.
# Schema: hal/sim/SCENARIO.md.
duration_s: 20
seed: 20091
monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}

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
  # Behind the robot as pmd2 sees it (its whole height in view), stepping sideways and back.
  - id: person
    shape: human
    path:
      - {t: 0,  xyz: [-1.05, 0.55, 0]}
      - {t: 10, xyz: [-0.95, 0.4, 0]}
      - {t: 20, xyz: [-1.05, 0.55, 0]}
  - id: box  # the demo's box, moved into pmd2's view
    shape: box
    size: [0.6, 0.4, 0.4]
    path:
      - {t: 0, xyz: [-0.3, 1.5, 0]}
  - id: drum
    shape: cylinder
    radius: 0.2
    height: 0.6
    path:
      - {t: 0, xyz: [-0.5, 1.0, 0]}
  - id: crate
    shape: box
    size: [0.4, 0.4, 0.3]
    path:
      - {t: 0, xyz: [1.65, -0.5, 0]}
  - id: pail
    shape: cylinder
    radius: 0.15
    height: 0.5
    path:
      - {t: 0, xyz: [0.4, 1.75, 0]}
  - id: column
    shape: box
    size: [0.3, 0.3, 0.8]
    path:
      - {t: 0, xyz: [1.7, 0.3, 0]}
