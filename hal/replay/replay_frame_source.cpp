#include "hal/replay/replay_frame_source.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "hal/posix/frame_pacing.hpp"

namespace vigil::replay {
namespace {

using cam::FrameFileKind;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The camera file's pattern (the wire's) is handed on as the HAL's: the same values.
static_assert(
    static_cast<int>(hal::BayerPattern::kRggb) == static_cast<int>(wire::BayerPattern::kRggb) &&
    static_cast<int>(hal::BayerPattern::kGrbg) == static_cast<int>(wire::BayerPattern::kGrbg) &&
    static_cast<int>(hal::BayerPattern::kGbrg) == static_cast<int>(wire::BayerPattern::kGbrg) &&
    static_cast<int>(hal::BayerPattern::kBggr) == static_cast<int>(wire::BayerPattern::kBggr));

hal::FrameKind kind_of(const cam::CameraFile& c) {
  return c.model.type == cam::SensorType::kPmd ? hal::FrameKind::kDepth : hal::FrameKind::kBayer;
}

bool amplitude_of(const cam::CameraFile& c) {
  return c.model.type == cam::SensorType::kPmd && c.has_kind(FrameFileKind::kAmplitude);
}

}  // namespace

ReplayFrameSource::ReplayFrameSource(const std::string& camera_yaml, hal::Clock& clock,
                                     const ReplayOptions& options)
    : ReplayFrameSource(cam::load_camera_file(camera_yaml), clock, options) {}

ReplayFrameSource::ReplayFrameSource(cam::CameraFile camera, hal::Clock& clock,
                                     const ReplayOptions& options)
    : camera_(std::move(camera)),
      clock_(clock),
      options_(options),
      depth_(camera_.model.type == cam::SensorType::kPmd),
      amplitude_(amplitude_of(camera_)),
      ring_(kind_of(camera_), camera_.model.intrinsics.width, camera_.model.intrinsics.height,
            options.ring_size, amplitude_of(camera_)) {
  if (camera_.frames.empty()) {
    throw config::Error(camera_.path, 0, "frames",
                        "lists no frames: nothing to replay (a live camera's file?)");
  }
  if (depth_) {
    range_from_npy_ = camera_.has_kind(FrameFileKind::kRangeM);
    if (!range_from_npy_ && !camera_.has_kind(FrameFileKind::kRangeMm)) {
      throw config::Error(camera_.path, 0, "files",
                          "a pmd recording needs range_m or range_mm files to be replayed");
    }
    valid_plane_ = camera_.has_kind(FrameFileKind::kValid);
  } else if (!camera_.has_kind(FrameFileKind::kBayer)) {
    throw config::Error(camera_.path, 0, "files",
                        "a colour recording needs bayer files to be replayed");
  }

  const std::size_t frames = camera_.frames.size();
  paths_.resize(frames * kPlanes);
  for (std::size_t j = 0; j < frames; ++j) {
    const cam::ReplayFrame& f = camera_.frames[j];
    auto set = [&](Plane p, FrameFileKind k) { paths_[j * kPlanes + p] = camera_.file_path(f, k); };
    if (depth_) {
      set(kRange, range_from_npy_ ? FrameFileKind::kRangeM : FrameFileKind::kRangeMm);
      if (valid_plane_) set(kValid, FrameFileKind::kValid);
      if (amplitude_) set(kAmplitude, FrameFileKind::kAmplitude);
    } else {
      set(kBayer, FrameFileKind::kBayer);
    }
  }
  const std::size_t pixels = static_cast<std::size_t>(camera_.model.intrinsics.width) *
                             static_cast<std::size_t>(camera_.model.intrinsics.height);
  // The largest file: a float32 plane (depth) or a byte plane (colour), its header, and one
  // byte more to tell a file that is too large from one that fits exactly.
  buffer_.assign(kMaxHeaderBytes + pixels * (depth_ ? 4u : 1u) + 1u, 0);

  info_.kind = kind_of(camera_);
  info_.width = camera_.model.intrinsics.width;
  info_.height = camera_.model.intrinsics.height;
  info_.fps = camera_.model.fps;
  info_.ring_size = options_.ring_size;
  info_.backend = "replay";
  start_ns_ = options_.start_ns.value_or(clock_.now_ns());
  background_ = static_cast<std::size_t>(camera_.background_frames);
  if (background_ < frames) {  // a loop repeats the cell in operation, not the empty cell
    const cam::ReplayFrame& first = camera_.frames[background_];
    const cam::ReplayFrame& last = camera_.frames.back();
    loop_period_s_ = last.t_s - first.t_s + 1.0 / camera_.model.fps;
    loop_sequence_ = last.index - first.index + 1;
  }
}

std::size_t ReplayFrameSource::frame_at(std::uint64_t position, std::uint64_t& loop) const {
  loop = 0;
  if (position < background_) return static_cast<std::size_t>(position);
  const std::uint64_t operating = camera_.frames.size() - background_;
  const std::uint64_t q = position - background_;
  loop = q / operating;
  return background_ + static_cast<std::size_t>(q % operating);
}

std::uint64_t ReplayFrameSource::capture_ns(std::uint64_t position) const {
  std::uint64_t loop = 0;
  const std::size_t j = frame_at(position, loop);
  const double t = camera_.frames[j].t_s + static_cast<double>(loop) * loop_period_s_;
  return start_ns_ + static_cast<std::uint64_t>(std::llround(t * 1e9));
}

bool ReplayFrameSource::load(std::size_t j, Plane p, std::span<const std::uint8_t>& samples) {
  const std::string& file = path(j, p);
  std::size_t size = 0;
  bool ok = read_file(file.c_str(), buffer_, size, problem_);
  if (ok) {
    const std::span<const std::uint8_t> bytes(buffer_.data(), size);
    const int w = info_.width;
    const int h = info_.height;
    switch (p) {
      case kRange:
        ok = range_from_npy_ ? parse_npy_f32(bytes, h, w, samples, problem_)
                             : parse_pgm(bytes, w, h, 65535, samples, problem_);
        break;
      case kAmplitude:
        ok = parse_npy_f32(bytes, h, w, samples, problem_);
        break;
      case kValid:
      case kBayer:
      case kPlanes:
        ok = parse_pgm(bytes, w, h, 255, samples, problem_);
        break;
    }
  }
  if (!ok) error_.set("%s: %s", file.c_str(), problem_.c_str());
  return ok;
}

bool ReplayFrameSource::read_depth(std::size_t j, hal::Frame& frame) {
  const std::size_t n = frame.range_m.size();
  std::span<const std::uint8_t> s;
  if (!load(j, kRange, s)) return false;
  if (range_from_npy_) {
    for (std::size_t i = 0; i < n; ++i)
      frame.range_m[i] = load_f32_le(s, i);
  } else {
    for (std::size_t i = 0; i < n; ++i)
      frame.range_m[i] = static_cast<float>(load_u16_be(s, i)) / 1000.0f;
  }
  if (valid_plane_) {
    if (!load(j, kValid, s)) return false;
    for (std::size_t i = 0; i < n; ++i) {
      if (s[i] != 0 && s[i] != 255) {
        error_.set("%s: value %u at pixel (%zu, %zu), expected 0 (invalid) or 255 (valid)",
                   path(j, kValid).c_str(), s[i], i % static_cast<std::size_t>(frame.width),
                   i / static_cast<std::size_t>(frame.width));
        return false;
      }
      frame.confidence[i] = s[i];
    }
  } else {
    std::fill(frame.confidence.begin(), frame.confidence.end(), std::uint8_t{255});
  }
  // A pixel is measured when the sensor said so and its range is a range.
  for (std::size_t i = 0; i < n; ++i) {
    const float r = frame.range_m[i];
    frame.confidence[i] = frame.confidence[i] == 255 && std::isfinite(r) && r > 0.0f ? 255 : 0;
  }
  if (amplitude_) {
    if (!load(j, kAmplitude, s)) return false;
    for (std::size_t i = 0; i < n; ++i)
      frame.amplitude[i] = load_f32_le(s, i);
  }
  return true;
}

bool ReplayFrameSource::read_colour(std::size_t j, hal::Frame& frame) {
  std::span<const std::uint8_t> s;
  if (!load(j, kBayer, s)) return false;
  std::copy(s.begin(), s.end(), frame.bayer.begin());
  frame.pattern = static_cast<hal::BayerPattern>(camera_.bayer_pattern);
  return true;
}

void ReplayFrameSource::mark_corrupt(hal::Frame& frame) {
  std::fill(frame.range_m.begin(), frame.range_m.end(), kNaN);
  std::fill(frame.amplitude.begin(), frame.amplitude.end(), kNaN);
  std::fill(frame.confidence.begin(), frame.confidence.end(), std::uint8_t{0});
  std::fill(frame.bayer.begin(), frame.bayer.end(), std::uint8_t{0});
  frame.flags |= hal::frame_flag::kCorrupt;
  ++stats_.corrupt;
}

hal::CaptureResult ReplayFrameSource::dequeue(std::uint64_t timeout_ns) {
  const std::size_t n = camera_.frames.size();
  const bool loops = options_.loop && background_ < n;
  const std::uint64_t end = loops ? std::numeric_limits<std::uint64_t>::max() : n;
  if (next_ >= end) return {hal::CaptureStatus::kEnd, nullptr};
  hal::Frame* frame = ring_.acquire();
  if (frame == nullptr) return {hal::CaptureStatus::kNoBuffer, nullptr};

  // The empty-cell frames are start-up (background learning): delivered at once, in order, none
  // skipped; pacing applies to the cell in operation.
  posix::PacedFrame paced{true, next_, 0};
  if (options_.pacing && next_ >= background_) {
    paced = posix::pace(clock_, next_, end, timeout_ns,
                        [this](std::uint64_t p) { return capture_ns(p); });
  }
  if (!paced.ready) {
    ring_.release(*frame);
    return {hal::CaptureStatus::kTimeout, nullptr};
  }
  const std::uint64_t pos = paced.index;
  std::uint64_t loop = 0;
  const std::size_t j = frame_at(pos, loop);
  const std::uint64_t seq = camera_.frames[j].index + loop * loop_sequence_;

  frame->flags = 0;
  frame->pattern = static_cast<hal::BayerPattern>(camera_.bayer_pattern);
  const bool ok = depth_ ? read_depth(j, *frame) : read_colour(j, *frame);
  if (!ok) mark_corrupt(*frame);
  const bool gap = last_sequence_ && seq != *last_sequence_ + 1;
  if (paced.skipped > 0 || gap) frame->flags |= hal::frame_flag::kAfterDrop;
  frame->sequence = seq;
  frame->capture_ns = capture_ns(pos);
  stats_.dropped += paced.skipped;
  ++stats_.captured;
  last_sequence_ = seq;
  next_ = pos + 1;
  return {hal::CaptureStatus::kOk, frame};
}

}  // namespace vigil::replay
