#pragma once
// Fixed-size camera -> gateway payloads (PROTOCOL.md 5.4, 5.5): type 5 minimum distance (paper,
// Table I: level 5) and type 16 camera status, sent once per cycle as the heartbeat.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/error.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::wire {

namespace distance_flag {
// The closest occupied point is space the camera cannot see (not a detected object).
inline constexpr std::uint16_t kUnseenSpaceClosest = 1u << 0;
// Nothing occupied in this camera's monitored volume: distance is +infinity.
inline constexpr std::uint16_t kNoObject = 1u << 1;
// No detected object (only unseen space, or nothing): detected_distance is +infinity. Set
// whenever kNoObject is.
inline constexpr std::uint16_t kNoDetectedObject = 1u << 2;
inline constexpr std::uint16_t kDefined = kUnseenSpaceClosest | kNoObject | kNoDetectedObject;
}  // namespace distance_flag

struct MinimumDistance {
  FrameInfo frame;
  float distance = 0.0f;    // metres; finite >= 0, or +inf exactly when kNoObject is set
  Point3f robot_point;      // closest point on the robot's safety zone (workcell frame, metres)
  Point3f object_point;     // closest occupied point (workcell frame, metres)
  std::uint16_t flags = 0;  // distance_flag bits
  std::uint16_t object_count = 0;  // unknown objects the minimum was taken over (with guarded
                                   // volumes: also those found inside them)
  // The closest *detected* unknown object alone (unseen space left out): what the gateway's
  // plausibility check (principle 2) compares with other cameras' shadows; a camera's unseen
  // space is no evidence of an object. >= distance; +inf exactly when kNoDetectedObject is set
  // (then detected_point is 0). Equal to distance / object_point when kUnseenSpaceClosest is not
  // set.
  float detected_distance = 0.0f;
  Point3f detected_point;
  friend bool operator==(const MinimumDistance&, const MinimumDistance&) = default;
};
inline constexpr std::size_t kMinimumDistanceSize = 60;
static_assert(kMinimumDistanceSize ==
              kFrameInfoSize + 4 + 2 * kPoint3fSize + 2 + 2 + 4 + kPoint3fSize);

namespace status_flag {
inline constexpr std::uint16_t kDegraded = 1u << 0;
inline constexpr std::uint16_t kCaptureError = 1u << 1;
inline constexpr std::uint16_t kRobotStateStale = 1u << 2;
inline constexpr std::uint16_t kConfigRejected = 1u << 3;
inline constexpr std::uint16_t kNotSynchronised = 1u << 4;  // no valid time reference yet
inline constexpr std::uint16_t kDefined =
    kDegraded | kCaptureError | kRobotStateStale | kConfigRejected | kNotSynchronised;
}  // namespace status_flag

struct CameraStatus {
  std::uint8_t level = 0;  // processing level in effect, 0..5
  CameraKind camera = CameraKind::kDepth;
  std::uint16_t flags = 0;      // status_flag bits
  std::uint32_t config_id = 0;  // configuration in effect (0: the board's start-up default)
  std::uint32_t frames_captured = 0;
  std::uint32_t frames_dropped = 0;
  std::uint32_t overflow_count = 0;                    // capacity overflows (degraded frames)
  std::uint32_t robot_state_sequence = kNoRobotState;  // last robot state accepted
  std::uint32_t wire_faults = 0;                       // faults the camera's receiver counted
  std::uint32_t cycle_time_us = 0;                     // last cycle's processing time
  // Digest of the workcell the camera runs (PROTOCOL.md 5.5.1, shared/camera/workcell_digest.hpp);
  // 0: none given (the revision-3 layout, 4 bytes shorter).
  std::uint32_t workcell_digest = 0;
  // Digest of the camera's calibration (PROTOCOL.md 5.5.2, shared/camera/calibration_digest.hpp);
  // 0: none given (the revision-4 layout, 4 bytes shorter). Only with a workcell digest.
  std::uint32_t calibration_digest = 0;
  friend bool operator==(const CameraStatus&, const CameraStatus&) = default;
};
inline constexpr std::size_t kCameraStatusSize = 40;
inline constexpr std::size_t kCameraStatusSizeNoCalibration = 36;  // revision 4
inline constexpr std::size_t kCameraStatusSizeNoDigest = 32;       // revision 3, no digests
static_assert(kCameraStatusSize == 1 + 1 + 2 + 9 * 4, "u8 u8 u16, then nine u32");
static_assert(kCameraStatusSizeNoCalibration == kCameraStatusSize - 4);
static_assert(kCameraStatusSizeNoDigest == kCameraStatusSize - 8);

inline constexpr std::uint8_t kMaxLevel = 5;

// kBadArgument for values outside the documented ranges, kNoSpace when out is too small.
Result<std::size_t> encode_minimum_distance(const MinimumDistance& d, std::span<std::byte> out);
Error decode_minimum_distance(std::span<const std::byte> payload, MinimumDistance& d);

Result<std::size_t> encode_camera_status(const CameraStatus& s, std::span<std::byte> out);
Error decode_camera_status(std::span<const std::byte> payload, CameraStatus& s);

}  // namespace vigil::wire
