#pragma once
// Gateway -> camera payloads (PROTOCOL.md 5.6-5.8): type 32 robot state, type 33 configuration
// (level and thresholds, applied at run time without restart), type 34 time reference.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/error.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::wire {

// Joint positions in radians (revolute) or metres (prismatic), in the URDF's joint order.
struct RobotStateInfo {
  std::uint64_t measured_ns = 0;  // when the controller measured the joints (time base)
  std::uint32_t sequence = 0;     // the controller link's state counter
  std::uint32_t joint_count = 0;  // 1..255
  friend bool operator==(const RobotStateInfo&, const RobotStateInfo&) = default;
};
inline constexpr std::size_t kRobotStatePrefixSize = 16;
static_assert(kRobotStatePrefixSize == 8 + 4 + 1 + 1 + 2, "u64 u32 u8 u8 u16");
inline constexpr std::size_t kMaxJointsOnWire = 255;

std::size_t robot_state_size(std::size_t joints);
// joints.size() in 1..255, all finite (info.joint_count is ignored: taken from joints).
Result<std::size_t> encode_robot_state(const RobotStateInfo& info, std::span<const double> joints,
                                       std::span<std::byte> out);
// kCapacity when joint_count > limits.max_joints or joints.size().
Error decode_robot_state(std::span<const std::byte> payload, const Limits& limits,
                         RobotStateInfo& info, std::span<double> joints);

struct Configuration {
  std::uint32_t config_id = 0;          // non-zero; echoed in CameraStatus::config_id once applied
  std::uint8_t level = 0;               // processing level 0..5 (paper, Table I)
  float depth_noise_factor = 3.0f;      // A.a depth: foreground when closer by factor * sigma (> 0)
  float depth_min_margin_m = 0.05f;     // A.a depth: ... and by at least this margin (>= 0)
  float colour_threshold = 30.0f;       // A.a colour: difference threshold (>= 0)
  std::uint32_t min_object_pixels = 9;  // A.b: smaller components are noise
  float safety_margin_m = 0.0f;         // C.a: added to the robot's capsules (>= 0)
  friend bool operator==(const Configuration&, const Configuration&) = default;
};
inline constexpr std::size_t kConfigurationSize = 28;
static_assert(kConfigurationSize == 4 + 1 + 1 + 2 + 3 * 4 + 4 + 4);

Result<std::size_t> encode_configuration(const Configuration& c, std::span<std::byte> out);
Error decode_configuration(std::span<const std::byte> payload, Configuration& c);

struct TimeReference {
  std::uint64_t reference_ns = 0;    // the gateway's time base when this message was sealed
  std::uint32_t time_base_id = 0;    // changes when the gateway's time base restarts
  std::uint32_t uncertainty_ns = 0;  // bound on the reference's own error
  friend bool operator==(const TimeReference&, const TimeReference&) = default;
};
inline constexpr std::size_t kTimeReferenceSize = 16;
static_assert(kTimeReferenceSize == 8 + 4 + 4);

Result<std::size_t> encode_time_reference(const TimeReference& t, std::span<std::byte> out);
Error decode_time_reference(std::span<const std::byte> payload, TimeReference& t);

namespace detail {
Error decode_robot_state(std::span<const std::byte> payload, const Limits& limits,
                         RobotStateInfo& info, std::span<double> joints, bool copy);
}  // namespace detail

}  // namespace vigil::wire
