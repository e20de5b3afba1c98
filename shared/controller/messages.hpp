#pragma once
// The controller link's message set (vigil.dbc; CONTROLLER_LINK.md section 2): CAN ids, data-id
// codes, cycle times, the decoded values and their codecs. Every frame is classic CAN, 11-bit
// id, DLC 8, little-endian (Intel) signals; bytes 0 and 1 carry the E2E CRC and alive counter
// (e2e.hpp), bits 4..7 of byte 1 and unused bytes are reserved and must be 0.
//
// encode_*() fill id, dlc and bytes 1..7 (counter nibble left 0: E2ESender::protect() sets it
// and the CRC); physical values are rounded to the signal's resolution, and values that cannot
// be represented are sent as their safe or "invalid" code, never wrapped (see each function).
// decode_*() read a frame whose E2E check passed, and return false (nothing trusted) when a
// value is out of range, an enum is unknown or a reserved bit is set. O(1), no heap.
#include <array>
#include <cstdint>
#include <string_view>

#include "shared/controller/can_frame.hpp"

namespace vigil::ctl {

inline constexpr std::size_t kJoints = 6;
// Default link id (high byte of every data id): 'V'.
inline constexpr std::uint8_t kDefaultLinkId = 0x56;

enum class MessageId : std::uint8_t {
  kSpeedLimit,
  kConfigRequest,
  kJointStateA,
  kJointStateB,
  kControllerStatus,
  kConfigResponse,
  kHeartbeat,
};
inline constexpr std::size_t kMessageCount = 7;

struct MessageInfo {
  MessageId id;
  std::string_view name;   // as in vigil.dbc
  std::uint16_t can_id;    // 11-bit
  std::uint8_t data_code;  // low byte of the data id (VigilE2EDataId)
  std::uint16_t cycle_ms;  // GenMsgCycleTime; 0: event message
  bool from_gateway;       // sender: gateway (else controller)
};
inline constexpr std::array<MessageInfo, kMessageCount> kMessages{{
    {MessageId::kSpeedLimit, "SpeedLimit", 0x100, 0x10, 10, true},
    {MessageId::kConfigRequest, "ConfigRequest", 0x110, 0x11, 0, true},
    {MessageId::kJointStateA, "JointStateA", 0x180, 0x20, 10, false},
    {MessageId::kJointStateB, "JointStateB", 0x181, 0x21, 10, false},
    {MessageId::kControllerStatus, "ControllerStatus", 0x190, 0x30, 50, false},
    {MessageId::kConfigResponse, "ConfigResponse", 0x1A0, 0x31, 0, false},
    {MessageId::kHeartbeat, "Heartbeat", 0x701, 0x40, 100, false},
}};
constexpr const MessageInfo& info(MessageId m) {
  return kMessages[static_cast<std::size_t>(m)];
}
constexpr std::uint16_t can_id(MessageId m) {
  return info(m).can_id;
}
constexpr std::uint16_t data_id(MessageId m, std::uint8_t link_id = kDefaultLinkId) {
  return static_cast<std::uint16_t>((link_id << 8) | info(m).data_code);
}

// --- gateway -> controller ---------------------------------------------------------------------

// Why the gateway limits the speed (VAL_ table LimitReason).
enum class LimitReason : std::uint8_t {
  kSeparation = 0,      // normal: ISO/TS 15066 speed and separation monitoring
  kStartup = 1,         // inputs not yet valid for the configured time
  kCameraTimeout = 2,   // a camera silent too long
  kCameraInvalid = 3,   // invalid camera frames beyond the bound
  kControllerLink = 4,  // controller link loss or faults
  kOverrun = 5,         // internal overrun
  kShutdown = 6,        // service stopping
  kConfiguration = 7,   // robot configuration unknown or inconsistent
};
inline constexpr std::uint8_t kLimitReasonMax = 7;
std::string_view to_string(LimitReason r);

// SpeedLimit, cyclic 10 ms. override: bytes 2-3, uint16, 0.0001/bit, 0..10000 (= 0..1);
// max_tool_speed: bytes 4-5, uint16, 0.001 m/s per bit; reason: byte 6; byte 7 reserved.
struct SpeedLimit {
  double override_fraction = 0.0;  // 0..1 of the programmed speed
  double max_tool_speed_mps = 0.0;
  LimitReason reason = LimitReason::kStartup;
};
// NaN or negative values encode as 0 (stop); values above the range saturate (override at 1,
// tool speed at 65.535 m/s).
CanFrame encode_speed_limit(const SpeedLimit& v);
bool decode_speed_limit(const CanFrame& f, SpeedLimit& v);

enum class ConfigItem : std::uint8_t { kStopping = 0 };  // stopping time and distance
// ConfigRequest, event. token: byte 2 (echoed in the response); item: byte 3; bytes 4-7
// reserved.
struct ConfigRequest {
  std::uint8_t token = 0;
  ConfigItem item = ConfigItem::kStopping;
};
CanFrame encode_config_request(const ConfigRequest& v);
bool decode_config_request(const CanFrame& f, ConfigRequest& v);

// --- controller -> gateway ---------------------------------------------------------------------

// Joint positions, bytes 2-7 of JointStateA (joints 1-3) and JointStateB (joints 4-6): int16,
// 0.0002 rad per bit (+-6.5534 rad); -32768 means "not available". Both frames of one sample
// carry the same alive counter (the controller sends A then B in the same cycle).
inline constexpr double kJointScale = 0.0002;
inline constexpr std::int16_t kJointUnavailable = -32768;
struct JointState {
  std::array<double, kJoints> q{};  // rad
};
// A NaN or out-of-range position encodes as kJointUnavailable, which decodes as invalid.
CanFrame encode_joint_state_a(const JointState& v);
CanFrame encode_joint_state_b(const JointState& v);
// Fills q[0..2] (A) or q[3..5] (B); false when a joint is unavailable.
bool decode_joint_state_a(const CanFrame& f, JointState& v);
bool decode_joint_state_b(const CanFrame& f, JointState& v);

enum class ControllerMode : std::uint8_t {
  kInit = 0,            // not yet running (no valid speed limit yet)
  kRunning = 1,         // following its program at the applied override
  kProtectiveStop = 2,  // stopping or stopped by its watchdog or a zero limit
  kFault = 3,
};
inline constexpr std::uint8_t kControllerModeMax = 3;
enum class StopReason : std::uint8_t {
  kNone = 0,
  kLimitTimeout = 1,  // no speed-limit frame for more than the watchdog's cycles
  kLimitInvalid = 2,  // speed-limit frames rejected (E2E or content) beyond the bound
  kLimitZero = 3,     // the gateway asked for override 0
  kInternal = 4,
  kNoLimitYet = 5,  // start-up: no valid limit received so far
};
inline constexpr std::uint8_t kStopReasonMax = 5;
enum class WatchdogState : std::uint8_t { kWaiting = 0, kOk = 1, kExpired = 2 };
inline constexpr std::uint8_t kWatchdogStateMax = 2;
std::string_view to_string(ControllerMode m);
std::string_view to_string(StopReason r);
std::string_view to_string(WatchdogState w);

// ControllerStatus, cyclic 50 ms. mode: byte 2; stop_reason: byte 3; watchdog: byte 4;
// limit_faults: byte 5 (speed-limit frames rejected so far, saturating at 255);
// applied_override: bytes 6-7, uint16 0.0001/bit, 0..10000.
struct ControllerStatus {
  ControllerMode mode = ControllerMode::kInit;
  StopReason stop_reason = StopReason::kNoLimitYet;
  WatchdogState watchdog = WatchdogState::kWaiting;
  std::uint8_t limit_faults = 0;
  double applied_override = 0.0;
};
CanFrame encode_controller_status(const ControllerStatus& v);
bool decode_controller_status(const CanFrame& f, ControllerStatus& v);

enum class RobotType : std::uint8_t { kUnknown = 0, kStaubliRx160 = 1 };
// ConfigResponse, event. token: byte 2 (the request's); robot: byte 3; stop_time: bytes 4-5,
// uint16 ms; stop_distance: bytes 6-7, uint16 mm. Values beyond the range saturate (a longer
// stop is never reported shorter).
struct ConfigResponse {
  std::uint8_t token = 0;
  RobotType robot = RobotType::kUnknown;
  double stop_time_s = 0.0;
  double stop_distance_m = 0.0;
};
CanFrame encode_config_response(const ConfigResponse& v);
bool decode_config_response(const CanFrame& f, ConfigResponse& v);

enum class NodeState : std::uint8_t { kBoot = 0, kOperational = 1, kStopped = 2 };
inline constexpr std::uint8_t kNodeStateMax = 2;
// Heartbeat, cyclic 100 ms. state: byte 2; byte 3 reserved; uptime: bytes 4-7 uint32 ms.
struct Heartbeat {
  NodeState state = NodeState::kBoot;
  std::uint32_t uptime_ms = 0;
};
CanFrame encode_heartbeat(const Heartbeat& v);
bool decode_heartbeat(const CanFrame& f, Heartbeat& v);

}  // namespace vigil::ctl
