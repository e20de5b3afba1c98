# A gateway for two cameras of the demo scenario, on loopback, talking SLCAN.
listen: 127.0.0.1:0
node_id: 0
cycle_s: 0.01
workcell:
  monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}
  robot_urdf: ../../../../shared/robot/urdf/staubli_rx160.urdf
  robot_base: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
camera_board: ../../../../boards/sim-host/board.yaml
cameras:
  - {file: ../configs/cameras/pmd1.yaml, level: 5}
  - {file: ../configs/cameras/col1.yaml}
ssm:
  human_speed_mps: 1.6
  controller_reaction_s: 0.05
  intrusion_distance_m: 0.2
  human_uncertainty_m: 0.05
  robot_uncertainty_m: 0.02
  max_tool_speed_mps: 2.0
  reach_m: 2.0
  stopping:
    - {extension: 0.5, time_s: 0.4, distance_m: 0.45}
    - {extension: 1.0, time_s: 0.5, distance_m: 0.6}
controller:
  transport: slcan
  device: /dev/ttyACM0
  bitrate: 500000
  candump: can.log
fail_saf:
  camera_silence_periods: 2
  max_invalid_frames: 3
  recovery_s: 1.0
status_period_s: 1.0
