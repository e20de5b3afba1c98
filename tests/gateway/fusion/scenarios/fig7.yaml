# The paper's Fig. 7 set-up (Fischer & Henrich, ICDSC 2009): two PMD depth cameras, 4.6 m apart
# at 1.8 m height, look across a box standing about 0.6 m in front of a static robot (true
# distance 0.61 m). Each camera alone must count all it cannot see as occupied (its cones behind
# the box, the unseen rays along the robot's outline), so each level-5 distance is small; the
# fusion keeps only what both cameras leave open, so its distance is larger. The walls close the
# cell so that every depth ray returns (a ray without return is unseen space).
# Schema: hal/sim/SCENARIO.md.
duration_s: 2
seed: 7
monitored_volume: {min: [-1.0, -1.4, 0], max: [2.2, 1.4, 1.9]}

background:
  - {id: floor, min: [-1.6, -2.6, -0.05], max: [3.5, 2.6, 0], albedo: [0.55, 0.55, 0.5], reflectivity: 0.9, textured: true}
  - {id: wall_west, min: [-1.6, -2.6, 0], max: [-1.5, 2.6, 3], albedo: [0.75, 0.78, 0.8], reflectivity: 0.9, textured: true}
  - {id: wall_north, min: [-1.6, 2.5, 0], max: [3.5, 2.6, 3], albedo: [0.8, 0.8, 0.78], reflectivity: 0.9, textured: true}
  - {id: wall_south, min: [-1.6, -2.6, 0], max: [3.5, -2.5, 3], albedo: [0.8, 0.8, 0.78], reflectivity: 0.9, textured: true}

robot:
  urdf: ../../../../shared/robot/urdf/staubli_rx160.urdf
  base: {position: [0, 0, 0], rpy: [0, 0, 0]}
  trajectory:
    - {t: 0, q: [0.0, 0.3, 1.2, 0.0, 0.6, 0.0]}

cameras:
  - {id: pmd1, type: pmd, position: [2.9, 2.3, 1.8], look_at: [0.4, 0, 0.9], fps: 10, level: 4}
  - {id: pmd2, type: pmd, position: [2.9, -2.3, 1.8], look_at: [0.4, 0, 0.9], fps: 10, level: 4}

objects:
  - id: box
    shape: box
    size: [0.4, 0.4, 0.5]
    path:
      - {t: 0, xyz: [1.3, 0, 0]}
