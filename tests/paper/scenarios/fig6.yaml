# The paper's Fig. 6 set-up (Fischer & Henrich, ICDSC 2009): one PMD depth camera watches a person
# walking through the robot's workspace, in front of the working robot. vigil-paper computes the
# distance robot <-> person from the camera's depth (the cone behind the measured surface) and
# from its segmentation alone (the silhouette's whole cone, as a colour camera would give it).
# The person walks behind the robot as the camera sees it, from one side to the other and back:
# the cone behind the person leads away from the robot, the silhouette's cone in front of the
# person passes the robot. The arm works to the camera's side.
# Schema: hal/sim/SCENARIO.md.
duration_s: 20
seed: 606
monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}

background:
  - {id: floor, min: [-2, -2, -0.05], max: [2, 2, 0], albedo: [0.55, 0.55, 0.5], reflectivity: 0.5, textured: true}
  - {id: wall_north, min: [-2.05, 2, 0], max: [2.05, 2.05, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_south, min: [-2.05, -2.05, 0], max: [2.05, -2, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_east, min: [2, -2, 0], max: [2.05, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}
  - {id: wall_west, min: [-2.05, -2, 0], max: [-2, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}

robot:
  urdf: ../../../shared/robot/urdf/staubli_rx160.urdf
  base: {position: [0, 0, 0], rpy: [0, 0, 1.5708]}
  trajectory:
    - {t: 0,  q: [0.0,  0.3, 1.2, 0.0, 0.6, 0.0]}
    - {t: 10, q: [-0.5, 0.5, 1.0, 0.0, 0.8, 0.0]}
    - {t: 20, q: [0.0,  0.3, 1.2, 0.0, 0.6, 0.0]}

cameras:
  - {id: pmd1, type: pmd, position: [1.85, 1.85, 2.85], look_at: [0, 0, 0.8], fps: 10, level: 1}

objects:
  - id: person  # behind the robot as the camera sees it, from one side to the other and back
    shape: human
    path:
      - {t: 0,  xyz: [-1.34, -0.21, 0]}
      - {t: 5,  xyz: [-0.71, -0.71, 0]}
      - {t: 10, xyz: [-0.21, -1.34, 0]}
      - {t: 15, xyz: [-0.71, -0.71, 0]}
      - {t: 20, xyz: [-1.34, -0.21, 0]}
