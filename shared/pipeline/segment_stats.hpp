#pragma once
// What a segmentation of one frame did (A.a), and counters over frames, so that a degraded
// frame is visible in status and logs rather than silently absorbed.
#include <cstdint>

namespace vigil::pipeline {

struct SegmentStats {
  // false: the frame was rejected (wrong size, missing data). If the output image had the right
  // shape every pixel of it is kInvalid (possibly occupied); otherwise nothing was written.
  bool ok = false;
  std::uint32_t foreground = 0;
  std::uint32_t background = 0;
  std::uint32_t invalid = 0;
  // Depth: valid pixels where training never saw the background (counted in foreground).
  std::uint32_t unknown_background = 0;
  // Depth: pixels flagged valid whose range is non-finite or <= 0 (counted in invalid).
  std::uint32_t bad_values = 0;
  // Depth: foreground pixels that only the amplitude cue found (range within the margin).
  std::uint32_t amplitude_only = 0;
  std::uint32_t morphology_added = 0;    // closing / dilation
  std::uint32_t morphology_removed = 0;  // opening
  // Colour: global illumination gain of this frame relative to the background model, and
  // whether it hit the configured limit (illumination changed more than the model allows:
  // objects of similar brightness may be missed, or the whole image may turn foreground).
  double gain = 1.0;
  bool gain_clamped = false;
  bool gain_unreliable = false;  // too few usable samples: gain taken as 1
};

struct SegmentCounters {
  std::uint64_t frames = 0;
  std::uint64_t rejected_frames = 0;
  std::uint64_t gain_clamped_frames = 0;
  std::uint64_t bad_values = 0;
  std::uint64_t unknown_background_pixels = 0;
};

}  // namespace vigil::pipeline
