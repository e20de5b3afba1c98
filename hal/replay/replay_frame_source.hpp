#pragma once
// A recording (hal/sim/RECORDING.md) as a HAL frame source: the camera's camera.yaml
// (shared/camera/camera_file.hpp) lists the frames and their files; dequeue() reads the next
// frame's files into a ring buffer, paced like a live camera, so the firmware and the gateway
// run on recorded data exactly as on a camera (the "replay" backend). A recording's empty-cell
// frames (camera.yaml background_frames: its first frames, hal/sim/RECORDING.md) come first,
// once and unpaced, for the background to be learned from; then the cell in operation.
//
// PMD frames: range from range_m (.npy float32, NaN = invalid) or, when a recording has none,
// from range_mm (16-bit PGM millimetres, 0 = invalid); validity from valid (8-bit PGM, 0 or
// 255) when recorded; confidence = 255 where the pixel is valid and its range finite and > 0,
// else 0. The range of an invalid pixel is kept as recorded (NaN, or 0 from range_mm): only
// confidence says whether a pixel was measured. Amplitude from amplitude (.npy) when the
// recording has it; a recording without amplitude files gives frames with an EMPTY amplitude
// span (has_amplitude() false): "not measured" rather than a made-up zero image, so the
// pipeline learns and segments without the amplitude cue (or refuses, visibly, when it was
// configured to need it). Colour frames: the bayer 8-bit PGM.
//
// A missing or corrupt frame file while running never stops the source: the frame is delivered
// with frame_flag::kCorrupt, every pixel invalid (range NaN, amplitude NaN, confidence 0;
// colour: 0), stats().corrupt counts it, and last_error() names the file and the problem, e.g.
//   rec/pmd1/range_m_000003.npy: shape (120, 150) != (120, 160)
// File names and read buffers are prepared at open: dequeue() and enqueue() perform no heap
// allocation (POSIX open/read/close into the buffers). One thread owns a source.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hal/api/clock.hpp"
#include "hal/api/frame_source.hpp"
#include "hal/posix/frame_ring.hpp"
#include "hal/replay/frame_files.hpp"
#include "shared/camera/camera_file.hpp"

namespace vigil::replay {

struct ReplayOptions {
  int ring_size = 4;  // capture buffers (the board's ring_buffers), 1..posix::kMaxRingSize
  // Deliver each frame at its recorded time (start_ns + t * 1e9) as a live camera would; a
  // consumer that falls more than a frame behind gets the newest due frame, the skipped ones
  // counted as dropped (hal/posix/frame_pacing.hpp). Off: every frame at once, in order. The
  // empty-cell frames (background_frames()) are never paced nor skipped.
  bool pacing = true;
  // Start again after the last frame with the first frame of the cell in operation (the
  // empty-cell frames come once; sequence numbers and times keep increasing); off: kEnd.
  bool loop = false;
  // Clock time of t = 0 of the recording; nullopt: the clock's time at open.
  std::optional<std::uint64_t> start_ns;
};

class ReplayFrameSource final : public hal::FrameSource {
 public:
  // Opens the recording of one camera through its camera.yaml. Throws config::Error naming the
  // file for a missing or malformed camera.yaml (load_camera_file), a file that lists no
  // frames, or frames without the files replay needs (pmd: range_m or range_mm; colour:
  // bayer); std::invalid_argument for a ring size out of range. Frame files are not opened
  // here: a missing one is a corrupt frame when its turn comes. `clock` must outlive the source.
  ReplayFrameSource(const std::string& camera_yaml, hal::Clock& clock,
                    const ReplayOptions& options = {});
  ReplayFrameSource(cam::CameraFile camera, hal::Clock& clock, const ReplayOptions& options = {});
  ReplayFrameSource(const ReplayFrameSource&) = delete;
  ReplayFrameSource& operator=(const ReplayFrameSource&) = delete;

  // --- hal::FrameSource ----------------------------------------------------------------------
  const hal::SourceInfo& info() const override { return info_; }
  // kOk: the next frame (sequence = the recorded frame index, + (last - first index + 1) per
  // completed loop; capture_ns = start_ns + t * 1e9; kAfterDrop when frames were skipped by
  // pacing or the recorded indices jump; kCorrupt for an unreadable frame); kTimeout (pacing:
  // not due within timeout_ns); kEnd after the last frame without loop; kNoBuffer when every
  // buffer is lent. O(pixels) per frame, no heap.
  hal::CaptureResult dequeue(std::uint64_t timeout_ns) override;
  void enqueue(hal::Frame& frame) override { ring_.release(frame); }
  hal::SourceStats stats() const override { return stats_; }
  std::string_view last_error() const override { return error_.view(); }

  const cam::CameraFile& camera() const { return camera_; }
  bool has_amplitude() const { return amplitude_; }
  // The recording's empty-cell frames (camera.yaml background_frames): the first this many
  // frames dequeue() delivers, for the background to be learned from; 0 when the recording has
  // none (then nothing in it is known to show the empty cell).
  std::uint64_t background_frames() const { return background_; }
  // Capture time of replay position p: the empty-cell frames once, then the frames of the cell
  // in operation, looped (frame_at()).
  std::uint64_t capture_ns(std::uint64_t position) const;
  // Frames given back that were not lent (foreign, copies, twice).
  std::uint64_t usage_errors() const { return ring_.usage_errors(); }

 private:
  enum Plane : std::size_t { kRange, kValid, kAmplitude, kBayer, kPlanes };

  bool read_depth(std::size_t j, hal::Frame& frame);
  bool read_colour(std::size_t j, hal::Frame& frame);
  // Reads and checks plane p of frame j; samples receives the checked sample bytes.
  bool load(std::size_t j, Plane p, std::span<const std::uint8_t>& samples);
  const std::string& path(std::size_t j, Plane p) const { return paths_[j * kPlanes + p]; }
  void mark_corrupt(hal::Frame& frame);
  // Index into camera_.frames of replay position p, and its loop (0 for the empty cell).
  std::size_t frame_at(std::uint64_t position, std::uint64_t& loop) const;

  cam::CameraFile camera_;
  hal::Clock& clock_;
  ReplayOptions options_;
  bool depth_ = true;
  bool range_from_npy_ = true;  // range_m present (else range_mm)
  bool valid_plane_ = false;    // valid present
  bool amplitude_ = false;      // amplitude present
  hal::SourceInfo info_;
  posix::FrameRing ring_;
  std::vector<std::string> paths_;    // per frame, per plane (empty: not read)
  std::vector<std::uint8_t> buffer_;  // one file: header + the largest plane + 1
  std::uint64_t start_ns_ = 0;
  std::size_t background_ = 0;       // empty-cell frames first (not looped, not paced)
  double loop_period_s_ = 0.0;       // recorded span (cell in operation) + one frame period
  std::uint64_t loop_sequence_ = 0;  // last - first recorded index + 1
  std::uint64_t next_ = 0;           // next replay position
  std::optional<std::uint64_t> last_sequence_;
  hal::SourceStats stats_;
  Message problem_;  // what the current frame's file has wrong
  Message error_;    // path + problem of the last corrupt frame
};

}  // namespace vigil::replay
