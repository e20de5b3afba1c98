#include "shared/wire/payload_objects.hpp"

#include <cmath>

namespace vigil::wire {
namespace {

bool finite(const Point3f& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
bool valid_range(float r) {
  return std::isfinite(r) && r >= 0.0f;
}

bool valid_entry(const ObjectEntry& o) {
  return o.count >= 1 && valid_object_kind(static_cast<std::uint8_t>(o.kind)) &&
         (o.flags & ~object_flag::kDefined) == 0;
}

// Encoder-side consistency of the entries with the element span.
bool entries_match(std::span<const ObjectEntry> objects, std::size_t elements) {
  if (objects.size() > 0xFFFFu) return false;
  std::size_t sum = 0;
  for (const ObjectEntry& o : objects) {
    if (!valid_entry(o)) return false;
    sum += o.count;
  }
  return sum == elements;
}

void write_entry(ByteWriter& w, const ObjectEntry& o) {
  w.u32(o.count);
  w.u8(static_cast<std::uint8_t>(o.kind));
  w.u8(o.flags);
  w.u16(0);
}

Error read_entry(ByteReader& r, const Limits& limits, ObjectEntry& o) {
  o.count = r.u32();
  const std::uint8_t kind = r.u8();
  o.flags = r.u8();
  const std::uint16_t reserved = r.u16();
  if (!r.ok()) return Error::kTruncated;
  if (reserved != 0 || (o.flags & ~object_flag::kDefined) != 0) return Error::kReservedNonZero;
  if (!valid_object_kind(kind) || o.count == 0) return Error::kBadValue;
  if (o.count > limits.max_points_per_object) return Error::kCapacity;
  o.kind = static_cast<ObjectKind>(kind);
  return Error::kOk;
}

// Walks object_count objects: entries, then elements read by read_elem (element_size bytes each).
// Every count is checked against the capacities before its elements are read; the byte count
// is checked before the element loop, so garbage counts cost O(1).
template <typename T, typename ReadElem>
Error read_list(ByteReader& r, std::size_t object_count, const Limits& limits,
                std::span<ObjectEntry> objects, std::span<T> elems, bool copy,
                std::size_t element_size, std::uint32_t& total_out, ReadElem read_elem) {
  if (object_count > limits.max_objects || (copy && object_count > objects.size())) {
    return Error::kCapacity;
  }
  std::size_t total = 0;
  for (std::size_t i = 0; i < object_count; ++i) {
    ObjectEntry o;
    if (Error e = read_entry(r, limits, o); e != Error::kOk) return e;
    if (limits.max_total_points - total < o.count) return Error::kCapacity;
    if (copy && elems.size() - total < o.count) return Error::kCapacity;
    if (r.remaining() / element_size < o.count) return Error::kTruncated;
    for (std::size_t j = 0; j < o.count; ++j) {
      T v;
      if (Error e = read_elem(r, v); e != Error::kOk) return e;
      if (copy) elems[total + j] = v;
    }
    if (copy) objects[i] = o;
    total += o.count;
  }
  if (!r.ok()) return Error::kTruncated;
  if (r.remaining() != 0) return Error::kTrailingBytes;
  total_out = static_cast<std::uint32_t>(total);
  return Error::kOk;
}

Error read_point(ByteReader& r, Point3f& p) {
  p.x = r.f32();
  p.y = r.f32();
  p.z = r.f32();
  if (!r.ok()) return Error::kTruncated;
  return finite(p) ? Error::kOk : Error::kBadValue;
}

}  // namespace

std::size_t object_pixels_size(CameraKind camera, std::size_t objects, std::size_t pixels) {
  const std::size_t elem =
      camera == CameraKind::kDepth ? kPixelSampleSizeDepth : kPixelSampleSizeColour;
  return kObjectPixelsPrefixSize + kObjectEntrySize * objects + elem * pixels;
}

std::size_t object_points_size(std::size_t objects, std::size_t points) {
  return kObjectPointsPrefixSize + kObjectEntrySize * objects + kPoint3fSize * points;
}

Result<std::size_t> encode_object_pixels(const FrameInfo& frame, std::uint16_t width,
                                         std::uint16_t height, std::span<const ObjectEntry> objects,
                                         std::span<const PixelSample> pixels,
                                         std::span<std::byte> out) {
  const bool depth = frame.camera == CameraKind::kDepth;
  if (!valid_frame_info(frame) || width == 0 || height == 0 ||
      !entries_match(objects, pixels.size())) {
    return {0, Error::kBadArgument};
  }
  for (const PixelSample& p : pixels) {
    if (p.x >= width || p.y >= height || (depth && !valid_range(p.range))) {
      return {0, Error::kBadArgument};
    }
  }
  ByteWriter w(out);
  write_frame_info(w, frame);
  w.u16(width);
  w.u16(height);
  w.u16(static_cast<std::uint16_t>(objects.size()));
  w.u8(depth ? 1 : 0);
  w.u8(0);
  std::size_t next = 0;
  for (const ObjectEntry& o : objects) {
    write_entry(w, o);
    for (std::size_t j = 0; j < o.count; ++j, ++next) {
      w.u16(pixels[next].x);
      w.u16(pixels[next].y);
      if (depth) w.f32(pixels[next].range);
    }
  }
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

namespace {
Result<std::size_t> encode_point_lists(const FrameInfo& frame, std::span<const ObjectEntry> objects,
                                       std::span<const Point3f> points, std::span<std::byte> out) {
  if (!valid_frame_info(frame) || !entries_match(objects, points.size())) {
    return {0, Error::kBadArgument};
  }
  for (const Point3f& p : points) {
    if (!finite(p)) return {0, Error::kBadArgument};
  }
  ByteWriter w(out);
  write_frame_info(w, frame);
  w.u16(static_cast<std::uint16_t>(objects.size()));
  w.u16(0);
  std::size_t next = 0;
  for (const ObjectEntry& o : objects) {
    write_entry(w, o);
    for (std::size_t j = 0; j < o.count; ++j, ++next) {
      w.f32(points[next].x);
      w.f32(points[next].y);
      w.f32(points[next].z);
    }
  }
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}
}  // namespace

Result<std::size_t> encode_object_points(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> points,
                                         std::span<std::byte> out) {
  return encode_point_lists(frame, objects, points, out);
}

Result<std::size_t> encode_hull_vertices(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> vertices,
                                         std::span<std::byte> out) {
  return encode_point_lists(frame, objects, vertices, out);
}

Error detail::decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                                   ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                                   std::span<PixelSample> pixels, bool copy) {
  ByteReader r(payload);
  ObjectPixelsInfo h;
  if (Error e = read_frame_info(r, h.frame); e != Error::kOk) return e;
  h.width = r.u16();
  h.height = r.u16();
  h.object_count = r.u16();
  const std::uint8_t has_range = r.u8();
  const std::uint8_t reserved = r.u8();
  if (!r.ok()) return Error::kTruncated;
  if (reserved != 0) return Error::kReservedNonZero;
  const bool depth = h.frame.camera == CameraKind::kDepth;
  if (h.width == 0 || h.height == 0 || has_range != (depth ? 1 : 0)) return Error::kBadValue;
  if (h.width > limits.max_width || h.height > limits.max_height) return Error::kCapacity;
  const std::size_t elem = depth ? kPixelSampleSizeDepth : kPixelSampleSizeColour;
  auto read_pixel = [&](ByteReader& rd, PixelSample& p) {
    p.x = rd.u16();
    p.y = rd.u16();
    p.range = depth ? rd.f32() : 0.0f;
    if (!rd.ok()) return Error::kTruncated;
    if (p.x >= h.width || p.y >= h.height || !valid_range(p.range)) return Error::kBadValue;
    return Error::kOk;
  };
  if (Error e = read_list(r, h.object_count, limits, objects, pixels, copy, elem, h.total_count,
                          read_pixel);
      e != Error::kOk) {
    return e;
  }
  info = h;
  return Error::kOk;
}

Error detail::decode_point_lists(std::span<const std::byte> payload, const Limits& limits,
                                 ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                                 std::span<Point3f> points, bool copy) {
  ByteReader r(payload);
  ObjectPointsInfo h;
  if (Error e = read_frame_info(r, h.frame); e != Error::kOk) return e;
  h.object_count = r.u16();
  const std::uint16_t reserved = r.u16();
  if (!r.ok()) return Error::kTruncated;
  if (reserved != 0) return Error::kReservedNonZero;
  if (Error e = read_list(r, h.object_count, limits, objects, points, copy, kPoint3fSize,
                          h.total_count, read_point);
      e != Error::kOk) {
    return e;
  }
  info = h;
  return Error::kOk;
}

Error decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                           std::span<PixelSample> pixels) {
  return detail::decode_object_pixels(payload, limits, info, objects, pixels, true);
}

Error decode_object_points(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> points) {
  return detail::decode_point_lists(payload, limits, info, objects, points, true);
}

Error decode_hull_vertices(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> vertices) {
  return detail::decode_point_lists(payload, limits, info, objects, vertices, true);
}

}  // namespace vigil::wire
