#pragma once
// Pieces shared by the payload layouts (PROTOCOL.md section 5): the frame prefix of every
// camera -> gateway image/object/distance payload, the receiver's fixed capacities, and the
// element types of object lists.
#include <cstddef>
#include <cstdint>

#include "shared/wire/bytes.hpp"
#include "shared/wire/error.hpp"

namespace vigil::wire {

enum class CameraKind : std::uint8_t { kDepth = 0, kColour = 1 };

inline constexpr std::uint32_t kNoRobotState = 0xFFFFFFFFu;

// FrameInfo::flags bits; any other bit set is rejected.
namespace frame_flag {
inline constexpr std::uint16_t kDegraded = 1u << 0;          // camera not fully trustworthy
inline constexpr std::uint16_t kCapacityOverflow = 1u << 1;  // a capacity overflowed: merged
inline constexpr std::uint16_t kRobotStateStale = 1u << 2;   // robot state older than allowed
// Revision 5: captured before the camera had a time reference (PROTOCOL.md 5.8): the capture
// stamp is the camera's own clock, its age at the gateway unknown.
inline constexpr std::uint16_t kNotSynchronised = 1u << 3;
inline constexpr std::uint16_t kDefined =
    kDegraded | kCapacityOverflow | kRobotStateStale | kNotSynchronised;
}  // namespace frame_flag

// Prefix of payload types 0..5 (12 bytes, PROTOCOL.md table 5.1).
struct FrameInfo {
  std::uint32_t frame_number = 0;                      // the camera's capture counter
  std::uint32_t robot_state_sequence = kNoRobotState;  // robot state used for B.a / C.b
  std::uint16_t flags = 0;                             // frame_flag bits
  CameraKind camera = CameraKind::kDepth;
  // Depth: generation (1..255) of the foreground thresholds the frame was segmented with
  // (payload type 6, PROTOCOL.md 5.9); 0 = none. Colour: always 0.
  std::uint8_t thresholds = 0;
  friend bool operator==(const FrameInfo&, const FrameInfo&) = default;
};
inline constexpr std::size_t kFrameInfoSize = 12;
static_assert(kFrameInfoSize == 4 + 4 + 2 + 1 + 1, "frame info: u32 u32 u16 u8 u8");

inline void write_frame_info(ByteWriter& w, const FrameInfo& f) {
  w.u32(f.frame_number);
  w.u32(f.robot_state_sequence);
  w.u16(f.flags);
  w.u8(static_cast<std::uint8_t>(f.camera));
  w.u8(f.thresholds);
}
inline bool valid_camera_kind(std::uint8_t k) {
  return k <= 1;
}
// kTruncated, kReservedNonZero (undefined flag bit), kBadValue (camera kind, a colour camera's
// thresholds generation).
inline Error read_frame_info(ByteReader& r, FrameInfo& f) {
  f.frame_number = r.u32();
  f.robot_state_sequence = r.u32();
  f.flags = r.u16();
  const std::uint8_t kind = r.u8();
  f.thresholds = r.u8();
  if (!r.ok()) return Error::kTruncated;
  if ((f.flags & ~frame_flag::kDefined) != 0) return Error::kReservedNonZero;
  if (!valid_camera_kind(kind)) return Error::kBadValue;
  f.camera = static_cast<CameraKind>(kind);
  if (f.camera == CameraKind::kColour && f.thresholds != 0) return Error::kBadValue;
  return Error::kOk;
}
inline bool valid_frame_info(const FrameInfo& f) {
  return (f.flags & ~frame_flag::kDefined) == 0 &&
         valid_camera_kind(static_cast<std::uint8_t>(f.camera)) &&
         (f.camera == CameraKind::kDepth || f.thresholds == 0);
}

// The receiver's fixed capacities (from the board / gateway configuration). A payload whose
// counts exceed them is rejected with kCapacity before anything is copied.
struct Limits {
  std::uint16_t max_width = 0;
  std::uint16_t max_height = 0;
  std::uint32_t max_objects = 0;            // objects per payload
  std::uint32_t max_points_per_object = 0;  // pixels, points or vertices of one object
  std::uint32_t max_total_points = 0;       // over all objects of one payload
  std::uint32_t max_joints = 0;             // robot state
};

// What an object of a list stands for (PROTOCOL.md 5.3).
enum class ObjectKind : std::uint8_t {
  kDetected = 0,  // foreground: an unknown object seen by the camera
  kUnseen = 1,    // space the camera cannot see (invalid depth rays): counts as occupied
  kRobot = 2,     // the robot's virtual detection (known object)
};
inline bool valid_object_kind(std::uint8_t k) {
  return k <= 2;
}

namespace object_flag {
inline constexpr std::uint8_t kMerged = 1u << 0;  // capacity overflow: several objects merged
inline constexpr std::uint8_t kDefined = kMerged;
}  // namespace object_flag

// One object of an object list; its elements are the next `count` entries of the element span.
struct ObjectEntry {
  std::uint32_t count = 0;
  ObjectKind kind = ObjectKind::kDetected;
  std::uint8_t flags = 0;
  friend bool operator==(const ObjectEntry&, const ObjectEntry&) = default;
};
inline constexpr std::size_t kObjectEntrySize = 8;
static_assert(kObjectEntrySize == 4 + 1 + 1 + 2, "object entry: u32 u8 u8 u16");

struct PixelSample {
  std::uint16_t x = 0;
  std::uint16_t y = 0;
  float range = 0.0f;  // metres along the ray; depth cameras only (colour: not on the wire)
  friend bool operator==(const PixelSample&, const PixelSample&) = default;
};

struct Point3f {
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
  friend bool operator==(const Point3f&, const Point3f&) = default;
};
inline constexpr std::size_t kPoint3fSize = 12;
static_assert(kPoint3fSize == 3 * sizeof(float));

}  // namespace vigil::wire
