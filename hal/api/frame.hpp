#pragma once
// A captured frame as a HAL frame source lends it: one buffer of the source's ring, allocated
// when the source is opened. Depth frames follow the shape of time-of-flight vendor SDKs (a
// frame carries range, amplitude and confidence); colour frames are 8-bit raw Bayer mosaics as
// an IIDC camera's DMA ring delivers them.
#include <cstdint>
#include <span>

namespace vigil::hal {

enum class FrameKind : std::uint8_t { kDepth, kBayer };

// RGGB: row 0 is R G R G ..., row 1 is G B G B ... (the simulator's and the recordings' layout).
enum class BayerPattern : std::uint8_t { kRggb = 0, kGrbg = 1, kGbrg = 2, kBggr = 3 };

namespace frame_flag {
// The source could not deliver this frame's content (unreadable or corrupt replay file, a
// device transfer error): the pixels are not measurements. The pipeline treats every pixel as
// invalid (unseen: occupied) and the frame is counted.
inline constexpr std::uint32_t kCorrupt = 1u << 0;
// Frames were lost between the previous delivered frame and this one (sequence gap).
inline constexpr std::uint32_t kAfterDrop = 1u << 1;
}  // namespace frame_flag

struct Frame {
  FrameKind kind = FrameKind::kDepth;
  int width = 0;
  int height = 0;
  std::uint64_t sequence = 0;    // the source's capture counter: +1 per captured frame
  std::uint64_t capture_ns = 0;  // when the exposure was taken (the HAL clock's time base)
  std::uint32_t flags = 0;       // frame_flag bits
  // Depth (kind kDepth): radial range in metres along the pixel's ray, normalised amplitude
  // 0..1, and the sensor's confidence (0 = invalid, nonzero = valid measurement). Each has
  // width * height elements, row-major.
  std::span<float> range_m;
  std::span<float> amplitude;
  std::span<std::uint8_t> confidence;
  // Colour (kind kBayer): width * height raw bytes.
  std::span<std::uint8_t> bayer;
  BayerPattern pattern = BayerPattern::kRggb;
  int slot = -1;  // index of the ring buffer (the source's bookkeeping)
};

}  // namespace vigil::hal
