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

// Walks object_count objects: entries, then elements read by read_elem(reader, value, index)
// (element_size bytes each on average; index counts elements over all objects; count_multiple:
// every count a multiple of it, else kBadValue). Every count is checked against the capacities
// before its elements are read; the byte count is checked before the element loop, so garbage
// counts cost O(1).
template <typename T, typename ReadElem>
Error read_list(ByteReader& r, std::size_t object_count, const Limits& limits,
                std::span<ObjectEntry> objects, std::span<T> elems, bool copy,
                std::size_t element_size, std::uint32_t count_multiple, std::uint32_t& total_out,
                ReadElem read_elem) {
  if (object_count > limits.max_objects || (copy && object_count > objects.size())) {
    return Error::kCapacity;
  }
  std::size_t total = 0;
  for (std::size_t i = 0; i < object_count; ++i) {
    ObjectEntry o;
    if (Error e = read_entry(r, limits, o); e != Error::kOk) return e;
    if (o.count % count_multiple != 0) return Error::kBadValue;
    if (limits.max_total_points - total < o.count) return Error::kCapacity;
    if (copy && elems.size() - total < o.count) return Error::kCapacity;
    if (r.remaining() / element_size < o.count) return Error::kTruncated;
    for (std::size_t j = 0; j < o.count; ++j) {
      T v;
      if (Error e = read_elem(r, v, total + j); e != Error::kOk) return e;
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

bool amplitudes_ok(std::span<const float> amplitude) {
  for (const float a : amplitude) {
    if (!valid_range(a)) return false;
  }
  return true;
}

// Reads one amplitude into amplitude[index] (copy and a non-empty span); kCapacity when the span
// is too small.
Error read_amplitude(ByteReader& r, std::span<float> amplitude, std::size_t index, bool copy) {
  const float a = r.f32();
  if (!r.ok()) return Error::kTruncated;
  if (!valid_range(a)) return Error::kBadValue;
  if (copy && !amplitude.empty()) {
    if (index >= amplitude.size()) return Error::kCapacity;
    amplitude[index] = a;
  }
  return Error::kOk;
}

Result<std::size_t> encode_point_lists(const FrameInfo& frame, std::span<const ObjectEntry> objects,
                                       std::span<const Point3f> points,
                                       std::span<const float> amplitude, bool object_points,
                                       std::span<std::byte> out) {
  if (!valid_frame_info(frame) || !entries_match(objects, points.size())) {
    return {0, Error::kBadArgument};
  }
  for (const Point3f& p : points) {
    if (!finite(p)) return {0, Error::kBadArgument};
  }
  const bool with_amplitude = !amplitude.empty();
  if (with_amplitude) {
    if (!object_points || frame.camera != CameraKind::kDepth ||
        amplitude.size() * 2 != points.size() || !amplitudes_ok(amplitude)) {
      return {0, Error::kBadArgument};
    }
    for (const ObjectEntry& o : objects) {
      if (o.count % 2 != 0) return {0, Error::kBadArgument};
    }
  }
  ByteWriter w(out);
  write_frame_info(w, frame);
  w.u16(static_cast<std::uint16_t>(objects.size()));
  w.u8(with_amplitude ? 1 : 0);
  w.u8(0);
  std::size_t next = 0;
  for (const ObjectEntry& o : objects) {
    write_entry(w, o);
    for (std::size_t j = 0; j < o.count; ++j, ++next) {
      w.f32(points[next].x);
      w.f32(points[next].y);
      w.f32(points[next].z);
      // After the far point of each pair: that pixel's amplitude.
      if (with_amplitude && next % 2 == 1) w.f32(amplitude[next / 2]);
    }
  }
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

}  // namespace

std::size_t object_pixels_size(CameraKind camera, std::size_t objects, std::size_t pixels,
                               bool amplitude) {
  const std::size_t elem =
      camera != CameraKind::kDepth
          ? kPixelSampleSizeColour
          : (amplitude ? kPixelSampleSizeDepthAmplitude : kPixelSampleSizeDepth);
  return kObjectPixelsPrefixSize + kObjectEntrySize * objects + elem * pixels;
}

std::size_t object_points_size(std::size_t objects, std::size_t points, bool amplitude) {
  return kObjectPointsPrefixSize + kObjectEntrySize * objects + kPoint3fSize * points +
         (amplitude ? kAmplitudeSize * (points / 2) : 0);
}

Result<std::size_t> encode_object_pixels(const FrameInfo& frame, std::uint16_t width,
                                         std::uint16_t height, std::span<const ObjectEntry> objects,
                                         std::span<const PixelSample> pixels,
                                         std::span<const float> amplitude,
                                         std::span<std::byte> out) {
  const bool depth = frame.camera == CameraKind::kDepth;
  const bool with_amplitude = !amplitude.empty();
  if (!valid_frame_info(frame) || width == 0 || height == 0 ||
      !entries_match(objects, pixels.size()) ||
      (with_amplitude &&
       (!depth || amplitude.size() != pixels.size() || !amplitudes_ok(amplitude)))) {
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
  // Has range: 0 colour, 1 range, 2 range + amplitude.
  w.u8(depth ? (with_amplitude ? 2 : 1) : 0);
  w.u8(0);
  std::size_t next = 0;
  for (const ObjectEntry& o : objects) {
    write_entry(w, o);
    for (std::size_t j = 0; j < o.count; ++j, ++next) {
      w.u16(pixels[next].x);
      w.u16(pixels[next].y);
      if (depth) w.f32(pixels[next].range);
      if (with_amplitude) w.f32(amplitude[next]);
    }
  }
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Result<std::size_t> encode_object_pixels(const FrameInfo& frame, std::uint16_t width,
                                         std::uint16_t height, std::span<const ObjectEntry> objects,
                                         std::span<const PixelSample> pixels,
                                         std::span<std::byte> out) {
  return encode_object_pixels(frame, width, height, objects, pixels, {}, out);
}

Result<std::size_t> encode_object_points(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> points,
                                         std::span<const float> amplitude,
                                         std::span<std::byte> out) {
  return encode_point_lists(frame, objects, points, amplitude, true, out);
}

Result<std::size_t> encode_object_points(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> points,
                                         std::span<std::byte> out) {
  return encode_point_lists(frame, objects, points, {}, true, out);
}

Result<std::size_t> encode_hull_vertices(const FrameInfo& frame,
                                         std::span<const ObjectEntry> objects,
                                         std::span<const Point3f> vertices,
                                         std::span<std::byte> out) {
  return encode_point_lists(frame, objects, vertices, {}, false, out);
}

Error detail::decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                                   ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                                   std::span<PixelSample> pixels, std::span<float> amplitude,
                                   bool copy) {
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
  if (h.width == 0 || h.height == 0 ||
      (depth ? (has_range != 1 && has_range != 2) : has_range != 0)) {
    return Error::kBadValue;
  }
  if (h.width > limits.max_width || h.height > limits.max_height) return Error::kCapacity;
  h.has_amplitude = has_range == 2;
  const std::size_t elem =
      !depth ? kPixelSampleSizeColour
             : (h.has_amplitude ? kPixelSampleSizeDepthAmplitude : kPixelSampleSizeDepth);
  auto read_pixel = [&](ByteReader& rd, PixelSample& p, std::size_t index) {
    p.x = rd.u16();
    p.y = rd.u16();
    p.range = depth ? rd.f32() : 0.0f;
    if (!rd.ok()) return Error::kTruncated;
    if (p.x >= h.width || p.y >= h.height || !valid_range(p.range)) return Error::kBadValue;
    return h.has_amplitude ? read_amplitude(rd, amplitude, index, copy) : Error::kOk;
  };
  if (Error e = read_list(r, h.object_count, limits, objects, pixels, copy, elem, 1, h.total_count,
                          read_pixel);
      e != Error::kOk) {
    return e;
  }
  info = h;
  return Error::kOk;
}

Error detail::decode_point_lists(std::span<const std::byte> payload, const Limits& limits,
                                 ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                                 std::span<Point3f> points, std::span<float> amplitude,
                                 bool object_points, bool copy) {
  ByteReader r(payload);
  ObjectPointsInfo h;
  if (Error e = read_frame_info(r, h.frame); e != Error::kOk) return e;
  h.object_count = r.u16();
  const std::uint8_t has_amplitude = r.u8();
  const std::uint8_t reserved = r.u8();
  if (!r.ok()) return Error::kTruncated;
  // Type 4 (and colour type 3): the has-amplitude byte is reserved.
  const bool amplitude_allowed = object_points && h.frame.camera == CameraKind::kDepth;
  if (reserved != 0 || (!amplitude_allowed && has_amplitude != 0)) return Error::kReservedNonZero;
  if (has_amplitude > 1) return Error::kBadValue;
  h.has_amplitude = has_amplitude == 1;
  // With amplitude: pairs of points, then the pair's amplitude (14 bytes per point on average).
  auto read_elem = [&](ByteReader& rd, Point3f& p, std::size_t index) {
    if (Error e = read_point(rd, p); e != Error::kOk) return e;
    return h.has_amplitude && index % 2 == 1 ? read_amplitude(rd, amplitude, index / 2, copy)
                                             : Error::kOk;
  };
  const std::size_t elem = h.has_amplitude ? kPoint3fSize + kAmplitudeSize / 2 : kPoint3fSize;
  if (Error e = read_list(r, h.object_count, limits, objects, points, copy, elem,
                          h.has_amplitude ? 2 : 1, h.total_count, read_elem);
      e != Error::kOk) {
    return e;
  }
  info = h;
  return Error::kOk;
}

Error decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                           std::span<PixelSample> pixels, std::span<float> amplitude) {
  return detail::decode_object_pixels(payload, limits, info, objects, pixels, amplitude, true);
}

Error decode_object_pixels(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPixelsInfo& info, std::span<ObjectEntry> objects,
                           std::span<PixelSample> pixels) {
  return detail::decode_object_pixels(payload, limits, info, objects, pixels, {}, true);
}

Error decode_object_points(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> points, std::span<float> amplitude) {
  return detail::decode_point_lists(payload, limits, info, objects, points, amplitude, true, true);
}

Error decode_object_points(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> points) {
  return detail::decode_point_lists(payload, limits, info, objects, points, {}, true, true);
}

Error decode_hull_vertices(std::span<const std::byte> payload, const Limits& limits,
                           ObjectPointsInfo& info, std::span<ObjectEntry> objects,
                           std::span<Point3f> vertices) {
  return detail::decode_point_lists(payload, limits, info, objects, vertices, {}, false, true);
}

}  // namespace vigil::wire
