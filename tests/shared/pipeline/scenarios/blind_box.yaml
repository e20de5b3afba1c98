# Blind-layer case (issues 3 and 4): the demo cell seen by pmd1 alone, with one flat box (3 cm
# high, floor-coloured, floor reflectivity) on the floor in the far south-west, 5.5 m from pmd1:
# there the floor's range noise is so large that the box's top lies inside the blind layer
# between pmd1's foreground threshold and the floor (tests/shared/pipeline/test_blind_layer_sim.cpp).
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
  - {id: pmd1, type: pmd, position: [1.85, 1.85, 2.85], look_at: [0, 0, 0.8], fps: 10, level: 5}

objects:
  - id: flat_box
    shape: box
    size: [0.5, 0.5, 0.03]
    albedo: [0.55, 0.55, 0.5]
    reflectivity: 0.5
    path:
      - {t: 0, xyz: [-1.6, -1.6, 0]}
