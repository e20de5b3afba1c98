#pragma once
// Type 6, foreground thresholds (PROTOCOL.md 5.9, revision 3): a depth camera's per-pixel range
// below which a pixel is foreground (DepthSegmenter::foreground_threshold()). The gateway builds
// the camera's blind layer from them (shared/pipeline/blind_layer.hpp) when it completes levels
// 1..4, so the space behind the thresholds is not claimed free (ARCHITECTURE.md principle 1).
// Frames name the generation of the thresholds they were segmented with (FrameInfo::thresholds).
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/error.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::wire {

struct ThresholdsInfo {
  std::uint8_t generation = 0;  // 1..255 (FrameInfo::thresholds of the frames segmented with them)
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  friend bool operator==(const ThresholdsInfo&, const ThresholdsInfo&) = default;
};

// u8 generation, u8 camera kind (0: depth), u16 reserved, u16 width, u16 height.
inline constexpr std::size_t kThresholdsPrefixSize = 8;
static_assert(kThresholdsPrefixSize == 1 + 1 + 2 + 2 + 2);

// 8 + 4 x width x height; 0 for a zero width or height.
std::size_t thresholds_size(std::uint16_t width, std::uint16_t height);

// A threshold is finite (metres along the pixel's ray; below 0 when the noise margin exceeds the
// background's range: no range is below it), or +infinity (the pixel's background is unknown: it
// has no blind segment). threshold has width x height entries.
// kBadArgument for generation 0, a zero size, a size mismatch or a bad threshold; kNoSpace when
// out is too small. O(pixels), no heap.
Result<std::size_t> encode_thresholds(const ThresholdsInfo& info, std::span<const float> threshold,
                                      std::span<std::byte> out);
// Copies the thresholds into `threshold` (exactly width x height entries, or empty: validate
// only). kTruncated / kTrailingBytes for a wrong length, kReservedNonZero, kBadValue (generation
// 0, camera kind not depth, zero size, a NaN or -inf threshold), kCapacity above the
// limits' image size, kBadArgument for an output of the wrong size. O(pixels), no heap.
Error decode_thresholds(std::span<const std::byte> payload, const Limits& limits,
                        ThresholdsInfo& info, std::span<float> threshold);

}  // namespace vigil::wire
