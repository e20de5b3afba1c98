#pragma once
// Parameters of speed and separation monitoring (ISO/TS 15066 clause 5.5.4), as an integrator
// writes them in the gateway's YAML (SI units; every key names its unit):
//
//   ssm:
//     human_speed_mps: 1.6            # v_h (ISO 13855 walking speed)
//     controller_reaction_s: 0.05     # controller's part of T_r; the measured latency is added
//     intrusion_distance_m: 0.2       # C (ISO 13855, from the sensors' detection capability)
//     human_uncertainty_m: 0.05       # Z_d
//     robot_uncertainty_m: 0.02       # Z_r
//     max_tool_speed_mps: 2.0         # the robot's fastest point at override 1
//     stopping:                       # measured stopping data at max speed (ISO 10218-1 Annex B)
//       - {extension: 0.33, time_s: 0.30, distance_m: 0.35}
//       - {extension: 0.66, time_s: 0.40, distance_m: 0.45}
//       - {extension: 1.00, time_s: 0.50, distance_m: 0.60}
//     reach_m: 2.0                    # the extension 1.0 (horizontal reach from the base axis)
#include <array>
#include <cstddef>

#include "shared/config/yaml_reader.hpp"

namespace vigil::ssm {

// Stopping data of one arm extension: time and tool travel from the stop command at the
// robot's maximum speed to standstill.
struct StoppingEntry {
  double extension = 1.0;   // fraction of reach_m, (0, 1]
  double time_s = 0.0;      // T_s at max speed
  double distance_m = 0.0;  // S_s at max speed
};

inline constexpr std::size_t kMaxStoppingEntries = 8;

struct SsmParameters {
  double human_speed_mps = 1.6;
  double controller_reaction_s = 0.05;
  double intrusion_distance_m = 0.2;
  double human_uncertainty_m = 0.05;
  double robot_uncertainty_m = 0.02;
  double max_tool_speed_mps = 2.0;
  double reach_m = 2.0;
  std::array<StoppingEntry, kMaxStoppingEntries> stopping{};
  std::size_t stopping_count = 0;
};

// Reads the `ssm` mapping. Errors (config::Error naming file:line: key: reason): unknown or
// missing keys, numbers out of range, stopping entries not sorted by extension, the last entry
// not at extension 1, and stopping data no constant-deceleration stop can produce (distance
// must lie within [v*T/2, v*T] for v = max_tool_speed_mps: between braking at once and coasting).
SsmParameters load_ssm_parameters(const config::YamlNode& node);

// The same checks on values built in code; returns an empty string or the reason.
std::string check_ssm_parameters(const SsmParameters& p);

}  // namespace vigil::ssm
