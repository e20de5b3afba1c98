#include "shared/wire/payload_image.hpp"

#include <cmath>
#include <cstring>

namespace vigil::wire {
namespace {

std::size_t bit_bytes(std::size_t n) {
  return (n + 7) / 8;
}

// Bit i of the plane is bit (i % 8) of byte i / 8, least significant bit first.
void write_bits(ByteWriter& w, std::span<const std::uint8_t> mask) {
  std::byte* p = w.take(bit_bytes(mask.size()));
  if (p == nullptr) return;
  std::memset(p, 0, bit_bytes(mask.size()));
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] != 0) p[i / 8] |= static_cast<std::byte>(1u << (i % 8));
  }
}
bool bit(std::span<const std::byte> plane, std::size_t i) {
  return ((std::to_integer<unsigned>(plane[i / 8]) >> (i % 8)) & 1u) != 0;
}
// Padding bits after pixel n - 1 must be zero, so that every payload has one encoding.
bool padding_clear(std::span<const std::byte> plane, std::size_t n) {
  if (n % 8 == 0) return true;
  return (std::to_integer<unsigned>(plane[n / 8]) >> (n % 8)) == 0;
}
void copy_bits(std::span<const std::byte> plane, std::span<std::uint8_t> out) {
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = bit(plane, i) ? 1 : 0;
}

bool valid_range(float r) {
  return std::isfinite(r) && r >= 0.0f;
}

// Amplitude follows the range's rules (finite, >= 0 where valid; 0 sent where invalid), so the
// same checks and writers serve both planes.
bool check_depth_input(std::size_t n, std::span<const float> range,
                       std::span<const std::uint8_t> valid, std::span<const float> amplitude) {
  if (range.size() != n || valid.size() != n || (!amplitude.empty() && amplitude.size() != n))
    return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (valid[i] != 0 && !valid_range(range[i])) return false;
    if (valid[i] != 0 && !amplitude.empty() && !valid_range(amplitude[i])) return false;
  }
  return true;
}
void write_ranges(ByteWriter& w, std::span<const float> range,
                  std::span<const std::uint8_t> valid) {
  std::byte* p = w.take(4 * range.size());
  if (p == nullptr) return;
  for (std::size_t i = 0; i < range.size(); ++i) {
    store_f32(p + 4 * i, valid[i] != 0 ? range[i] : 0.0f);
  }
}
// Valid pixels: finite value >= 0; invalid pixels: exactly +0.0 (one encoding per image). Used
// for the range and the amplitude plane.
bool ranges_ok(std::span<const std::byte> ranges, std::span<const std::byte> valid_plane,
               std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t raw = load_u32(ranges.data() + 4 * i);
    if (bit(valid_plane, i) ? !valid_range(std::bit_cast<float>(raw)) : raw != 0) return false;
  }
  return true;
}
void copy_ranges(std::span<const std::byte> ranges, std::span<float> out) {
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = load_f32(ranges.data() + 4 * i);
}

void write_prefix(ByteWriter& w, const FrameInfo& f, std::uint16_t width, std::uint16_t height,
                  std::uint8_t b16, std::uint8_t b17) {
  write_frame_info(w, f);
  w.u16(width);
  w.u16(height);
  w.u8(b16);
  w.u8(b17);
  w.u16(0);
}

// Reads the common 20-byte prefix; b16/b17 are the type-specific bytes.
Error read_prefix(ByteReader& r, const Limits& limits, FrameInfo& f, std::uint16_t& width,
                  std::uint16_t& height, std::uint8_t& b16, std::uint8_t& b17) {
  if (Error e = read_frame_info(r, f); e != Error::kOk) return e;
  width = r.u16();
  height = r.u16();
  b16 = r.u8();
  b17 = r.u8();
  const std::uint16_t reserved = r.u16();
  if (!r.ok()) return Error::kTruncated;
  if (reserved != 0) return Error::kReservedNonZero;
  if (width == 0 || height == 0) return Error::kBadValue;
  if (width > limits.max_width || height > limits.max_height) return Error::kCapacity;
  return Error::kOk;
}

Error finish(const ByteReader& r) {
  if (!r.ok()) return Error::kTruncated;
  return r.remaining() != 0 ? Error::kTrailingBytes : Error::kOk;
}

}  // namespace

std::size_t raw_image_size(CameraKind camera, std::uint16_t width, std::uint16_t height,
                           bool amplitude) {
  const std::size_t n = std::size_t{width} * height;
  if (n == 0) return 0;
  if (camera != CameraKind::kDepth) return kImagePrefixSize + n;
  return kImagePrefixSize + (amplitude ? 8 : 4) * n + bit_bytes(n);
}

std::size_t segmentation_size(CameraKind camera, std::uint16_t width, std::uint16_t height,
                              bool amplitude) {
  const std::size_t n = std::size_t{width} * height;
  if (n == 0) return 0;
  return kImagePrefixSize + bit_bytes(n) +
         (camera == CameraKind::kDepth ? (amplitude ? 8 : 4) * n + bit_bytes(n) : 0);
}

Result<std::size_t> encode_raw_depth(const RawImageInfo& info, std::span<const float> range,
                                     std::span<const std::uint8_t> valid,
                                     std::span<const float> amplitude, std::span<std::byte> out) {
  const std::size_t n = std::size_t{info.width} * info.height;
  if (n == 0 || info.frame.camera != CameraKind::kDepth || !valid_frame_info(info.frame) ||
      !check_depth_input(n, range, valid, amplitude)) {
    return {0, Error::kBadArgument};
  }
  const ImageFormat format =
      amplitude.empty() ? ImageFormat::kDepthRange : ImageFormat::kDepthRangeAmplitude;
  ByteWriter w(out);
  write_prefix(w, info.frame, info.width, info.height, static_cast<std::uint8_t>(format), 0);
  write_ranges(w, range, valid);
  if (!amplitude.empty()) write_ranges(w, amplitude, valid);
  write_bits(w, valid);
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Result<std::size_t> encode_raw_depth(const RawImageInfo& info, std::span<const float> range,
                                     std::span<const std::uint8_t> valid,
                                     std::span<std::byte> out) {
  return encode_raw_depth(info, range, valid, {}, out);
}

Result<std::size_t> encode_raw_colour(const RawImageInfo& info, std::span<const std::uint8_t> bayer,
                                      std::span<std::byte> out) {
  const std::size_t n = std::size_t{info.width} * info.height;
  if (n == 0 || info.frame.camera != CameraKind::kColour || !valid_frame_info(info.frame) ||
      bayer.size() != n || static_cast<std::uint8_t>(info.pattern) > 3) {
    return {0, Error::kBadArgument};
  }
  ByteWriter w(out);
  write_prefix(w, info.frame, info.width, info.height,
               static_cast<std::uint8_t>(ImageFormat::kBayer8),
               static_cast<std::uint8_t>(info.pattern));
  w.bytes(std::as_bytes(bayer));
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Error detail::decode_raw_image(std::span<const std::byte> payload, const Limits& limits,
                               RawImageInfo& info, std::span<float> range,
                               std::span<std::uint8_t> valid, std::span<float> amplitude,
                               std::span<std::uint8_t> bayer, bool copy) {
  ByteReader r(payload);
  RawImageInfo h;
  std::uint8_t format = 0, pattern = 0;
  if (Error e = read_prefix(r, limits, h.frame, h.width, h.height, format, pattern);
      e != Error::kOk) {
    return e;
  }
  const std::size_t n = std::size_t{h.width} * h.height;
  if (h.frame.camera == CameraKind::kDepth) {
    if (format != static_cast<std::uint8_t>(ImageFormat::kDepthRange) &&
        format != static_cast<std::uint8_t>(ImageFormat::kDepthRangeAmplitude)) {
      return Error::kBadValue;
    }
    if (pattern != 0) return Error::kReservedNonZero;
    h.has_amplitude = format == static_cast<std::uint8_t>(ImageFormat::kDepthRangeAmplitude);
    const std::span<const std::byte> ranges = r.bytes(4 * n);
    const std::span<const std::byte> amplitudes =
        h.has_amplitude ? r.bytes(4 * n) : ranges.first(0);
    const std::span<const std::byte> plane = r.bytes(bit_bytes(n));
    if (Error e = finish(r); e != Error::kOk) return e;
    if (!padding_clear(plane, n)) return Error::kReservedNonZero;
    if (!ranges_ok(ranges, plane, n)) return Error::kBadValue;
    if (h.has_amplitude && !ranges_ok(amplitudes, plane, n)) return Error::kBadValue;
    if (copy) {
      if (range.size() < n || valid.size() < n) return Error::kCapacity;
      if (h.has_amplitude && !amplitude.empty() && amplitude.size() < n) return Error::kCapacity;
      copy_ranges(ranges, range.first(n));
      copy_bits(plane, valid.first(n));
      if (h.has_amplitude && !amplitude.empty()) copy_ranges(amplitudes, amplitude.first(n));
    }
  } else {
    if (format != static_cast<std::uint8_t>(ImageFormat::kBayer8) || pattern > 3) {
      return Error::kBadValue;
    }
    h.pattern = static_cast<BayerPattern>(pattern);
    const std::span<const std::byte> pixels = r.bytes(n);
    if (Error e = finish(r); e != Error::kOk) return e;
    if (copy) {
      if (bayer.size() < n) return Error::kCapacity;
      std::memcpy(bayer.data(), pixels.data(), n);
    }
  }
  info = h;
  return Error::kOk;
}

Error decode_raw_image(std::span<const std::byte> payload, const Limits& limits, RawImageInfo& info,
                       std::span<float> range, std::span<std::uint8_t> valid,
                       std::span<float> amplitude, std::span<std::uint8_t> bayer) {
  return detail::decode_raw_image(payload, limits, info, range, valid, amplitude, bayer, true);
}

Error decode_raw_image(std::span<const std::byte> payload, const Limits& limits, RawImageInfo& info,
                       std::span<float> range, std::span<std::uint8_t> valid,
                       std::span<std::uint8_t> bayer) {
  return detail::decode_raw_image(payload, limits, info, range, valid, {}, bayer, true);
}

Result<std::size_t> encode_segmentation(const SegmentationInfo& info,
                                        std::span<const std::uint8_t> foreground,
                                        std::span<const float> range,
                                        std::span<const std::uint8_t> valid,
                                        std::span<const float> amplitude,
                                        std::span<std::byte> out) {
  const std::size_t n = std::size_t{info.width} * info.height;
  const bool depth = info.frame.camera == CameraKind::kDepth;
  if (n == 0 || !valid_frame_info(info.frame) || foreground.size() != n ||
      (depth ? !check_depth_input(n, range, valid, amplitude)
             : !range.empty() || !valid.empty() || !amplitude.empty())) {
    return {0, Error::kBadArgument};
  }
  ByteWriter w(out);
  // Has depth: 0 colour, 1 range, 2 range + amplitude.
  write_prefix(w, info.frame, info.width, info.height, depth ? (amplitude.empty() ? 1 : 2) : 0, 0);
  if (depth) {
    write_ranges(w, range, valid);
    if (!amplitude.empty()) write_ranges(w, amplitude, valid);
    write_bits(w, valid);
  }
  write_bits(w, foreground);
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Result<std::size_t> encode_segmentation(const SegmentationInfo& info,
                                        std::span<const std::uint8_t> foreground,
                                        std::span<const float> range,
                                        std::span<const std::uint8_t> valid,
                                        std::span<std::byte> out) {
  return encode_segmentation(info, foreground, range, valid, {}, out);
}

Error detail::decode_segmentation(std::span<const std::byte> payload, const Limits& limits,
                                  SegmentationInfo& info, std::span<std::uint8_t> foreground,
                                  std::span<float> range, std::span<std::uint8_t> valid,
                                  std::span<float> amplitude, bool copy) {
  ByteReader r(payload);
  SegmentationInfo h;
  std::uint8_t has_depth = 0, reserved = 0;
  if (Error e = read_prefix(r, limits, h.frame, h.width, h.height, has_depth, reserved);
      e != Error::kOk) {
    return e;
  }
  if (reserved != 0) return Error::kReservedNonZero;
  const bool depth = h.frame.camera == CameraKind::kDepth;
  if (depth ? (has_depth != 1 && has_depth != 2) : has_depth != 0) return Error::kBadValue;
  h.has_amplitude = has_depth == 2;
  const std::size_t n = std::size_t{h.width} * h.height;
  std::span<const std::byte> ranges, amplitudes, valid_plane;
  if (depth) {
    ranges = r.bytes(4 * n);
    if (h.has_amplitude) amplitudes = r.bytes(4 * n);
    valid_plane = r.bytes(bit_bytes(n));
  }
  const std::span<const std::byte> fg_plane = r.bytes(bit_bytes(n));
  if (Error e = finish(r); e != Error::kOk) return e;
  if (!padding_clear(fg_plane, n) || (depth && !padding_clear(valid_plane, n))) {
    return Error::kReservedNonZero;
  }
  if (depth && !ranges_ok(ranges, valid_plane, n)) return Error::kBadValue;
  if (h.has_amplitude && !ranges_ok(amplitudes, valid_plane, n)) return Error::kBadValue;
  const bool want_amplitude = h.has_amplitude && !amplitude.empty();
  if (copy) {
    if (foreground.size() < n || (depth && (range.size() < n || valid.size() < n)) ||
        (want_amplitude && amplitude.size() < n)) {
      return Error::kCapacity;
    }
    copy_bits(fg_plane, foreground.first(n));
    if (depth) {
      copy_ranges(ranges, range.first(n));
      copy_bits(valid_plane, valid.first(n));
    }
    if (want_amplitude) copy_ranges(amplitudes, amplitude.first(n));
  }
  info = h;
  return Error::kOk;
}

Error decode_segmentation(std::span<const std::byte> payload, const Limits& limits,
                          SegmentationInfo& info, std::span<std::uint8_t> foreground,
                          std::span<float> range, std::span<std::uint8_t> valid,
                          std::span<float> amplitude) {
  return detail::decode_segmentation(payload, limits, info, foreground, range, valid, amplitude,
                                     true);
}

Error decode_segmentation(std::span<const std::byte> payload, const Limits& limits,
                          SegmentationInfo& info, std::span<std::uint8_t> foreground,
                          std::span<float> range, std::span<std::uint8_t> valid) {
  return detail::decode_segmentation(payload, limits, info, foreground, range, valid, {}, true);
}

}  // namespace vigil::wire
