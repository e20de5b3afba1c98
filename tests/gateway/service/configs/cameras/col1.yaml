# A live camera of the demo scenario (as vigil-sim --record writes it, without frames).
format_version: 1
id: col1
node_id: 3
type: colour
level: 3
width: 640
height: 480
fps: 30
intrinsics: {fx: 320.00000000000006, fy: 320.00000000000006, cx: 319.5, cy: 239.5}
camera_matrix: [[320.00000000000006, 0, 319.5], [0, 320.00000000000006, 239.5], [0, 0, 1]]
distortion: [0, 0, 0, 0, 0]  # OpenCV order k1 k2 p1 p2 k3
# world = camera_to_world * camera; camera axes as OpenCV (x right, y down, z forward),
# world z up; row-major 4x4
camera_to_world:
  - [0.7071067811865475, 0.43612085828627845, -0.5565955416347133, 1.85]
  - [0.7071067811865475, -0.43612085828627845, 0.5565955416347133, -1.85]
  - [-0, -0.7871449637362101, -0.6167680326222497, 2.85]
  - [0, 0, 0, 1]
near_m: 0.1
far_m: 10
units: {length: m, time: s, angle: rad}
bayer_pattern: RGGB
workcell:  # what the camera's pipeline needs of the cell
  monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}
  robot_urdf: "../../../../../shared/robot/urdf/staubli_rx160.urdf"
  robot_base:  # URDF root link -> world, row-major 4x4
    - [1, 0, 0, 0]
    - [0, 1, 0, 0]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
