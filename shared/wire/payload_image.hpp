#pragma once
// Image payloads (PROTOCOL.md 5.2): type 0 raw image, type 1 segmentation image. Sizes are
// constant for a given camera (paper, Table I: levels 0 and 1). Masks travel bit-packed; in the
// API they are one byte per pixel (0 = false, anything else = true), row-major, width * height.
// Depth images carry the PMD's normalised amplitude beside the range when the camera has it
// (the gateway's A.a amplitude cue and B.a noise model are the camera's: one body of code).
// Decoders copy into caller-owned spans and allocate nothing.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/error.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::wire {

enum class ImageFormat : std::uint8_t {
  kDepthRange = 1,           // float32 range per pixel (metres along the ray) + validity bit plane
  kBayer8 = 2,               // 8-bit raw Bayer mosaic
  kDepthRangeAmplitude = 3,  // as kDepthRange, + float32 normalised amplitude per pixel
};
enum class BayerPattern : std::uint8_t { kRggb = 0, kGrbg = 1, kGbrg = 2, kBggr = 3 };

// The format follows frame.camera: depth cameras send kDepthRange, colour cameras kBayer8.
struct RawImageInfo {
  FrameInfo frame;
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  BayerPattern pattern = BayerPattern::kRggb;  // colour only; 0 on the wire for depth
  // Depth: the payload carries amplitude (format kDepthRangeAmplitude). Set by the decoder;
  // encoders ignore it (a non-empty amplitude span decides).
  bool has_amplitude = false;
  friend bool operator==(const RawImageInfo&, const RawImageInfo&) = default;
};

struct SegmentationInfo {
  FrameInfo frame;
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  bool has_amplitude = false;  // depth: as RawImageInfo::has_amplitude (has depth = 2)
  friend bool operator==(const SegmentationInfo&, const SegmentationInfo&) = default;
};

// Frame info, u16 width, u16 height, u8 format / has-depth, u8 pattern / reserved, u16 reserved.
inline constexpr std::size_t kImagePrefixSize = 20;
static_assert(kImagePrefixSize == kFrameInfoSize + 2 + 2 + 1 + 1 + 2);

// Payload sizes; 0 for a zero width or height. amplitude: depth with the amplitude plane
// (4 bytes per pixel more); ignored for colour.
std::size_t raw_image_size(CameraKind camera, std::uint16_t width, std::uint16_t height,
                           bool amplitude = false);
std::size_t segmentation_size(CameraKind camera, std::uint16_t width, std::uint16_t height,
                              bool amplitude = false);

// Depth: range and valid have width*height entries; a valid pixel's range must be finite and
// >= 0 (invalid pixels are sent as range 0). amplitude: empty (the camera has none: the payload
// carries none) or width*height entries, a valid pixel's finite and >= 0 (invalid pixels are sent
// as amplitude 0). Colour: bayer has width*height bytes.
// kBadArgument on any mismatch, kNoSpace when out is too small. O(pixels).
Result<std::size_t> encode_raw_depth(const RawImageInfo& info, std::span<const float> range,
                                     std::span<const std::uint8_t> valid,
                                     std::span<const float> amplitude, std::span<std::byte> out);
Result<std::size_t> encode_raw_depth(const RawImageInfo& info, std::span<const float> range,
                                     std::span<const std::uint8_t> valid, std::span<std::byte> out);
Result<std::size_t> encode_raw_colour(const RawImageInfo& info, std::span<const std::uint8_t> bayer,
                                      std::span<std::byte> out);

// Decodes type 0. Depth fills range and valid (0/1) and, when info.has_amplitude, amplitude;
// colour fills bayer; the other spans may be empty (an empty amplitude span: amplitude checked,
// not copied). kBadValue for a non-finite or negative range or amplitude of a valid pixel, or a
// non-zero one of an invalid pixel; kCapacity when the image exceeds limits or a non-empty
// output span is too small.
Error decode_raw_image(std::span<const std::byte> payload, const Limits& limits, RawImageInfo& info,
                       std::span<float> range, std::span<std::uint8_t> valid,
                       std::span<float> amplitude, std::span<std::uint8_t> bayer);
Error decode_raw_image(std::span<const std::byte> payload, const Limits& limits, RawImageInfo& info,
                       std::span<float> range, std::span<std::uint8_t> valid,
                       std::span<std::uint8_t> bayer);

// Type 1: the foreground mask, and for depth cameras also the range and validity (and, when the
// camera has it, the amplitude) of every pixel (range, valid and amplitude empty for colour).
Result<std::size_t> encode_segmentation(const SegmentationInfo& info,
                                        std::span<const std::uint8_t> foreground,
                                        std::span<const float> range,
                                        std::span<const std::uint8_t> valid,
                                        std::span<const float> amplitude, std::span<std::byte> out);
Result<std::size_t> encode_segmentation(const SegmentationInfo& info,
                                        std::span<const std::uint8_t> foreground,
                                        std::span<const float> range,
                                        std::span<const std::uint8_t> valid,
                                        std::span<std::byte> out);
Error decode_segmentation(std::span<const std::byte> payload, const Limits& limits,
                          SegmentationInfo& info, std::span<std::uint8_t> foreground,
                          std::span<float> range, std::span<std::uint8_t> valid,
                          std::span<float> amplitude);
Error decode_segmentation(std::span<const std::byte> payload, const Limits& limits,
                          SegmentationInfo& info, std::span<std::uint8_t> foreground,
                          std::span<float> range, std::span<std::uint8_t> valid);

namespace detail {
// Validation without copying (copy = false ignores the output spans): one code path for
// decode_* and validate_payload().
Error decode_raw_image(std::span<const std::byte> payload, const Limits& limits, RawImageInfo& info,
                       std::span<float> range, std::span<std::uint8_t> valid,
                       std::span<float> amplitude, std::span<std::uint8_t> bayer, bool copy);
Error decode_segmentation(std::span<const std::byte> payload, const Limits& limits,
                          SegmentationInfo& info, std::span<std::uint8_t> foreground,
                          std::span<float> range, std::span<std::uint8_t> valid,
                          std::span<float> amplitude, bool copy);
}  // namespace detail

}  // namespace vigil::wire
