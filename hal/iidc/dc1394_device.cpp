// libdc1394 pass-through: each member is one library call (see iidc_device.hpp). The only logic
// is in enumerate (open each camera briefly for its vendor and model) and wait_readable (poll).
#include "hal/iidc/dc1394_device.hpp"

#include <poll.h>

#include <cerrno>
#include <ctime>

namespace vigil::hal {
namespace {

class Dc1394Device final : public IidcDevice {
 public:
  explicit Dc1394Device(dc1394_t* context) : context_(context) {}
  ~Dc1394Device() override {
    close_camera();
    dc1394_free(context_);
  }
  Dc1394Device(const Dc1394Device&) = delete;
  Dc1394Device& operator=(const Dc1394Device&) = delete;

  dc1394error_t enumerate(std::vector<IidcCameraId>& out) override {
    out.clear();
    dc1394camera_list_t* list = nullptr;
    const dc1394error_t err = dc1394_camera_enumerate(context_, &list);
    if (err != DC1394_SUCCESS) return err;
    for (std::uint32_t i = 0; i < list->num; ++i) {
      IidcCameraId id;
      id.guid = list->ids[i].guid;
      id.unit = list->ids[i].unit;
      if (dc1394camera_t* cam = dc1394_camera_new_unit(context_, id.guid, id.unit)) {
        id.vendor = cam->vendor != nullptr ? cam->vendor : "";
        id.model = cam->model != nullptr ? cam->model : "";
        dc1394_camera_free(cam);
      }
      out.push_back(std::move(id));
    }
    dc1394_camera_free_list(list);
    return DC1394_SUCCESS;
  }

  dc1394error_t open_camera(std::uint64_t guid, int unit) override {
    close_camera();
    camera_ = dc1394_camera_new_unit(context_, guid, unit);
    return camera_ != nullptr ? DC1394_SUCCESS : DC1394_FAILURE;
  }
  void close_camera() override {
    if (camera_ != nullptr) dc1394_camera_free(camera_);
    camera_ = nullptr;
  }

  dc1394error_t supported_modes(dc1394video_modes_t& out) override {
    return dc1394_video_get_supported_modes(camera_, &out);
  }
  dc1394error_t supported_framerates(dc1394video_mode_t mode, dc1394framerates_t& out) override {
    return dc1394_video_get_supported_framerates(camera_, mode, &out);
  }
  dc1394error_t format7_mode_info(dc1394video_mode_t mode, dc1394format7mode_t& out) override {
    return dc1394_format7_get_mode_info(camera_, mode, &out);
  }
  dc1394error_t set_operation_mode(dc1394operation_mode_t mode) override {
    return dc1394_video_set_operation_mode(camera_, mode);
  }
  dc1394error_t set_iso_speed(dc1394speed_t speed) override {
    return dc1394_video_set_iso_speed(camera_, speed);
  }
  dc1394error_t set_mode(dc1394video_mode_t mode) override {
    return dc1394_video_set_mode(camera_, mode);
  }
  dc1394error_t set_framerate(dc1394framerate_t rate) override {
    return dc1394_video_set_framerate(camera_, rate);
  }
  dc1394error_t set_format7_roi(dc1394video_mode_t mode, dc1394color_coding_t coding,
                                std::int32_t packet_size, std::int32_t left, std::int32_t top,
                                std::int32_t width, std::int32_t height) override {
    return dc1394_format7_set_roi(camera_, mode, coding, packet_size, left, top, width, height);
  }
  dc1394error_t capture_setup(std::uint32_t buffers, std::uint32_t flags) override {
    return dc1394_capture_setup(camera_, buffers, flags);
  }
  dc1394error_t capture_stop() override { return dc1394_capture_stop(camera_); }
  dc1394error_t set_transmission(dc1394switch_t on) override {
    return dc1394_video_set_transmission(camera_, on);
  }

  int wait_readable(int timeout_ms) override {
    pollfd p{dc1394_capture_get_fileno(camera_), POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 1 : -errno;
    return r;
  }
  dc1394error_t dequeue(dc1394capture_policy_t policy, dc1394video_frame_t*& frame) override {
    frame = nullptr;
    return dc1394_capture_dequeue(camera_, policy, &frame);
  }
  dc1394error_t enqueue(dc1394video_frame_t* frame) override {
    return dc1394_capture_enqueue(camera_, frame);
  }
  bool is_frame_corrupt(dc1394video_frame_t* frame) override {
    return dc1394_capture_is_frame_corrupt(camera_, frame) == DC1394_TRUE;
  }
  std::uint64_t timestamp_clock_us() override {
    timespec ts{};
    ::clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u +
           static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
  }

 private:
  dc1394_t* context_;
  dc1394camera_t* camera_ = nullptr;
};

}  // namespace

std::unique_ptr<IidcDevice> open_dc1394_device(std::string& error) {
  dc1394_t* context = dc1394_new();
  if (context == nullptr) {
    error =
        "iidc: dc1394_new failed: libdc1394 found no usable backend (FireWire: is the "
        "firewire-ohci module loaded and /dev/fw* readable by this user?)";
    return nullptr;
  }
  return std::make_unique<Dc1394Device>(context);
}

}  // namespace vigil::hal
