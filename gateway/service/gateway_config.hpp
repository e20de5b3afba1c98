#pragma once
// The gateway's configuration file (vigil-gateway --config FILE). YAML, SI units, unknown keys
// are errors, and every error names file, line, key and reason (shared/config). Relative paths
// resolve against the file's folder.
//
//   listen: 127.0.0.1:7700        # UDP port every camera sends to (vigil-cam --gateway);
//                                 # port 0: any free port (tests; the log names it)
//   node_id: 0                    # the gateway's id on the camera network
//   cycle_s: 0.01                 # one cycle: fusion, speed limit frame to the controller
//   workcell:                     # as in camera files: monitored volume, robot URDF and base
//     monitored_volume: {min: [-3, -3, 0], max: [3, 3, 2.5]}
//     robot_urdf: ../shared/robot/urdf/staubli_rx160.urdf
//     robot_base: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
//     guarded_volumes:            # optional: boxes no part of a person can enter (a solid
//       - {min: [-0.6, -0.6, 0], max: [0.6, 0.6, 0.5]}   # pedestal); FUSION.md
//   camera_board: ../boards/sim-host/board.yaml   # the cameras' board: capacities, datagram size
//   cameras:                      # camera files: calibration, node id, type, frame rate, level;
//                                 # a camera file's own workcell (monitored volume, robot base,
//                                 # URDF, guarded volumes) must be the one above: else an error;
//                                 # at run time each camera's status digest of the cell it runs
//                                 # must be the one of the cell above (PROTOCOL.md 5.5.1)
//     - {file: cams/pmd1.yaml, level: 5}   # level overrides the camera file's; `board` the
//                                          # camera_board for this camera
//     - {file: cams/col1.yaml, level: 0, learn_background_at_start: true}
//                                 # level 0 needs a background at the gateway: with this key the
//                                 # integrator asserts the cell is empty while the gateway starts,
//                                 # and the first raw frames are learned; without it a level-0
//                                 # camera contributes nothing (its occupancy is all unseen)
//   ssm: {...}                    # gateway/ssm/ssm_parameters.hpp
//   controller:
//     transport: slcan            # slcan (serial tty, Lawicel) | socketcan (raw CAN socket)
//     device: /dev/ttyACM0        # tty path or CAN interface name
//     bitrate: 500000             # CAN bit rate (slcan S-code; socketcan: set by the system)
//     candump: can.log            # optional: all controller traffic in candump -l format
//     receive_timeout_s: 0.05     # joint state older than this: link lost
//   fail_safe:
//     camera_silence_periods: 2   # a camera silent this many frame periods: protective stop
//     max_invalid_frames: 3       # invalid frames in a row from one camera: protective stop
//     recovery_s: 1.0             # inputs valid this long before leaving protective stop
//   status_period_s: 1.0          # status line
#include <cstdint>
#include <string>
#include <vector>

#include "gateway/ssm/ssm_parameters.hpp"
#include "hal/board/board_config.hpp"
#include "hal/udp/endpoint.hpp"
#include "shared/camera/camera_file.hpp"

namespace vigil::gateway {

struct GatewayCamera {
  cam::CameraFile file;                    // calibration, node id, type, frame rate
  int level = 0;                           // the level the gateway asks of this camera
  board::Capacities capacity;              // the camera board's capacities for this camera's type
  std::size_t max_datagram = 0;            // the camera board's datagram size
  bool learn_background_at_start = false;  // level 0: learn from the first raw frames
};

enum class Transport : std::uint8_t { kSlcan, kSocketCan };

struct ControllerConfig {
  Transport transport = Transport::kSlcan;
  std::string device;
  std::uint32_t bitrate = 500000;
  std::string candump;  // empty: no log
  double receive_timeout_s = 0.05;
};

struct FailSafeConfig {
  double camera_silence_periods = 2.0;
  int max_invalid_frames = 3;
  double recovery_s = 1.0;
};

struct GatewayConfig {
  std::string path;  // as given, for messages
  hal::UdpEndpoint listen;
  std::uint16_t node_id = 0;
  double cycle_s = 0.01;
  cam::Workcell workcell;
  // cam::workcell_digest(workcell): each camera's status must carry it (PROTOCOL.md 5.5.1), so
  // that the file a board runs is checked, not only the gateway's copy of it.
  std::uint32_t workcell_digest = 0;
  std::string camera_board;  // resolved path
  std::vector<GatewayCamera> cameras;
  ssm::SsmParameters ssm;
  ControllerConfig controller;
  FailSafeConfig fail_safe;
  double status_period_s = 1.0;
};

// Reads and checks everything (camera files too, and that node ids are distinct and differ from
// the gateway's). Throws config::Error naming file, line, key and reason.
GatewayConfig load_gateway_config(const std::string& path);
GatewayConfig parse_gateway_config(const std::string& text, const std::string& source_name,
                                   const std::string& directory);

}  // namespace vigil::gateway
