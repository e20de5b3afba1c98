#pragma once
// The seam between the IIDC frame source and libdc1394: one virtual per library call the
// source makes, with libdc1394's own types, so that the real implementation
// (dc1394_device.hpp) is a one-line pass-through per call and everything with logic in it —
// camera choice, mode choice, the buffer ring, timestamps, drop detection — lives in code that
// the unit tests run against a fake device (tests/hal/iidc/fake_iidc_device.hpp).
//
// Object lifetime mirrors libdc1394: constructing a device is dc1394_new (the library context),
// open_camera/close_camera are dc1394_camera_new_unit/dc1394_camera_free, destroying the
// device is dc1394_free. All camera calls need an open camera; capture calls need
// capture_setup. The per-frame calls (wait_readable, dequeue, enqueue, is_frame_corrupt,
// timestamp_clock_us) must not allocate.
#include <dc1394/dc1394.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vigil::hal {

// A camera on the bus as enumeration reports it.
struct IidcCameraId {
  std::uint64_t guid = 0;
  int unit = 0;
  std::string vendor;
  std::string model;
};

class IidcDevice {
 public:
  virtual ~IidcDevice() = default;  // dc1394_free (after close_camera)

  // dc1394_camera_enumerate, then per camera dc1394_camera_new_unit / dc1394_camera_free to read
  // vendor and model. Start-up only.
  virtual dc1394error_t enumerate(std::vector<IidcCameraId>& out) = 0;
  virtual dc1394error_t open_camera(std::uint64_t guid, int unit) = 0;  // dc1394_camera_new_unit
  virtual void close_camera() = 0;                                      // dc1394_camera_free

  // Queries (start-up).
  virtual dc1394error_t supported_modes(dc1394video_modes_t& out) = 0;
  virtual dc1394error_t supported_framerates(dc1394video_mode_t mode, dc1394framerates_t& out) = 0;
  virtual dc1394error_t format7_mode_info(dc1394video_mode_t mode, dc1394format7mode_t& out) = 0;

  // Settings (start-up).
  virtual dc1394error_t set_operation_mode(dc1394operation_mode_t mode) = 0;
  virtual dc1394error_t set_iso_speed(dc1394speed_t speed) = 0;
  virtual dc1394error_t set_mode(dc1394video_mode_t mode) = 0;
  virtual dc1394error_t set_framerate(dc1394framerate_t rate) = 0;
  virtual dc1394error_t set_format7_roi(dc1394video_mode_t mode, dc1394color_coding_t coding,
                                        std::int32_t packet_size, std::int32_t left,
                                        std::int32_t top, std::int32_t width,
                                        std::int32_t height) = 0;  // dc1394_format7_set_roi
  virtual dc1394error_t capture_setup(std::uint32_t buffers, std::uint32_t flags) = 0;
  virtual dc1394error_t capture_stop() = 0;
  virtual dc1394error_t set_transmission(dc1394switch_t on) = 0;

  // Per frame. wait_readable: poll() on dc1394_capture_get_fileno for up to timeout_ms; returns
  // > 0 when readable (or interrupted: look again), 0 on timeout, -errno on failure.
  virtual int wait_readable(int timeout_ms) = 0;
  // dc1394_capture_dequeue; with DC1394_CAPTURE_POLICY_POLL `frame` is nullptr when none waits.
  virtual dc1394error_t dequeue(dc1394capture_policy_t policy, dc1394video_frame_t*& frame) = 0;
  virtual dc1394error_t enqueue(dc1394video_frame_t* frame) = 0;  // dc1394_capture_enqueue
  virtual bool is_frame_corrupt(dc1394video_frame_t* frame) = 0;
  // Now on the clock of dc1394video_frame_t::timestamp, in microseconds: on Linux the wall clock
  // (CLOCK_REALTIME; the juju backend stamps frames from the FireWire cycle timer ioctl's
  // local_time, which is gettimeofday time).
  virtual std::uint64_t timestamp_clock_us() = 0;
};

}  // namespace vigil::hal
