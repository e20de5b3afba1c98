#pragma once
// The gateway's fail-safe state (ARCHITECTURE.md principle 4): any fault -> protective stop in
// the same cycle; back to monitoring only after every input has been valid for recovery_s
// without a break. The reasons are a bit set so that the status and the log say all of them.
#include <cstdint>
#include <string>

namespace vigil::gateway {

namespace fault {
inline constexpr std::uint32_t kStartup = 1u << 0;          // not every input seen yet
inline constexpr std::uint32_t kCameraSilent = 1u << 1;     // a camera missed its frame deadline
inline constexpr std::uint32_t kCameraInvalid = 1u << 2;    // invalid frames beyond the bound
inline constexpr std::uint32_t kCameraDegraded = 1u << 3;   // a camera's frame flagged unusable
inline constexpr std::uint32_t kControllerLost = 1u << 4;   // joint state timed out / invalid
inline constexpr std::uint32_t kControllerFault = 1u << 5;  // controller reports a fault / stop
inline constexpr std::uint32_t kOverrun = 1u << 6;          // the gateway cycle overran
inline constexpr std::uint32_t kFusionOverflow = 1u << 7;   // a fixed capacity overflowed
inline constexpr std::uint32_t kNoDistance = 1u << 8;       // no valid distance this cycle
inline constexpr std::uint32_t kShutdown = 1u << 9;         // SIGTERM: the last frame is a stop
// A camera's workcell digest (its status) is not the gateway's, or it has sent none yet.
inline constexpr std::uint32_t kCameraWorkcell = 1u << 10;
// A camera's newest frame was captured before its first time reference (PROTOCOL.md 5.8): how
// old it is cannot be known.
inline constexpr std::uint32_t kCameraUnsynchronised = 1u << 11;
// A camera's calibration digest (its status) is not the one of the gateway's copy of its file, or
// it has sent none yet.
inline constexpr std::uint32_t kCameraCalibration = 1u << 12;
inline constexpr int kCount = 13;
}  // namespace fault

// The name of fault bit i (0..fault::kCount-1), e.g. "camera_silent"; "unknown" beyond.
const char* fault_name(int i);
// "camera_silent+controller_lost" (empty for 0). Allocates: for logs and status only.
std::string fault_names(std::uint32_t faults);

enum class SafetyState : std::uint8_t {
  kProtectiveStop,  // speed limit 0
  kRecovering,      // inputs valid, waiting recovery_s; still speed limit 0
  kMonitoring,      // the SSM limit applies
};
const char* to_string(SafetyState s);

class FailSafe {
 public:
  explicit FailSafe(std::uint64_t recovery_ns) : recovery_ns_(recovery_ns) {}

  // One cycle: `faults` active now. Returns the state that governs this cycle's limit. O(1).
  SafetyState update(std::uint32_t faults, std::uint64_t now_ns);

  SafetyState state() const { return state_; }
  std::uint32_t active() const { return active_; }
  // Faults seen since the last protective stop began (what caused it, and what followed).
  std::uint32_t latched() const { return latched_; }
  std::uint64_t stops() const { return stops_; }  // entries into protective stop

 private:
  std::uint64_t recovery_ns_;
  SafetyState state_ = SafetyState::kProtectiveStop;
  std::uint32_t active_ = fault::kStartup;
  std::uint32_t latched_ = fault::kStartup;
  std::uint64_t valid_since_ns_ = 0;
  std::uint64_t stops_ = 1;  // it starts stopped
};

}  // namespace vigil::gateway
