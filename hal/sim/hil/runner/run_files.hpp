#pragma once
// The files a HIL run gives its processes, generated from the scenario into the output folder:
// one camera file per camera (DIR/cameras/<id>/camera.yaml, as vigil-sim --record writes it,
// without frames: hal/sim/RECORDING.md), and vigil-gateway's configuration (DIR/gateway.yaml,
// gateway/service/gateway_config.hpp) listening on the given port, each camera at its scenario
// level with node id index + 1 (vigil-cam's default), SLCAN controller link with its candump log
// in DIR/can.log. Start-up; throws std::runtime_error or sim::RecordError naming the path.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hal/sim/scenario.hpp"

namespace vigil::hil {

struct RunFiles {
  std::filesystem::path gateway_config;
  std::filesystem::path candump;
};

RunFiles write_run_files(const sim::Scenario& scenario, const std::filesystem::path& dir,
                         const std::filesystem::path& camera_board, std::uint16_t gateway_port);
// (Re)writes DIR/gateway.yaml alone with these camera levels (one per scenario camera), through
// a temporary file and a rename, so the gateway never reads half a file (SIGHUP reload).
void write_gateway_config(const sim::Scenario& scenario, const std::filesystem::path& dir,
                          const std::filesystem::path& camera_board, std::uint16_t gateway_port,
                          const std::vector<int>& levels);

}  // namespace vigil::hil
