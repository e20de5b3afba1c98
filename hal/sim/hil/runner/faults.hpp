#pragma once
// The fault-injection switches of a HIL run (vigil-hil --faults FILE), YAML, strictly validated:
// unknown keys, out-of-range numbers and unknown cameras are config::Errors naming file, line,
// key and reason. Times are scenario seconds. Schema (all keys optional):
//
//   seed: 1                         # datagram fault draws (deterministic per seed)
//   cameras:                        # per camera id of the scenario, each at most once
//     - {id: pmd1, kill_at_s: 6}    # SIGKILL the vigil-cam process at t
//     - {id: col1, pause_at_s: 4, pause_s: 1.5}  # SIGSTOP at t, SIGCONT after pause_s (0: never)
//   datagrams:                      # camera -> gateway datagrams, per camera id or `all`
//     - {camera: all, drop: 0.01, corrupt: 0.01, duplicate: 0, delay: 0, delay_s: 0.05}
//                                   # rates 0..1 per datagram; corrupt flips one byte; delay
//                                   # holds the datagram delay_s
//   controller_link: {cut_at_s: 8}  # stop relaying the SLCAN link at t (both directions)
//   levels:                         # processing level changes at run time: the runner rewrites
//     - {camera: pmd1, at_s: 5, level: 2}  # the gateway's file and sends it SIGHUP
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vigil::hil {

struct CameraFault {
  std::optional<double> kill_at_s;
  std::optional<double> pause_at_s;
  double pause_s = 0.0;  // 0: stays paused
};

struct DatagramFaults {
  double drop = 0.0;
  double corrupt = 0.0;
  double duplicate = 0.0;
  double delay = 0.0;
  double delay_s = 0.05;
  bool any() const { return drop > 0 || corrupt > 0 || duplicate > 0 || delay > 0; }
};

struct LevelChange {
  std::string camera;
  double at_s = 0.0;
  int level = 0;
};

struct HilFaults {
  std::uint64_t seed = 1;
  std::map<std::string, CameraFault> cameras;
  std::map<std::string, DatagramFaults> datagrams;  // camera id or "all"
  std::optional<double> link_cut_at_s;
  std::vector<LevelChange> levels;  // in file order
  // The datagram faults of a camera: its own entry, else `all`, else none.
  DatagramFaults datagrams_of(const std::string& camera) const;
};

// Reads and validates; camera ids must be among `camera_ids`. Throws config::Error.
HilFaults load_faults(const std::string& path, const std::vector<std::string>& camera_ids);
HilFaults parse_faults(const std::string& text, const std::string& source_name,
                       const std::vector<std::string>& camera_ids);

}  // namespace vigil::hil
