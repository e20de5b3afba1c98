// IidcFrameSource (see iidc_frame_source.hpp for the behaviour and its reasons).
#include "hal/iidc/iidc_frame_source.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>

namespace vigil::hal {
namespace {

std::string dc_error(const std::string& call, dc1394error_t err) {
  return "iidc: " + call + ": " + dc1394_error_get_string(err);
}

dc1394speed_t iso_speed(int mbits) {
  switch (mbits) {
    case 100:
      return DC1394_ISO_SPEED_100;
    case 200:
      return DC1394_ISO_SPEED_200;
    case 800:
      return DC1394_ISO_SPEED_800;
    default:
      return DC1394_ISO_SPEED_400;
  }
}

}  // namespace

std::string describe(const IidcCameraId& camera) {
  std::string s = format_guid(camera.guid);
  if (camera.unit != 0) s += " unit " + std::to_string(camera.unit);
  std::string name = camera.vendor;
  if (!camera.model.empty()) name += (name.empty() ? "" : " ") + camera.model;
  if (!name.empty()) s += " (" + name + ")";
  return s;
}

std::unique_ptr<IidcFrameSource> IidcFrameSource::open(std::unique_ptr<IidcDevice> device,
                                                       const IidcConfig& config,
                                                       const IidcOptions& options,
                                                       const Clock& clock, std::string& error) {
  if (!device) {
    error = "iidc: no device";
    return nullptr;
  }
  if (options.width <= 0 || options.height <= 0 || options.width % 2 != 0 ||
      options.height % 2 != 0) {
    error = "iidc: image size " + std::to_string(options.width) + "x" +
            std::to_string(options.height) + " is not a positive, even Bayer mosaic size";
    return nullptr;
  }
  if (options.ring_size < 2 || options.ring_size > 64) {
    error = "iidc: ring_size " + std::to_string(options.ring_size) + " out of range 2..64";
    return nullptr;
  }
  if (!(config.fps > 0.0) || config.fps > 240.0) {
    error = config.where_fps + ": " + config::format_number(config.fps) + " out of range (0, 240]";
    return nullptr;
  }
  std::unique_ptr<IidcFrameSource> source(new IidcFrameSource(std::move(device), options, clock));
  if (!source->start(config, error)) return nullptr;  // the destructor undoes what was set up
  return source;
}

IidcFrameSource::IidcFrameSource(std::unique_ptr<IidcDevice> device, const IidcOptions& options,
                                 const Clock& clock)
    : device_(std::move(device)), clock_(clock), options_(options) {
  const auto ring = static_cast<std::size_t>(options.ring_size);
  slots_.resize(ring);
  frames_.resize(ring);
  order_.resize(ring);
  for (std::size_t i = 0; i < ring; ++i) {
    Frame& f = frames_[i];
    f.kind = FrameKind::kBayer;
    f.width = options.width;
    f.height = options.height;
    f.slot = static_cast<int>(i);
  }
}

bool IidcFrameSource::start(const IidcConfig& config, std::string& error) {
  std::vector<IidcCameraId> cameras;
  if (const dc1394error_t err = device_->enumerate(cameras); err != DC1394_SUCCESS) {
    error = dc_error("dc1394_camera_enumerate", err);
    return false;
  }
  if (cameras.empty()) {
    error =
        "iidc: no IIDC camera on the bus (FireWire: is the firewire-ohci module loaded, the "
        "camera powered and /dev/fw* readable by this user?)";
    return false;
  }
  std::string present;
  for (const IidcCameraId& c : cameras)
    present += (present.empty() ? "" : ", ") + describe(c);
  const IidcCameraId* chosen = nullptr;
  if (config.guid) {
    for (const IidcCameraId& c : cameras) {
      if (c.guid == *config.guid && chosen == nullptr) chosen = &c;
    }
    if (chosen == nullptr) {
      error = config.where_guid + ": no camera with GUID " + format_guid(*config.guid) +
              " on the bus; present: " + present;
      return false;
    }
  } else if (cameras.size() > 1) {
    error = config.where_guid + ": missing, and " + std::to_string(cameras.size()) +
            " cameras are present: " + present + "; set it to one of them";
    return false;
  } else {
    chosen = &cameras.front();
  }
  camera_ = *chosen;
  const std::string name = describe(camera_);
  if (const dc1394error_t err = device_->open_camera(camera_.guid, camera_.unit);
      err != DC1394_SUCCESS) {
    error = dc_error("dc1394_camera_new_unit", err) + " (camera " + name + ")";
    return false;
  }
  camera_open_ = true;

  const auto on = [&](const std::string& call, dc1394error_t err) {
    if (err == DC1394_SUCCESS) return true;
    error = dc_error(call, err) + " (camera " + name + ")";
    return false;
  };
  if (config.iso_speed == 800 && !on("dc1394_video_set_operation_mode(1394b)",
                                     device_->set_operation_mode(DC1394_OPERATION_MODE_1394B))) {
    return false;
  }
  if (!on("dc1394_video_set_iso_speed(" + std::to_string(config.iso_speed) + ")",
          device_->set_iso_speed(iso_speed(config.iso_speed)))) {
    return false;
  }
  auto choice = choose_mode(*device_, config, options_.width, options_.height, name, error);
  if (!choice) return false;
  mode_ = *choice;
  if (!on("dc1394_video_set_mode(" + mode_.name + ")", device_->set_mode(mode_.mode))) {
    return false;
  }
  if (mode_.format7) {
    if (!on("dc1394_format7_set_roi(" + mode_.name + ", packet " +
                std::to_string(mode_.packet_size) + ")",
            device_->set_format7_roi(mode_.mode, mode_.coding,
                                     static_cast<std::int32_t>(mode_.packet_size), 0, 0,
                                     options_.width, options_.height))) {
      return false;
    }
  } else if (!on("dc1394_video_set_framerate(" + config::format_number(config.fps) + ")",
                 device_->set_framerate(mode_.framerate))) {
    return false;
  }
  if (!on("dc1394_capture_setup(" + std::to_string(options_.ring_size) + " buffers)",
          device_->capture_setup(static_cast<std::uint32_t>(options_.ring_size),
                                 DC1394_CAPTURE_FLAGS_DEFAULT))) {
    return false;
  }
  capturing_ = true;
  if (!on("dc1394_video_set_transmission(on)", device_->set_transmission(DC1394_ON))) {
    return false;
  }
  transmitting_ = true;

  for (Frame& f : frames_)
    f.pattern = mode_.pattern;
  info_.kind = FrameKind::kBayer;
  info_.width = options_.width;
  info_.height = options_.height;
  info_.fps = config.fps;
  info_.ring_size = options_.ring_size;
  info_.backend = "iidc";
  interval_us_ = static_cast<std::uint64_t>(std::llround(1e6 / config.fps));
  return true;
}

IidcFrameSource::~IidcFrameSource() {
  if (transmitting_) device_->set_transmission(DC1394_OFF);
  if (capturing_) {
    // Buffers still out (lent, or returned but waiting in ring order) go back first, oldest
    // first, so that the ring is whole when capture stops.
    for (std::size_t k = 0; k < order_count_; ++k) {
      Slot& s = slots_[static_cast<std::size_t>(order_[(order_head_ + k) % order_.size()])];
      if (s.state == SlotState::kLent || s.state == SlotState::kReturned) device_->enqueue(s.dc);
    }
    device_->capture_stop();
  }
  if (camera_open_) device_->close_camera();
  device_.reset();  // dc1394_free, last
}

void IidcFrameSource::set_error(const char* format, ...) {
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(error_, sizeof error_, format, args);
  va_end(args);
  error_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof error_ - 1);
}

int IidcFrameSource::device_buffers() const {
  int n = 0;
  for (const Slot& s : slots_)
    n += s.state == SlotState::kDevice ? 1 : 0;
  return n;
}

void IidcFrameSource::flush_returned() {
  while (order_count_ > 0) {
    const int id = order_[order_head_];
    Slot& s = slots_[static_cast<std::size_t>(id)];
    if (s.state != SlotState::kReturned) break;
    if (const dc1394error_t err = device_->enqueue(s.dc); err != DC1394_SUCCESS) {
      s.state = SlotState::kLost;
      enqueue_failed_ = true;
      set_error("iidc: dc1394_capture_enqueue (ring position %d): %s; %d of %d buffers left", id,
                dc1394_error_get_string(err), options_.ring_size - 1, options_.ring_size);
    } else {
      s.state = SlotState::kDevice;
    }
    order_head_ = (order_head_ + 1) % order_.size();
    --order_count_;
  }
}

void IidcFrameSource::give_back(int slot) {
  slots_[static_cast<std::size_t>(slot)].state = SlotState::kReturned;
  flush_returned();
}

IidcFrameSource::Take IidcFrameSource::take(dc1394video_frame_t* dc, int& slot) {
  if (dc->id >= static_cast<std::uint32_t>(options_.ring_size)) {
    device_->enqueue(dc);
    set_error("iidc: dc1394_capture_dequeue: frame from ring position %u, outside the ring of %d",
              dc->id, options_.ring_size);
    return Take::kError;
  }
  slot = static_cast<int>(dc->id);
  Slot& s = slots_[dc->id];
  if (s.state != SlotState::kDevice) {
    set_error("iidc: dc1394_capture_dequeue: ring position %u handed out while not queued", dc->id);
    return Take::kError;
  }
  s.dc = dc;
  s.state = SlotState::kLent;
  order_[(order_head_ + order_count_) % order_.size()] = slot;
  ++order_count_;

  // Lost frames show as a timestamp gap (see the header).
  std::uint64_t lost = 0;
  const std::uint64_t ts = dc->timestamp;
  if (ts != 0 && last_timestamp_us_ != 0 && ts > last_timestamp_us_) {
    const std::uint64_t gap = ts - last_timestamp_us_;
    if (2 * gap > 3 * interval_us_) lost = (gap + interval_us_ / 2) / interval_us_ - 1;
  }
  if (ts != 0) last_timestamp_us_ = ts;
  next_sequence_ += lost;
  stats_.dropped += lost;
  s.sequence = next_sequence_++;

  const auto w = static_cast<std::uint32_t>(options_.width);
  const auto h = static_cast<std::uint32_t>(options_.height);
  if (dc->image == nullptr || dc->size[0] != w || dc->size[1] != h ||
      (dc->stride != 0 && dc->stride != w) || dc->image_bytes < w * h ||
      dc->color_coding != mode_.coding) {
    set_error(
        "iidc: dc1394_capture_dequeue: frame %llu is %ux%u (stride %u, %u bytes, coding %d), "
        "expected %ux%u 8-bit (coding %d) for %s",
        static_cast<unsigned long long>(s.sequence), dc->size[0], dc->size[1], dc->stride,
        dc->image_bytes, static_cast<int>(dc->color_coding), w, h, static_cast<int>(mode_.coding),
        mode_.name.c_str());
    ++stats_.dropped;  // produced, not delivered: the sequence gap marks the next frame
    give_back(slot);
    return Take::kError;
  }
  frames_[dc->id].bayer = std::span<std::uint8_t>(dc->image, static_cast<std::size_t>(w) * h);
  return Take::kOk;
}

CaptureResult IidcFrameSource::dequeue(std::uint64_t timeout_ns) {
  if (enqueue_failed_) {  // last_error() says which buffer
    enqueue_failed_ = false;
    return {CaptureStatus::kError, nullptr};
  }
  if (device_buffers() == 0) {
    int lent = 0, returned = 0, lost = 0;
    for (const Slot& s : slots_) {
      lent += s.state == SlotState::kLent ? 1 : 0;
      returned += s.state == SlotState::kReturned ? 1 : 0;
      lost += s.state == SlotState::kLost ? 1 : 0;
    }
    if (lent == 0 && returned == 0) {
      set_error("iidc: no ring buffer left: %d of %d lost to failed dc1394_capture_enqueue", lost,
                options_.ring_size);
      return {CaptureStatus::kError, nullptr};
    }
    const Slot& oldest = slots_[static_cast<std::size_t>(order_[order_head_])];
    set_error(
        "iidc: no ring buffer with the device (%d lent, %d returned, %d lost of %d): enqueue the "
        "oldest lent frame (sequence %llu) first; buffers go back in ring order",
        lent, returned, lost, options_.ring_size, static_cast<unsigned long long>(oldest.sequence));
    return {CaptureStatus::kNoBuffer, nullptr};
  }
  const std::uint64_t start = clock_.now_ns();
  const std::uint64_t deadline = timeout_ns > std::numeric_limits<std::uint64_t>::max() - start
                                     ? std::numeric_limits<std::uint64_t>::max()
                                     : start + timeout_ns;
  dc1394video_frame_t* dc = nullptr;
  for (;;) {
    if (const dc1394error_t err = device_->dequeue(DC1394_CAPTURE_POLICY_POLL, dc);
        err != DC1394_SUCCESS) {
      set_error("iidc: dc1394_capture_dequeue: %s", dc1394_error_get_string(err));
      return {CaptureStatus::kError, nullptr};
    }
    if (dc != nullptr) break;
    const std::uint64_t now = clock_.now_ns();
    if (now >= deadline) return {CaptureStatus::kTimeout, nullptr};
    const std::uint64_t ms = (deadline - now + 999999) / 1000000;
    const int r =
        device_->wait_readable(ms > static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                                   ? std::numeric_limits<int>::max()
                                   : static_cast<int>(ms));
    if (r < 0) {
      char buf[96];
      set_error("iidc: poll on dc1394_capture_get_fileno: %s", ::strerror_r(-r, buf, sizeof buf));
      return {CaptureStatus::kError, nullptr};
    }
    if (r == 0) return {CaptureStatus::kTimeout, nullptr};
  }
  int slot = -1;
  if (take(dc, slot) != Take::kOk) return {CaptureStatus::kError, nullptr};
  std::uint64_t skipped = 0;
  while (options_.skip_to_latest && device_buffers() > 0) {
    dc1394video_frame_t* newer = nullptr;
    if (const dc1394error_t err = device_->dequeue(DC1394_CAPTURE_POLICY_POLL, newer);
        err != DC1394_SUCCESS) {
      give_back(slot);
      set_error("iidc: dc1394_capture_dequeue: %s", dc1394_error_get_string(err));
      return {CaptureStatus::kError, nullptr};
    }
    if (newer == nullptr) break;
    int newer_slot = -1;
    if (take(newer, newer_slot) != Take::kOk) {
      give_back(slot);
      return {CaptureStatus::kError, nullptr};
    }
    give_back(slot);  // older than what the pipeline can use now
    ++skipped;
    slot = newer_slot;
  }
  stats_.dropped += skipped;

  const Slot& s = slots_[static_cast<std::size_t>(slot)];
  Frame& f = frames_[static_cast<std::size_t>(slot)];
  f.sequence = s.sequence;
  f.flags = 0;
  if (delivered_any_ ? f.sequence != last_delivered_ + 1 : f.sequence != 0) {
    f.flags |= frame_flag::kAfterDrop;
  }
  const std::uint64_t interval_ns = interval_us_ * 1000;
  std::uint64_t age_ns = static_cast<std::uint64_t>(options_.ring_size + 1) * interval_ns;
  if (s.dc->timestamp != 0) {
    const std::uint64_t wall_us = device_->timestamp_clock_us();
    age_ns = (wall_us > s.dc->timestamp ? wall_us - s.dc->timestamp : 0) * 1000 + interval_ns;
  }
  const std::uint64_t now = clock_.now_ns();
  f.capture_ns = now > age_ns ? now - age_ns : 0;
  if (device_->is_frame_corrupt(s.dc)) {
    f.flags |= frame_flag::kCorrupt;
    ++stats_.corrupt;
    set_error("iidc: dc1394_capture_is_frame_corrupt: frame %llu (ring position %d) is corrupt",
              static_cast<unsigned long long>(f.sequence), slot);
  }
  ++stats_.captured;
  last_delivered_ = f.sequence;
  delivered_any_ = true;
  return {CaptureStatus::kOk, &f};
}

void IidcFrameSource::enqueue(Frame& frame) {
  const Frame* base = frames_.data();
  const std::less<const Frame*> before;
  if (before(&frame, base) || !before(&frame, base + frames_.size())) {
    ++usage_errors_;
    set_error("iidc: enqueue: frame (sequence %llu) is not from this source",
              static_cast<unsigned long long>(frame.sequence));
    return;
  }
  const auto slot = static_cast<std::size_t>(&frame - base);
  if (slots_[slot].state != SlotState::kLent) {
    ++usage_errors_;
    set_error("iidc: enqueue: frame in ring position %zu is not lent out (enqueued twice?)", slot);
    return;
  }
  give_back(static_cast<int>(slot));
}

}  // namespace vigil::hal
