// Codecs of the controller link's messages (layouts in messages.hpp and vigil.dbc).
#include "shared/controller/messages.hpp"

#include <cmath>

namespace vigil::ctl {
namespace {

CanFrame blank(MessageId m) {
  CanFrame f;
  f.id = can_id(m);
  f.dlc = 8;
  return f;
}

void put16(CanFrame& f, int at, std::uint16_t v) {
  f.data[at] = static_cast<std::uint8_t>(v & 0xFFu);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get16(const CanFrame& f, int at) {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}

// round(x / scale) clamped to [0, max]; NaN and x <= 0 give `nan_value`... see callers.
std::uint16_t to_unsigned(double x, double scale, std::uint16_t max, std::uint16_t nan_value) {
  if (std::isnan(x)) return nan_value;
  const double r = std::round(x / scale);
  if (r <= 0.0) return 0;
  if (r >= max) return max;
  return static_cast<std::uint16_t>(r);
}

// Frames of the set all have DLC 8 and the reserved high nibble of byte 1 clear.
bool layout_ok(const CanFrame& f, MessageId m) {
  return f.id == can_id(m) && f.dlc == 8 && !f.extended && !f.remote && (f.data[1] & 0xF0u) == 0;
}

constexpr std::uint16_t kFractionMax = 10000;  // 1.0 at 0.0001 per bit

std::int16_t encode_joint(double q) {
  if (!std::isfinite(q)) return kJointUnavailable;
  const double r = std::round(q / kJointScale);
  if (r < -32767.0 || r > 32767.0) return kJointUnavailable;
  return static_cast<std::int16_t>(r);
}

void put_joints(CanFrame& f, const JointState& v, std::size_t first) {
  for (std::size_t i = 0; i < 3; ++i) {
    put16(f, 2 + 2 * static_cast<int>(i), static_cast<std::uint16_t>(encode_joint(v.q[first + i])));
  }
}
bool get_joints(const CanFrame& f, JointState& v, std::size_t first) {
  for (std::size_t i = 0; i < 3; ++i) {
    const auto raw = static_cast<std::int16_t>(get16(f, 2 + 2 * static_cast<int>(i)));
    if (raw == kJointUnavailable) return false;
    v.q[first + i] = raw * kJointScale;
  }
  return true;
}

}  // namespace

std::string_view to_string(LimitReason r) {
  switch (r) {
    case LimitReason::kSeparation:
      return "separation";
    case LimitReason::kStartup:
      return "startup";
    case LimitReason::kCameraTimeout:
      return "camera_timeout";
    case LimitReason::kCameraInvalid:
      return "camera_invalid";
    case LimitReason::kControllerLink:
      return "controller_link";
    case LimitReason::kOverrun:
      return "overrun";
    case LimitReason::kShutdown:
      return "shutdown";
    case LimitReason::kConfiguration:
      return "configuration";
  }
  return "unknown";
}
std::string_view to_string(ControllerMode m) {
  switch (m) {
    case ControllerMode::kInit:
      return "init";
    case ControllerMode::kRunning:
      return "running";
    case ControllerMode::kProtectiveStop:
      return "protective_stop";
    case ControllerMode::kFault:
      return "fault";
  }
  return "unknown";
}
std::string_view to_string(StopReason r) {
  switch (r) {
    case StopReason::kNone:
      return "none";
    case StopReason::kLimitTimeout:
      return "limit_timeout";
    case StopReason::kLimitInvalid:
      return "limit_invalid";
    case StopReason::kLimitZero:
      return "limit_zero";
    case StopReason::kInternal:
      return "internal";
    case StopReason::kNoLimitYet:
      return "no_limit_yet";
  }
  return "unknown";
}
std::string_view to_string(WatchdogState w) {
  switch (w) {
    case WatchdogState::kWaiting:
      return "waiting";
    case WatchdogState::kOk:
      return "ok";
    case WatchdogState::kExpired:
      return "expired";
  }
  return "unknown";
}

CanFrame encode_speed_limit(const SpeedLimit& v) {
  CanFrame f = blank(MessageId::kSpeedLimit);
  put16(f, 2, to_unsigned(v.override_fraction, 0.0001, kFractionMax, 0));
  put16(f, 4, to_unsigned(v.max_tool_speed_mps, 0.001, 0xFFFF, 0));
  f.data[6] = static_cast<std::uint8_t>(v.reason);
  return f;
}
bool decode_speed_limit(const CanFrame& f, SpeedLimit& v) {
  if (!layout_ok(f, MessageId::kSpeedLimit) || f.data[7] != 0) return false;
  const std::uint16_t o = get16(f, 2);
  if (o > kFractionMax || f.data[6] > kLimitReasonMax) return false;
  v.override_fraction = o * 0.0001;
  v.max_tool_speed_mps = get16(f, 4) * 0.001;
  v.reason = static_cast<LimitReason>(f.data[6]);
  return true;
}

CanFrame encode_config_request(const ConfigRequest& v) {
  CanFrame f = blank(MessageId::kConfigRequest);
  f.data[2] = v.token;
  f.data[3] = static_cast<std::uint8_t>(v.item);
  return f;
}
bool decode_config_request(const CanFrame& f, ConfigRequest& v) {
  if (!layout_ok(f, MessageId::kConfigRequest)) return false;
  if (f.data[3] != 0 || f.data[4] != 0 || f.data[5] != 0 || f.data[6] != 0 || f.data[7] != 0) {
    return false;
  }
  v.token = f.data[2];
  v.item = ConfigItem::kStopping;
  return true;
}

CanFrame encode_joint_state_a(const JointState& v) {
  CanFrame f = blank(MessageId::kJointStateA);
  put_joints(f, v, 0);
  return f;
}
CanFrame encode_joint_state_b(const JointState& v) {
  CanFrame f = blank(MessageId::kJointStateB);
  put_joints(f, v, 3);
  return f;
}
bool decode_joint_state_a(const CanFrame& f, JointState& v) {
  return layout_ok(f, MessageId::kJointStateA) && get_joints(f, v, 0);
}
bool decode_joint_state_b(const CanFrame& f, JointState& v) {
  return layout_ok(f, MessageId::kJointStateB) && get_joints(f, v, 3);
}

CanFrame encode_controller_status(const ControllerStatus& v) {
  CanFrame f = blank(MessageId::kControllerStatus);
  f.data[2] = static_cast<std::uint8_t>(v.mode);
  f.data[3] = static_cast<std::uint8_t>(v.stop_reason);
  f.data[4] = static_cast<std::uint8_t>(v.watchdog);
  f.data[5] = v.limit_faults;
  put16(f, 6, to_unsigned(v.applied_override, 0.0001, kFractionMax, 0));
  return f;
}
bool decode_controller_status(const CanFrame& f, ControllerStatus& v) {
  if (!layout_ok(f, MessageId::kControllerStatus)) return false;
  const std::uint16_t o = get16(f, 6);
  if (f.data[2] > kControllerModeMax || f.data[3] > kStopReasonMax ||
      f.data[4] > kWatchdogStateMax || o > kFractionMax) {
    return false;
  }
  v.mode = static_cast<ControllerMode>(f.data[2]);
  v.stop_reason = static_cast<StopReason>(f.data[3]);
  v.watchdog = static_cast<WatchdogState>(f.data[4]);
  v.limit_faults = f.data[5];
  v.applied_override = o * 0.0001;
  return true;
}

CanFrame encode_config_response(const ConfigResponse& v) {
  CanFrame f = blank(MessageId::kConfigResponse);
  f.data[2] = v.token;
  f.data[3] = static_cast<std::uint8_t>(v.robot);
  // Unknown (NaN) or negative stopping figures are sent as the largest value: conservative.
  const auto longest = [](double x, double scale) {
    return (std::isnan(x) || x < 0.0) ? std::uint16_t{0xFFFF} : to_unsigned(x, scale, 0xFFFF, 0);
  };
  put16(f, 4, longest(v.stop_time_s, 0.001));
  put16(f, 6, longest(v.stop_distance_m, 0.001));
  return f;
}
bool decode_config_response(const CanFrame& f, ConfigResponse& v) {
  if (!layout_ok(f, MessageId::kConfigResponse)) return false;
  if (f.data[3] > static_cast<std::uint8_t>(RobotType::kStaubliRx160)) return false;
  v.token = f.data[2];
  v.robot = static_cast<RobotType>(f.data[3]);
  v.stop_time_s = get16(f, 4) * 0.001;
  v.stop_distance_m = get16(f, 6) * 0.001;
  return true;
}

CanFrame encode_heartbeat(const Heartbeat& v) {
  CanFrame f = blank(MessageId::kHeartbeat);
  f.data[2] = static_cast<std::uint8_t>(v.state);
  for (int i = 0; i < 4; ++i)
    f.data[4 + i] = static_cast<std::uint8_t>(v.uptime_ms >> (8 * i));
  return f;
}
bool decode_heartbeat(const CanFrame& f, Heartbeat& v) {
  if (!layout_ok(f, MessageId::kHeartbeat) || f.data[2] > kNodeStateMax || f.data[3] != 0) {
    return false;
  }
  v.state = static_cast<NodeState>(f.data[2]);
  v.uptime_ms = 0;
  for (int i = 0; i < 4; ++i)
    v.uptime_ms |= static_cast<std::uint32_t>(f.data[4 + i]) << (8 * i);
  return true;
}

}  // namespace vigil::ctl
