#pragma once
// The ring of a frame source that fills its frames in software (the simulator renders them, a
// replay reads them from files): buffers allocated once, lent to the application by dequeue()
// and given back by enqueue(), as a V4L2 or libdc1394 DMA ring does. The bookkeeping that every
// such source needs, in one place: which buffers are lent, and rejection of frames that are not
// (a foreign frame, a copy of a frame, one enqueued twice), without ever corrupting the ring.
#include <cstdint>
#include <vector>

#include "hal/api/frame.hpp"

namespace vigil::posix {

inline constexpr int kMaxRingSize = 64;

class FrameRing {
 public:
  // Allocates `size` buffers of width x height pixels: depth frames get range, confidence and
  // (with_amplitude) amplitude planes (without: an empty amplitude span), colour frames a Bayer
  // plane; kind, size and slot of each Frame are set, the pixels zeroed. Throws
  // std::invalid_argument for size outside 1..kMaxRingSize or dimensions outside 1..65535.
  FrameRing(hal::FrameKind kind, int width, int height, int size, bool with_amplitude = true);
  FrameRing(const FrameRing&) = delete;
  FrameRing& operator=(const FrameRing&) = delete;

  int size() const { return static_cast<int>(frames_.size()); }
  int lent_count() const { return lent_count_; }

  // The next free buffer in ring order, marked lent, its layout (kind, size, planes, slot)
  // restored; nullptr when every buffer is lent. O(size), no heap.
  hal::Frame* acquire();
  // Gives a lent buffer back. A frame that is not a lent buffer of this ring (found by address,
  // whatever its slot field says) is ignored, counted in usage_errors(), and false returned.
  // Restores the buffer's slot field. O(size), no heap.
  bool release(hal::Frame& frame);
  bool is_lent(const hal::Frame& frame) const { return lent_index(frame) >= 0; }
  // The buffer index of a lent frame (by address), -1 for any other frame. O(size).
  int lent_index(const hal::Frame& frame) const;
  std::uint64_t usage_errors() const { return usage_errors_; }

  // Buffer i (0..size-1), lent or not: for a source's own use and for tests.
  hal::Frame& buffer(int i) { return frames_[static_cast<std::size_t>(i)]; }
  // Resets buffer i's kind, size, planes and slot (the application may have changed the fields
  // of a lent frame; the source then still writes only into the ring's own memory). No heap.
  void restore(int i);

 private:
  int index_of(const hal::Frame& frame) const;  // -1 when not one of ours

  hal::FrameKind kind_ = hal::FrameKind::kDepth;
  int width_ = 0;
  int height_ = 0;
  bool with_amplitude_ = true;
  std::vector<hal::Frame> frames_;
  std::vector<bool> lent_;
  std::vector<float> range_, amplitude_;
  std::vector<std::uint8_t> bytes_;  // confidence (depth) or Bayer (colour) planes
  int next_ = 0;                     // where acquire() starts looking
  int lent_count_ = 0;
  std::uint64_t usage_errors_ = 0;
};

}  // namespace vigil::posix
