#pragma once
// IidcFrameSource: a FireWire (IIDC) colour camera as a hal::FrameSource, over libdc1394's DMA
// ring through the IidcDevice seam. Zero copy: Frame::bayer points into the buffer libdc1394
// lends; enqueue() hands it back. Nothing is allocated per frame.
//
// Behaviour the pipeline can rely on:
// - Camera choice: by config.guid, or the only camera on the bus; mode, frame rate and Bayer
//   pattern as iidc_modes.hpp chooses them. Every start-up error names the key or the
//   libdc1394 call and the camera.
// - Ring order: libdc1394's juju backend refills buffers in the order they were queued but
//   hands them out in ring order, so a buffer given back out of order would later be delivered
//   with another frame's pixels. The source therefore passes returned buffers to the device in
//   dequeue order: a buffer enqueued before an older one still lent waits until that one comes
//   back. dequeue() reports kNoBuffer when no buffer is with the device.
// - Freshest frame: with skip_to_latest, dequeue() delivers the newest frame waiting and gives
//   the older ones straight back (their content is older than what the pipeline can use). They
//   count as dropped, and the delivered frame carries frame_flag::kAfterDrop.
// - Lost frames: a gap between consecutive frame timestamps of more than 1.5 frame intervals
//   means the device lost frames (the juju backend drops them silently when no buffer is
//   free, and reports frames_behind = 0): round(gap / interval) - 1 frames count as dropped,
//   the sequence number jumps by as many, and the next frame carries kAfterDrop.
// - Corruption: dc1394_capture_is_frame_corrupt -> frame_flag::kCorrupt, stats().corrupt.
// - Time: frame->timestamp is the wall-clock (CLOCK_REALTIME) microsecond at which the frame's
//   transfer began. capture_ns is on the HAL clock passed in: clock.now_ns() minus the frame's
//   age on the wall clock, minus one frame interval, because the exposure ended before the
//   transfer began and lasted up to one interval. That makes capture_ns no later than the true
//   start of exposure whenever the exposure time is at most a frame interval; the age of a
//   frame is overestimated, never under (a wall-clock step backwards shortens it by the step:
//   run the board with a monotonic-slewing NTP client). A frame without a timestamp (0) is
//   aged as if it had waited the whole ring.
// - Errors: a device failure returns kError with last_error() naming the call. A frame of the
//   wrong size or from outside the ring is given back and returns kError. enqueue() of a frame
//   that is not lent out by this source is ignored and counted (usage_errors()); a failed
//   dc1394_capture_enqueue is reported by the next dequeue() as kError.
// One thread owns a source. The frames it lent become invalid when the source is destroyed.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hal/api/clock.hpp"
#include "hal/api/frame_source.hpp"
#include "hal/iidc/iidc_config.hpp"
#include "hal/iidc/iidc_device.hpp"
#include "hal/iidc/iidc_modes.hpp"

namespace vigil::hal {

struct IidcOptions {
  int width = 640;  // the camera file's image size
  int height = 480;
  int ring_size = 4;  // DMA buffers (the board description), 2 .. 64
  bool skip_to_latest = true;
};

// "0x00b09d0100a01b2c (AVT Guppy F-036C)"; the unit too when it is not 0.
std::string describe(const IidcCameraId& camera);

class IidcFrameSource final : public FrameSource {
 public:
  // Enumerates the bus, opens the camera, sets mode, frame rate, ISO speed, sets up capture
  // with options.ring_size buffers (DC1394_CAPTURE_FLAGS_DEFAULT: channel and bandwidth
  // allocation) and starts transmission. `clock` is the HAL time base of Frame::capture_ns; it
  // must outlive the source. On failure returns nullptr with `error` (what was set up is torn
  // down again). Start-up only.
  static std::unique_ptr<IidcFrameSource> open(std::unique_ptr<IidcDevice> device,
                                               const IidcConfig& config, const IidcOptions& options,
                                               const Clock& clock, std::string& error);

  // Stops transmission, gives lent buffers back, stops capture, frees the camera, then the
  // library context: the order libdc1394 needs.
  ~IidcFrameSource() override;
  IidcFrameSource(const IidcFrameSource&) = delete;
  IidcFrameSource& operator=(const IidcFrameSource&) = delete;

  const SourceInfo& info() const override { return info_; }
  // Waits up to timeout_ns (poll on the capture descriptor). O(ring_size).
  CaptureResult dequeue(std::uint64_t timeout_ns) override;
  // O(ring_size).
  void enqueue(Frame& frame) override;
  SourceStats stats() const override { return stats_; }
  std::string_view last_error() const override { return {error_, error_len_}; }

  const IidcCameraId& camera() const { return camera_; }
  const ModeChoice& mode() const { return mode_; }
  std::uint64_t usage_errors() const { return usage_errors_; }

 private:
  enum class SlotState : std::uint8_t { kDevice, kLent, kReturned, kLost };
  struct Slot {
    dc1394video_frame_t* dc = nullptr;
    SlotState state = SlotState::kDevice;
    std::uint64_t sequence = 0;
  };
  enum class Take : std::uint8_t { kOk, kError };

  IidcFrameSource(std::unique_ptr<IidcDevice> device, const IidcOptions& options,
                  const Clock& clock);
  bool start(const IidcConfig& config, std::string& error);
  // Registers a frame the device handed out: checks it, numbers it, marks its slot lent.
  Take take(dc1394video_frame_t* dc, int& slot);
  void give_back(int slot);  // marks returned and passes returned buffers on in ring order
  void flush_returned();
  int device_buffers() const;
  void set_error(const char* format, ...) __attribute__((format(printf, 2, 3)));

  std::unique_ptr<IidcDevice> device_;
  const Clock& clock_;
  IidcOptions options_;
  SourceInfo info_;
  IidcCameraId camera_;
  ModeChoice mode_;
  bool camera_open_ = false;
  bool capturing_ = false;
  bool transmitting_ = false;

  std::vector<Slot> slots_;
  std::vector<Frame> frames_;
  std::vector<int> order_;  // FIFO of slots not yet back with the device, in dequeue order
  std::size_t order_head_ = 0;
  std::size_t order_count_ = 0;

  std::uint64_t interval_us_ = 0;
  std::uint64_t last_timestamp_us_ = 0;
  std::uint64_t next_sequence_ = 0;
  std::uint64_t last_delivered_ = 0;
  bool delivered_any_ = false;
  bool enqueue_failed_ = false;
  SourceStats stats_;
  std::uint64_t usage_errors_ = 0;
  char error_[256] = {};
  std::size_t error_len_ = 0;
};

}  // namespace vigil::hal
