# Gateway truth test (tests/gateway/service/test_gateway_truth.cpp): An object that only one camera sees (a box under the pmd2 corner, outside the other views).
# The demo cell (hal/sim/scenarios/demo.yaml) for 3 s. Schema: hal/sim/SCENARIO.md.
duration_s: 3
seed: 1455
monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}

background:
  - {id: floor, min: [-2, -2, -0.05], max: [2, 2, 0], albedo: [0.55, 0.55, 0.5], reflectivity: 0.5, textured: true}
  - {id: wall_north, min: [-2.05, 2, 0], max: [2.05, 2.05, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_south, min: [-2.05, -2.05, 0], max: [2.05, -2, 3], albedo: [0.8, 0.8, 0.78], textured: true}
  - {id: wall_east, min: [2, -2, 0], max: [2.05, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}
  - {id: wall_west, min: [-2.05, -2, 0], max: [-2, 2, 3], albedo: [0.75, 0.78, 0.8], textured: true}

robot:
  urdf: ../../../../shared/robot/urdf/staubli_rx160.urdf
  base: {position: [0, 0, 0], rpy: [0, 0, 0]}
  trajectory:
    - {t: 0, q: [-1.3, 0.7, 0.9, 0.0, 0.9, 0.0]}
    - {t: 3, q: [-1.5, 0.8, 0.8, 0.0, 0.9, 0.5]}

cameras:
  - {id: pmd1, type: pmd, position: [1.85, 1.85, 2.85], look_at: [0, 0, 0.8], fps: 10, level: 3}
  - {id: pmd2, type: pmd, position: [-1.85, -1.85, 2.85], look_at: [0, 0, 0.8], fps: 10, level: 4}
  - {id: col1, type: colour, position: [1.85, -1.85, 2.85], look_at: [0, 0, 0.8], fps: 30, level: 2,
     intrinsics: {width: 160, height: 120, fx: 80, fy: 80, cx: 79.5, cy: 59.5}}
  - {id: col2, type: colour, position: [-1.85, 1.85, 2.85], look_at: [0, 0, 0.8], fps: 30, level: 1,
     intrinsics: {width: 160, height: 120, fx: 80, fy: 80, cx: 79.5, cy: 59.5}}

objects:
  - {id: box, shape: box, size: [0.4, 0.4, 0.5], path: [{t: 0, xyz: [1.55, -0.2, 0]}]}
