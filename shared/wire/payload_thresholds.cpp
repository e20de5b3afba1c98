#include "shared/wire/payload_thresholds.hpp"

#include <cmath>
#include <limits>

#include "shared/wire/bytes.hpp"

namespace vigil::wire {
namespace {

bool valid_threshold(float t) {
  return std::isfinite(t) || t == std::numeric_limits<float>::infinity();
}

}  // namespace

std::size_t thresholds_size(std::uint16_t width, std::uint16_t height) {
  const std::size_t n = std::size_t{width} * height;
  return n == 0 ? 0 : kThresholdsPrefixSize + 4 * n;
}

Result<std::size_t> encode_thresholds(const ThresholdsInfo& info, std::span<const float> threshold,
                                      std::span<std::byte> out) {
  const std::size_t size = thresholds_size(info.width, info.height);
  if (info.generation == 0 || size == 0 ||
      threshold.size() != std::size_t{info.width} * info.height) {
    return {0, Error::kBadArgument};
  }
  for (const float t : threshold) {
    if (!valid_threshold(t)) return {0, Error::kBadArgument};
  }
  if (out.size() < size) return {0, Error::kNoSpace};
  ByteWriter w(out);
  w.u8(info.generation);
  w.u8(static_cast<std::uint8_t>(CameraKind::kDepth));
  w.u16(0);
  w.u16(info.width);
  w.u16(info.height);
  for (const float t : threshold)
    w.f32(t);
  return {w.size(), Error::kOk};
}

Error decode_thresholds(std::span<const std::byte> payload, const Limits& limits,
                        ThresholdsInfo& info, std::span<float> threshold) {
  ByteReader r(payload);
  info.generation = r.u8();
  const std::uint8_t kind = r.u8();
  const std::uint16_t reserved = r.u16();
  info.width = r.u16();
  info.height = r.u16();
  if (!r.ok()) return Error::kTruncated;
  if (reserved != 0) return Error::kReservedNonZero;
  if (info.generation == 0 || kind != static_cast<std::uint8_t>(CameraKind::kDepth) ||
      info.width == 0 || info.height == 0) {
    return Error::kBadValue;
  }
  if (info.width > limits.max_width || info.height > limits.max_height) return Error::kCapacity;
  const std::size_t n = std::size_t{info.width} * info.height;
  if (!threshold.empty() && threshold.size() != n) return Error::kBadArgument;
  const std::span<const std::byte> values = r.bytes(4 * n);
  if (!r.ok()) return Error::kTruncated;
  if (r.remaining() != 0) return Error::kTrailingBytes;
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid_threshold(load_f32(values.data() + 4 * i))) return Error::kBadValue;
  }
  for (std::size_t i = 0; i < threshold.size(); ++i)  // only a valid payload is copied
    threshold[i] = load_f32(values.data() + 4 * i);
  return Error::kOk;
}

}  // namespace vigil::wire
