#pragma once
// vigil-cam's start-up: everything the cycle needs, built from the command line, the board
// file and the camera (a camera file, or a camera of a simulated scenario), then the background
// learned. All allocation of the camera happens here; the cycle that follows allocates nothing.
#include <cstdint>
#include <memory>
#include <string>

#include "firmware/camera_app/camera_cycle.hpp"
#include "firmware/camera_app/cli.hpp"
#include "hal/api/datagram_link.hpp"
#include "hal/api/frame_source.hpp"
#include "hal/board/board_config.hpp"
#include "hal/posix/lockstep_clock.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "shared/pipeline/camera_pipeline.hpp"

namespace vigil::sim {
class World;
class SimFrameSource;
}  // namespace vigil::sim
namespace vigil::hil {
class WorldBus;
}  // namespace vigil::hil

namespace vigil::firmware {

// A start-up problem the user can fix (bad file, unknown camera, unreachable backend): the
// message names what and where; vigil-cam exits with status 2.
class SetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CameraRuntime {
  CameraRuntime();
  ~CameraRuntime();
  board::BoardConfig board;
  std::string camera_id;
  std::uint16_t node_id = 1;
  pipeline::PipelineCapacity capacity;
  posix::MonotonicClock monotonic;
  std::unique_ptr<posix::LockstepClock> lockstep;  // --lockstep only
  hal::Clock* clock = &monotonic;                  // the one everything runs on
  std::unique_ptr<sim::World> world;               // --scenario only
  sim::SimFrameSource* sim = nullptr;              // the source, when it is the simulator
  std::unique_ptr<hil::WorldBus> world_bus;        // --world-bus only
  std::unique_ptr<hal::FrameSource> sim_inner;     // --world-bus: the simulator under `source`
  std::unique_ptr<hal::FrameSource> source;
  std::unique_ptr<hal::DatagramLink> link;
  std::unique_ptr<pipeline::CameraPipeline> pipeline;
  std::unique_ptr<RobotStateFallback> fallback;
  std::unique_ptr<CameraCycle> cycle;
  int learned_frames = 0;
  std::string gateway;  // HOST:PORT as given
};

// Builds everything and learns the background. Throws SetupError (or config::Error, which
// names file, line, key) for anything the user can fix.
std::unique_ptr<CameraRuntime> set_up_camera(const CliOptions& options);

}  // namespace vigil::firmware
