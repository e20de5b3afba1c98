#pragma once
// Object-list payloads (PROTOCOL.md 5.3): type 2 object pixels, type 3 object points, type 4
// hull vertices (paper, Table I: levels 2, 3, 4). A list is a sequence of objects, each an
// 8-byte entry (element count, kind, flags) followed by its elements. In the API the entries are
// one span and the elements of all objects another, concatenated in object order.
// Decoders copy into caller-owned spans and allocate nothing.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/error.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::wire {

struct ObjectPixelsInfo {
  FrameInfo frame;
  std::uint16_t width = 0;  // image size: every pixel has x < width, y < height
  std::uint16_t height = 0;
  std::uint32_t object_count = 0;
  std::uint32_t total_count = 0;  // pixels over all objects
  friend bool operator==(const ObjectPixelsInfo&, const ObjectPixelsInfo&) = default;
};

struct ObjectPointsInfo {
  FrameInfo frame;
  std::uint32_t object_count = 0;
  std::uint32_t total_count = 0;  // points / vertices over all objects
  friend bool operator==(const ObjectPointsInfo&, const ObjectPointsInfo&) = default;
};

inline constexpr std::size_t kObjectPixelsPrefixSize = 20;
inline constexpr std::size_t kObjectPointsPrefixSize = 16;
inline constexpr std::size_t kPixelSampleSizeDepth = 8;   // u16 x, u16 y, f32 range
inline constexpr std::size_t kPixelSampleSizeColour = 4;  // u16 x, u16 y
// Frame info, u16 width, u16 height, u16 object count, u8 has range, u8 reserved.
static_assert(kObjectPixelsPrefixSize == kFrameInfoSize + 2 + 2 + 2 + 1 + 1);
// Frame info, u16 object count, u16 reserved.
static_assert(kObjectPointsPrefixSize == kFrameInfoSize + 2 + 2);
static_assert(kPixelSampleSizeDepth == 2 + 2 + 4 && kPixelSampleSizeColour == 2 + 2);

std::size_t object_pixels_size(CameraKind camera, std::size_t objects, std::size_t pixels);
std::size_t object_points_size(std::size_t objects, std::size_t points);

// Encoders: sum of objects[i].count == elements.size(), every count >= 1, at most 65535
// objects, coordinates inside the image, ranges (depth) and points finite, ranges >= 0.
// kBadArgument otherwise (nothing meaningful written), kNoSpace when out is too small.
// O(elements).
Result<std::size_t> encode_object_pixels(const FrameInfo& frame, std::uint16_t width,
                                         std::uint16_t height, std::span<const ObjectEntry> objects,
                                         std::span<const PixelSample> pixels,
                                         std::span<std::byte> out);
Result<std::size_t> encode_object_points(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> points, std::span<std::byte> out);
Result<std::size_t> encode_hull_vertices(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> vertices,
                                         std::span<std::byte> out);

// Decoders: kCapacity when object_count > limits.max_objects or objects.size(), an object's
// count > limits.max_points_per_object, or the total > limits.max_total_points or the element
// span. Colour pixels decode with range 0. O(payload).
Error decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                           std::span<PixelSample> pixels);
Error decode_object_points(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> points);
Error decode_hull_vertices(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> vertices);

namespace detail {
// copy = false: validate only, output spans ignored (validate_payload()).
Error decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                           std::span<PixelSample> pixels, bool copy);
Error decode_point_lists(std::span<const std::byte> payload, const Limits& limits,
                         ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                         std::span<Point3f> points, bool copy);
}  // namespace detail

}  // namespace vigil::wire
