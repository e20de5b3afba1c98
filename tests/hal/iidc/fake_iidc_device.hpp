#pragma once
// A fake IidcDevice for the unit tests: a bus of cameras with configurable modes, frame rates
// and Format_7 properties, and a capture ring that behaves like libdc1394's juju backend —
// buffers are filled in the order they were queued, handed out by dequeue in ring order
// (id = previous + 1 mod ring), a frame that finds no queued buffer is lost without a trace,
// frames_behind is optional (juju always reports 0). A buffer handed out with content from a
// different fill (what juju does when buffers are queued out of ring order) is counted in
// `mismatched`. Every call can be made to fail; lifecycle calls are logged, per-frame calls
// only with log_frames. Per-frame calls allocate nothing. The state lives in FakeBus, shared
// with the test so that it outlives the device (destructor order).
#include <array>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hal/api/clock.hpp"
#include "hal/iidc/iidc_device.hpp"

namespace vigil::hal::test {

class ManualClock final : public Clock {
 public:
  std::uint64_t now_ns() const override { return t; }
  void sleep_until(std::uint64_t t_ns) override {
    if (t_ns > t) t = t_ns;
  }
  std::uint64_t t = 5'000'000'000;  // 5 s: capture_ns arithmetic far from 0
};

enum class Call : std::uint8_t {
  kEnumerate,
  kOpenCamera,
  kSupportedModes,
  kSupportedFramerates,
  kFormat7ModeInfo,
  kSetOperationMode,
  kSetIsoSpeed,
  kSetMode,
  kSetFramerate,
  kSetFormat7Roi,
  kCaptureSetup,
  kCaptureStop,
  kSetTransmission,
  kDequeue,
  kEnqueue,
  kCount
};

// A fixed-capacity FIFO of buffer ids (no allocation after reset()).
class IdFifo {
 public:
  void reset(std::size_t capacity) {
    ids_.assign(capacity, 0);
    head_ = count_ = 0;
  }
  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  void push(std::uint32_t id) {
    ids_[(head_ + count_) % ids_.size()] = id;
    ++count_;
  }
  std::uint32_t pop() {
    const std::uint32_t id = ids_[head_];
    head_ = (head_ + 1) % ids_.size();
    --count_;
    return id;
  }
  bool contains(std::uint32_t id) const {
    for (std::size_t k = 0; k < count_; ++k) {
      if (ids_[(head_ + k) % ids_.size()] == id) return true;
    }
    return false;
  }

 private:
  std::vector<std::uint32_t> ids_;
  std::size_t head_ = 0, count_ = 0;
};

struct FakeBus {
  ManualClock clock;
  std::uint64_t wall_offset_us = 1'700'000'000'000'000;  // wall clock = offset + clock / 1000

  // --- the bus and the camera ---
  std::vector<IidcCameraId> cameras;
  dc1394video_modes_t modes{};
  std::map<int, std::array<int, 2>> fixed_sizes;  // mode -> width, height (for capture)
  std::map<int, dc1394framerates_t> rates;
  std::map<int, dc1394format7mode_t> format7;
  std::array<dc1394error_t, static_cast<std::size_t>(Call::kCount)> fail{};  // 0: succeed
  int wait_errno = 0;  // nonzero: wait_readable fails with it
  bool report_frames_behind = false;

  // --- what was done ---
  std::vector<std::string> log;
  bool log_frames = false;
  bool camera_open = false, capturing = false, transmitting = false;
  dc1394video_mode_t mode = DC1394_VIDEO_MODE_640x480_MONO8;
  dc1394color_coding_t coding = DC1394_COLOR_CODING_MONO8;
  dc1394framerate_t framerate = DC1394_FRAMERATE_30;
  std::array<std::int32_t, 5> roi{};  // packet, left, top, width, height
  std::uint32_t capture_flags = 0;
  std::vector<int> waits_ms;  // reserved; the timeouts wait_readable was given

  // --- the capture ring ---
  std::uint32_t ring = 0;
  std::vector<dc1394video_frame_t> frames;
  std::vector<std::vector<std::uint8_t>> images;
  std::vector<std::uint32_t> fill_of;  // per buffer: the number of the frame it holds
  std::vector<bool> corrupt;
  IdFifo queued, filled;
  int current = -1;
  std::uint32_t produced = 0, lost = 0, mismatched = 0;
  int arrivals_on_wait = 0;                     // frames that arrive while waiting
  std::uint64_t arrival_delay_ns = 10'000'000;  // ... this long into the wait

  void add_camera(std::uint64_t guid, const char* vendor, const char* model, int unit = 0) {
    cameras.push_back({guid, unit, vendor, model});
  }
  void add_fixed(dc1394video_mode_t m, int w, int h,
                 std::initializer_list<dc1394framerate_t> rs = {DC1394_FRAMERATE_15,
                                                                DC1394_FRAMERATE_30}) {
    modes.modes[modes.num++] = m;
    fixed_sizes[m] = {w, h};
    dc1394framerates_t r{};
    for (auto x : rs)
      r.framerates[r.num++] = x;
    rates[m] = r;
  }
  dc1394format7mode_t& add_format7(int index, std::uint32_t max_w, std::uint32_t max_h,
                                   std::initializer_list<dc1394color_coding_t> codings,
                                   dc1394color_filter_t filter = DC1394_COLOR_FILTER_RGGB) {
    const auto m = static_cast<dc1394video_mode_t>(DC1394_VIDEO_MODE_FORMAT7_0 + index);
    modes.modes[modes.num++] = m;
    dc1394format7mode_t& f = format7[m];
    f = {};
    f.present = DC1394_TRUE;
    f.max_size_x = max_w;
    f.max_size_y = max_h;
    f.unit_size_x = 4;
    f.unit_size_y = 2;
    f.unit_packet_size = 4;
    f.max_packet_size = 4096;
    f.color_filter = filter;
    for (auto c : codings)
      f.color_codings.codings[f.color_codings.num++] = c;
    return f;
  }
  // A typical colour camera: 640x480 fixed modes incl. MONO8, and Format_7 mode 0 with RAW8.
  void typical_camera(std::uint64_t guid = 0x00b09d0100a01b2cull) {
    add_camera(guid, "AVT", "Guppy F-036C");
    add_fixed(DC1394_VIDEO_MODE_640x480_YUV422, 640, 480);
    add_fixed(DC1394_VIDEO_MODE_640x480_MONO8, 640, 480,
              {DC1394_FRAMERATE_7_5, DC1394_FRAMERATE_15, DC1394_FRAMERATE_30});
    add_format7(0, 752, 480, {DC1394_COLOR_CODING_MONO8, DC1394_COLOR_CODING_RAW8},
                DC1394_COLOR_FILTER_GBRG);
  }

  std::uint64_t wall_us() const { return wall_offset_us + clock.now_ns() / 1000; }

  // The camera finishes a frame: into the oldest queued buffer, or lost when none is queued.
  // timestamp_us 0: now on the wall clock.
  bool produce(std::uint64_t timestamp_us = 0, bool is_corrupt = false) {
    const std::uint32_t number = produced++;
    if (!capturing || !transmitting || queued.empty()) {
      ++lost;
      return false;
    }
    const std::uint32_t id = queued.pop();
    std::vector<std::uint8_t>& img = images[id];
    std::memset(img.data(), static_cast<int>(number & 0xff), img.size());
    std::memcpy(img.data(), &number, sizeof number);
    fill_of[id] = number;
    corrupt[id] = is_corrupt;
    frames[id].timestamp = timestamp_us != 0 ? timestamp_us : wall_us();
    filled.push(id);
    return true;
  }
  // The frame number whose pixels a delivered buffer holds.
  static std::uint32_t number_in(const std::uint8_t* image) {
    std::uint32_t n = 0;
    std::memcpy(&n, image, sizeof n);
    return n;
  }
  dc1394error_t failure(Call c) const { return fail[static_cast<std::size_t>(c)]; }
};

class FakeIidcDevice final : public IidcDevice {
 public:
  explicit FakeIidcDevice(std::shared_ptr<FakeBus> bus) : bus_(std::move(bus)) {
    bus_->log.reserve(4096);
    bus_->waits_ms.reserve(4096);
  }
  ~FakeIidcDevice() override { bus_->log.emplace_back("dc1394_free"); }

  dc1394error_t enumerate(std::vector<IidcCameraId>& out) override {
    bus_->log.emplace_back("enumerate");
    if (auto e = bus_->failure(Call::kEnumerate)) return e;
    out = bus_->cameras;
    return DC1394_SUCCESS;
  }
  dc1394error_t open_camera(std::uint64_t guid, int unit) override {
    bus_->log.push_back("open " + std::to_string(guid) + " " + std::to_string(unit));
    if (auto e = bus_->failure(Call::kOpenCamera)) return e;
    bus_->camera_open = true;
    return DC1394_SUCCESS;
  }
  void close_camera() override {
    bus_->log.emplace_back("close_camera");
    bus_->camera_open = false;
  }
  dc1394error_t supported_modes(dc1394video_modes_t& out) override {
    if (auto e = bus_->failure(Call::kSupportedModes)) return e;
    out = bus_->modes;
    return DC1394_SUCCESS;
  }
  dc1394error_t supported_framerates(dc1394video_mode_t mode, dc1394framerates_t& out) override {
    if (auto e = bus_->failure(Call::kSupportedFramerates)) return e;
    out = bus_->rates.count(mode) ? bus_->rates[mode] : dc1394framerates_t{};
    return DC1394_SUCCESS;
  }
  dc1394error_t format7_mode_info(dc1394video_mode_t mode, dc1394format7mode_t& out) override {
    if (auto e = bus_->failure(Call::kFormat7ModeInfo)) return e;
    if (!bus_->format7.count(mode)) return DC1394_INVALID_VIDEO_MODE;
    out = bus_->format7[mode];
    return DC1394_SUCCESS;
  }
  dc1394error_t set_operation_mode(dc1394operation_mode_t mode) override {
    bus_->log.push_back("operation_mode " + std::to_string(mode));
    return bus_->failure(Call::kSetOperationMode);
  }
  dc1394error_t set_iso_speed(dc1394speed_t speed) override {
    bus_->log.push_back("iso_speed " + std::to_string(speed));
    return bus_->failure(Call::kSetIsoSpeed);
  }
  dc1394error_t set_mode(dc1394video_mode_t mode) override {
    bus_->log.push_back("set_mode " + std::to_string(mode));
    if (auto e = bus_->failure(Call::kSetMode)) return e;
    bus_->mode = mode;
    return DC1394_SUCCESS;
  }
  dc1394error_t set_framerate(dc1394framerate_t rate) override {
    bus_->log.push_back("framerate " + std::to_string(rate));
    if (auto e = bus_->failure(Call::kSetFramerate)) return e;
    bus_->framerate = rate;
    return DC1394_SUCCESS;
  }
  dc1394error_t set_format7_roi(dc1394video_mode_t mode, dc1394color_coding_t coding,
                                std::int32_t packet, std::int32_t left, std::int32_t top,
                                std::int32_t width, std::int32_t height) override {
    bus_->log.push_back("roi " + std::to_string(mode));
    if (auto e = bus_->failure(Call::kSetFormat7Roi)) return e;
    bus_->coding = coding;
    bus_->roi = {packet, left, top, width, height};
    return DC1394_SUCCESS;
  }
  dc1394error_t capture_setup(std::uint32_t buffers, std::uint32_t flags) override {
    bus_->log.push_back("capture_setup " + std::to_string(buffers));
    if (auto e = bus_->failure(Call::kCaptureSetup)) return e;
    FakeBus& b = *bus_;
    int w = b.roi[3], h = b.roi[4];
    if (b.fixed_sizes.count(b.mode)) {
      w = b.fixed_sizes[b.mode][0];
      h = b.fixed_sizes[b.mode][1];
      b.coding = DC1394_COLOR_CODING_MONO8;
      if (b.mode == DC1394_VIDEO_MODE_640x480_YUV422) b.coding = DC1394_COLOR_CODING_YUV422;
    }
    b.capture_flags = flags;
    b.ring = buffers;
    b.frames.assign(buffers, dc1394video_frame_t{});
    b.images.assign(buffers, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h));
    b.fill_of.assign(buffers, 0);
    b.corrupt.assign(buffers, false);
    b.queued.reset(buffers);
    b.filled.reset(buffers);
    b.current = -1;
    for (std::uint32_t i = 0; i < buffers; ++i) {
      dc1394video_frame_t& f = b.frames[i];
      f.image = b.images[i].data();
      f.size[0] = static_cast<std::uint32_t>(w);
      f.size[1] = static_cast<std::uint32_t>(h);
      f.color_coding = b.coding;
      f.data_depth = 8;
      f.stride = static_cast<std::uint32_t>(w);
      f.video_mode = b.mode;
      f.image_bytes = static_cast<std::uint32_t>(w * h);
      f.total_bytes = f.image_bytes;
      f.id = i;
      b.queued.push(i);
    }
    b.capturing = true;
    return DC1394_SUCCESS;
  }
  dc1394error_t capture_stop() override {
    bus_->log.emplace_back("capture_stop");
    bus_->capturing = false;
    return bus_->failure(Call::kCaptureStop);
  }
  dc1394error_t set_transmission(dc1394switch_t on) override {
    bus_->log.emplace_back(on == DC1394_ON ? "transmission on" : "transmission off");
    if (on == DC1394_ON) {
      if (auto e = bus_->failure(Call::kSetTransmission)) return e;
    }
    bus_->transmitting = on == DC1394_ON;
    return DC1394_SUCCESS;
  }

  int wait_readable(int timeout_ms) override {
    FakeBus& b = *bus_;
    if (b.waits_ms.size() < b.waits_ms.capacity()) b.waits_ms.push_back(timeout_ms);
    if (b.wait_errno != 0) return -b.wait_errno;
    if (!b.filled.empty()) return 1;
    const std::uint64_t timeout_ns = static_cast<std::uint64_t>(timeout_ms) * 1'000'000;
    if (b.arrivals_on_wait > 0 && b.arrival_delay_ns <= timeout_ns) {
      --b.arrivals_on_wait;
      b.clock.t += b.arrival_delay_ns;
      b.produce();
      return 1;
    }
    b.clock.t += timeout_ns;
    return 0;
  }
  dc1394error_t dequeue(dc1394capture_policy_t policy, dc1394video_frame_t*& frame) override {
    FakeBus& b = *bus_;
    frame = nullptr;
    if (auto e = b.failure(Call::kDequeue)) return e;
    if (policy != DC1394_CAPTURE_POLICY_POLL) return DC1394_INVALID_CAPTURE_POLICY;
    if (b.filled.empty()) return DC1394_SUCCESS;
    b.current = (b.current + 1) % static_cast<int>(b.ring);
    const std::uint32_t actual = b.filled.pop();
    if (actual != static_cast<std::uint32_t>(b.current)) ++b.mismatched;
    frame = &b.frames[static_cast<std::size_t>(b.current)];
    frame->frames_behind = b.report_frames_behind ? static_cast<std::uint32_t>(b.filled.size()) : 0;
    return DC1394_SUCCESS;
  }
  dc1394error_t enqueue(dc1394video_frame_t* frame) override {
    FakeBus& b = *bus_;
    if (b.log_frames) b.log.push_back("enqueue " + std::to_string(frame->id));
    if (auto e = b.failure(Call::kEnqueue)) return e;
    if (frame < b.frames.data() || frame >= b.frames.data() + b.frames.size() ||
        b.queued.contains(frame->id)) {
      return DC1394_INVALID_ARGUMENT_VALUE;
    }
    b.queued.push(frame->id);
    return DC1394_SUCCESS;
  }
  bool is_frame_corrupt(dc1394video_frame_t* frame) override { return bus_->corrupt[frame->id]; }
  std::uint64_t timestamp_clock_us() override { return bus_->wall_us(); }

 private:
  std::shared_ptr<FakeBus> bus_;
};

}  // namespace vigil::hal::test
