#pragma once
// vigil-cam's command line:
//   vigil-cam --board FILE (--camera FILE | --scenario FILE --camera-id ID) --gateway HOST:PORT
//             [--level L] [--frames N] [--no-pacing] [--node-id N] [--gateway-id N]
//             [--world-bus FILE] [--lockstep FILE:SLOT]
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vigil::firmware {

struct CliOptions {
  std::string board;
  std::string camera_file;  // --camera
  std::string scenario;     // --scenario
  std::string camera_id;    // --camera-id (with --scenario)
  std::string gateway;      // HOST:PORT
  std::optional<int> level;
  std::optional<std::uint64_t> frames;
  bool pacing = true;
  std::optional<std::uint16_t> node_id;  // this camera's id on the network (default: see README)
  std::uint16_t gateway_id = 0;
  // --world-bus (with --scenario): a HIL run's world bus (hal/sim/hil/world_bus.hpp); the
  // scenario starts at its origin and the rendered robot is the robot simulator's.
  std::string world_bus;
  // --lockstep FILE:SLOT: the simulated run's lockstep clock (hal/posix/lockstep_clock.hpp)
  // instead of CLOCK_MONOTONIC; empty path: the monotonic clock.
  std::string lockstep_file;
  int lockstep_slot = 0;
  bool help = false;
};

// Throws std::invalid_argument with a message naming the offending option.
CliOptions parse_cli(const std::vector<std::string>& args);
const char* usage();

}  // namespace vigil::firmware
