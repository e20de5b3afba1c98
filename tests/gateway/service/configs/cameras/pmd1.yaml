# A live camera of the demo scenario (as vigil-sim --record writes it, without frames).
format_version: 1
id: pmd1
node_id: 1
type: pmd
level: 3
width: 160
height: 120
fps: 10
intrinsics: {fx: 219.7981935563698, fy: 219.7981935563698, cx: 79.5, cy: 59.5}
camera_matrix: [[219.7981935563698, 0, 79.5], [0, 219.7981935563698, 59.5], [0, 0, 1]]
distortion: [0, 0, 0, 0, 0]  # OpenCV order k1 k2 p1 p2 k3
# world = camera_to_world * camera; camera axes as OpenCV (x right, y down, z forward),
# world z up; row-major 4x4
camera_to_world:
  - [-0.7071067811865475, 0.43612085828627845, -0.5565955416347133, 1.85]
  - [0.7071067811865475, 0.43612085828627845, -0.5565955416347133, 1.85]
  - [0, -0.7871449637362101, -0.6167680326222497, 2.85]
  - [0, 0, 0, 1]
near_m: 0.1
far_m: 7.5
units: {length: m, time: s, angle: rad}
workcell:  # what the camera's pipeline needs of the cell
  monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}
  robot_urdf: "../../../../../shared/robot/urdf/staubli_rx160.urdf"
  robot_base:  # URDF root link -> world, row-major 4x4
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
