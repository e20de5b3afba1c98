#pragma once
// Frame source: capture through a ring of buffers allocated at open (as libdc1394 and V4L2 do).
// The application dequeues a filled buffer, uses it in place, and enqueues it back; nothing is
// copied or allocated per frame. One thread owns a source.
#include <cstdint>
#include <string_view>

#include "hal/api/frame.hpp"

namespace vigil::hal {

struct SourceInfo {
  FrameKind kind = FrameKind::kDepth;
  int width = 0;
  int height = 0;
  double fps = 0.0;          // nominal frame rate
  int ring_size = 0;         // buffers in the ring (from the board description)
  std::string_view backend;  // "sim", "replay", "iidc", ...
};

enum class CaptureStatus : std::uint8_t {
  kOk,        // frame points to a filled buffer, lent until enqueue()
  kTimeout,   // no frame within the timeout
  kEnd,       // the source has no more frames (end of a replay, --frames reached in sim)
  kNoBuffer,  // every buffer is lent out: the caller must enqueue first (a usage error)
  kError,     // the device failed; last_error() says what and where
};

struct CaptureResult {
  CaptureStatus status = CaptureStatus::kError;
  Frame* frame = nullptr;
};

struct SourceStats {
  std::uint64_t captured = 0;  // frames delivered
  std::uint64_t dropped = 0;   // frames the device produced but the ring had no room for
  std::uint64_t corrupt = 0;   // frames delivered with frame_flag::kCorrupt
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const SourceInfo& info() const = 0;
  // Waits up to timeout_ns for the next frame (the only call of the pipeline thread that may
  // block). No heap allocation.
  virtual CaptureResult dequeue(std::uint64_t timeout_ns) = 0;
  // Gives a dequeued frame's buffer back to the ring. A frame not from this source, or one
  // already enqueued, is ignored and counted as a usage error (never corrupts the ring).
  virtual void enqueue(Frame& frame) = 0;
  virtual SourceStats stats() const = 0;
  // What went wrong at the last kError (or a corrupt frame): names the file, device or call.
  // Valid until the next call on the source.
  virtual std::string_view last_error() const = 0;
};

}  // namespace vigil::hal
