#pragma once
// The board description (boards/<board>/board.yaml; schema: boards/README.md): which HAL
// backend captures, how many capture buffers, which CPU cores the pipeline thread may run on,
// the largest datagram of the camera network, and every fixed capacity of the per-camera
// pipeline, per camera type. Read once at start-up; every problem is a config::Error naming
// file, line, key and reason, e.g.
//   boards/sim-host/board.yaml:8: ring_buffers: must be in [2, 64], got 1
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/config/error.hpp"
#include "shared/pipeline/camera_pipeline.hpp"

namespace vigil::board {

// Capture backends: the simulated workcell, a recording, an IIDC (FireWire) colour camera, a
// PMD time-of-flight camera through its vendor SDK.
enum class Backend : std::uint8_t { kSim, kReplay, kIidc, kPmd };

// The pipeline's fixed capacities for one camera type (the same struct the pipeline takes).
using Capacities = pipeline::PipelineCapacity;

inline constexpr int kMinRingBuffers = 2;  // one lent to the pipeline, one being filled
inline constexpr int kMaxRingBuffers = 64;
inline constexpr std::size_t kMinDatagram = 576;       // the IPv4 minimum reassembly size
inline constexpr std::size_t kMaxDatagram = 65507;     // the largest UDP payload over IPv4
inline constexpr std::size_t kDefaultDatagram = 1472;  // Ethernet MTU 1500 - IP 20 - UDP 8

struct BoardConfig {
  std::string name;  // the board's name, e.g. "sim-host"
  std::string path;  // the file it was read from, as given (for messages)
  Backend backend = Backend::kSim;
  int ring_buffers = 4;           // capture buffers, kMinRingBuffers..kMaxRingBuffers
  std::vector<int> cpu_affinity;  // core ids for the pipeline thread; empty: no pinning
  std::size_t max_datagram = kDefaultDatagram;  // bytes per datagram on the camera network
  std::optional<Capacities> pmd, colour;        // at least one of them

  // The capacities of a camera type. Throws config::Error naming this board's file when the
  // board has none for that type (a camera the board is not built for).
  const Capacities& capacities(cam::SensorType type) const;
};

const char* to_string(Backend backend);

// Reads and validates a board file. Throws config::Error.
BoardConfig load_board(const std::string& path);
// Same from text (tests); `source_name` stands for the file in messages.
BoardConfig parse_board(const std::string& text, const std::string& source_name);

// Why a backend cannot be opened in this build, or an empty string when it can. "pmd" needs the
// PMD vendor SDK (proprietary, not available here; hal/pmd/README.md says what a PMD backend
// must implement). The frame-source factory calls this before opening anything.
std::string backend_unavailable_reason(Backend backend);

// Pins the calling thread to the board's cores (pthread_setaffinity_np); nothing to do for an
// empty list. Returns an empty string on success, else what went wrong, naming the board file
// and the core (a core id this machine does not have, or one the process may not use). The
// thread's affinity is unchanged on failure. Start-up only (may allocate).
std::string apply_cpu_affinity(const BoardConfig& board);

}  // namespace vigil::board
