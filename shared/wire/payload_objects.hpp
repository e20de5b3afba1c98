#pragma once
// Object-list payloads (PROTOCOL.md 5.3): type 2 object pixels, type 3 object points, type 4
// hull vertices (paper, Table I: levels 2, 3, 4). A list is a sequence of objects, each an
// 8-byte entry (element count, kind, flags) followed by its elements. In the API the entries are
// one span and the elements of all objects another, concatenated in object order. Depth cameras
// that have an amplitude image send each listed pixel's amplitude too (types 2 and 3; in the API a
// third span, one value per pixel: type 2 per pixel sample, type 3 per near/far point pair), so
// that the gateway's B.a uses the camera's noise model.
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
  bool has_amplitude = false;     // depth: each pixel carries its amplitude (has range = 2)
  friend bool operator==(const ObjectPixelsInfo&, const ObjectPixelsInfo&) = default;
};

struct ObjectPointsInfo {
  FrameInfo frame;
  std::uint32_t object_count = 0;
  std::uint32_t total_count = 0;  // points / vertices over all objects
  bool has_amplitude = false;     // type 3, depth: one amplitude per point pair (near, far)
  friend bool operator==(const ObjectPointsInfo&, const ObjectPointsInfo&) = default;
};

inline constexpr std::size_t kObjectPixelsPrefixSize = 20;
inline constexpr std::size_t kObjectPointsPrefixSize = 16;
inline constexpr std::size_t kPixelSampleSizeDepth = 8;            // u16 x, u16 y, f32 range
inline constexpr std::size_t kPixelSampleSizeColour = 4;           // u16 x, u16 y
inline constexpr std::size_t kPixelSampleSizeDepthAmplitude = 12;  // + f32 amplitude
inline constexpr std::size_t kAmplitudeSize = 4;                   // f32 (type 3: per pair)
// Frame info, u16 width, u16 height, u16 object count, u8 has range, u8 reserved.
static_assert(kObjectPixelsPrefixSize == kFrameInfoSize + 2 + 2 + 2 + 1 + 1);
// Frame info, u16 object count, u8 has amplitude (type 3), u8 reserved.
static_assert(kObjectPointsPrefixSize == kFrameInfoSize + 2 + 1 + 1);
static_assert(kPixelSampleSizeDepth == 2 + 2 + 4 && kPixelSampleSizeColour == 2 + 2 &&
              kPixelSampleSizeDepthAmplitude == kPixelSampleSizeDepth + kAmplitudeSize);

// amplitude: depth payloads with amplitude (ignored for colour; type 3: points must be even).
std::size_t object_pixels_size(CameraKind camera, std::size_t objects, std::size_t pixels,
                               bool amplitude = false);
std::size_t object_points_size(std::size_t objects, std::size_t points, bool amplitude = false);

// Encoders: sum of objects[i].count == elements.size(), every count >= 1, at most 65535
// objects, coordinates inside the image, ranges (depth) and points finite, ranges >= 0.
// amplitude (depth only): empty (the payload carries none) or one finite value >= 0 per pixel
// (type 2: pixels.size(); type 3: points.size() / 2, every object's count even: near and far
// point of one pixel). kBadArgument otherwise (nothing meaningful written), kNoSpace when out is
// too small. O(elements).
Result<std::size_t> encode_object_pixels(const FrameInfo& frame, std::uint16_t width,
                                         std::uint16_t height, std::span<const ObjectEntry> objects,
                                         std::span<const PixelSample> pixels,
                                         std::span<const float> amplitude,
                                         std::span<std::byte> out);
Result<std::size_t> encode_object_pixels(const FrameInfo& frame, std::uint16_t width,
                                         std::uint16_t height, std::span<const ObjectEntry> objects,
                                         std::span<const PixelSample> pixels,
                                         std::span<std::byte> out);
Result<std::size_t> encode_object_points(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> points,
                                         std::span<const float> amplitude,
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
// span. Colour pixels decode with range 0. With info.has_amplitude the amplitudes go to
// amplitude (one per pixel / point pair) unless it is empty (checked, not copied); kCapacity when
// a non-empty amplitude span is too small. kBadValue for a non-finite or negative range or
// amplitude, an odd point count with amplitude (type 3), or amplitude from a colour camera.
// O(payload).
Error decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                           std::span<PixelSample> pixels, std::span<float> amplitude);
Error decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                           std::span<PixelSample> pixels);
Error decode_object_points(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> points, std::span<float> amplitude);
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
                           std::span<PixelSample> pixels, std::span<float> amplitude, bool copy);
// object_points: type 3 (a has-amplitude byte allowed), else type 4 (that byte must be 0).
Error decode_point_lists(std::span<const std::byte> payload, const Limits& limits,
                         ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                         std::span<Point3f> points, std::span<float> amplitude, bool object_points,
                         bool copy);
}  // namespace detail

}  // namespace vigil::wire
