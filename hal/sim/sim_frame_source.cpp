#include "hal/sim/sim_frame_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "hal/posix/frame_pacing.hpp"
#include "hal/sim/rng.hpp"

namespace vigil::sim {
namespace {

std::size_t find_camera(const Scenario& s, std::string_view id) {
  for (std::size_t i = 0; i < s.cameras.size(); ++i) {
    if (s.cameras[i].id == id) return i;
  }
  std::string ids;
  for (const CameraSpec& c : s.cameras)
    ids += (ids.empty() ? "" : ", ") + c.id;
  throw std::invalid_argument("SimFrameSource: the scenario '" + s.source + "' has no camera '" +
                              std::string(id) + "' (its cameras: " + ids + ")");
}

// Frame k exists when k / fps < duration_s, evaluated as vigil-sim evaluates it.
std::uint64_t frames_within(double duration_s, double fps) {
  auto n = static_cast<std::uint64_t>(duration_s * fps);
  while (n > 0 && !(static_cast<double>(n - 1) / fps < duration_s))
    --n;
  while (static_cast<double>(n) / fps < duration_s)
    ++n;
  return n;
}

}  // namespace

SimFrameSource::SimFrameSource(World& world, std::string_view camera_id, hal::Clock& clock,
                               const SimSourceOptions& options)
    : world_(world),
      clock_(clock),
      options_(options),
      camera_index_(find_camera(world.scenario(), camera_id)),
      camera_(world.cameras()[camera_index_]),
      ring_(camera_.type == cam::SensorType::kPmd ? hal::FrameKind::kDepth : hal::FrameKind::kBayer,
            camera_.intrinsics.width, camera_.intrinsics.height, options.ring_size) {
  if (options_.background_frames < 0) {
    throw std::invalid_argument("SimFrameSource: background_frames must be >= 0, got " +
                                std::to_string(options_.background_frames));
  }
  if (camera_.type == cam::SensorType::kPmd) {
    depth_.emplace(camera_, world_.scene(), options_.pmd_noise);
  } else {
    colour_.emplace(camera_, world_.scene(), options_.colour_noise);
  }
  info_.kind = depth_ ? hal::FrameKind::kDepth : hal::FrameKind::kBayer;
  info_.width = camera_.intrinsics.width;
  info_.height = camera_.intrinsics.height;
  info_.fps = camera_.fps;
  info_.ring_size = options_.ring_size;
  info_.backend = "sim";
  const std::size_t n =
      static_cast<std::size_t>(info_.width) * static_cast<std::size_t>(info_.height);
  truth_.assign(n * static_cast<std::size_t>(options_.ring_size), kTruthNone);
  start_ns_ = options_.start_ns.value_or(clock_.now_ns());
  const std::uint64_t scenario_frames =
      options_.max_frames.value_or(frames_within(world_.scenario().duration_s, camera_.fps));
  total_frames_ = static_cast<std::uint64_t>(options_.background_frames) + scenario_frames;
}

std::uint64_t SimFrameSource::capture_ns(std::uint64_t sequence) const {
  const double t = static_cast<double>(sequence) / camera_.fps;
  return start_ns_ + static_cast<std::uint64_t>(std::llround(t * 1e9));
}

double SimFrameSource::scenario_time(std::uint64_t sequence) const {
  return (static_cast<double>(sequence) - options_.background_frames) / camera_.fps;
}

std::span<const std::uint16_t> SimFrameSource::truth(const hal::Frame& frame) const {
  const int s = ring_.lent_index(frame);
  if (s < 0) return {};
  const std::size_t n =
      static_cast<std::size_t>(info_.width) * static_cast<std::size_t>(info_.height);
  return std::span<const std::uint16_t>(truth_.data() + static_cast<std::size_t>(s) * n, n);
}

void SimFrameSource::set_error(const char* what, const char* detail) {
  const int r = std::snprintf(error_.data(), error_.size(), "sim camera '%s': %s: %s",
                              world_.scenario().cameras[camera_index_].id.c_str(), what, detail);
  error_length_ = r < 0 ? 0 : std::min(static_cast<std::size_t>(r), error_.size() - 1);
}

void SimFrameSource::render_into(hal::Frame& frame, int slot, const Scene& scene,
                                 std::uint64_t seed, double t_s) {
  const std::size_t n =
      static_cast<std::size_t>(info_.width) * static_cast<std::size_t>(info_.height);
  const std::span<std::uint16_t> truth(truth_.data() + static_cast<std::size_t>(slot) * n, n);
  if (depth_) {
    depth_->render(
        scene, seed,
        {info_.width, info_.height, frame.range_m, frame.amplitude, frame.confidence, truth});
    // The renderer's validity flag is 0/1; a sensor's confidence plane is 0 (invalid) / 255.
    for (std::uint8_t& c : frame.confidence)
      c = c != 0 ? 255 : 0;
  } else {
    colour_->render(scene, seed, t_s, {info_.width, info_.height, frame.bayer, truth});
  }
}

hal::CaptureResult SimFrameSource::dequeue(std::uint64_t timeout_ns) {
  if (next_ >= total_frames_) return {hal::CaptureStatus::kEnd, nullptr};
  hal::Frame* frame = ring_.acquire();
  if (frame == nullptr) return {hal::CaptureStatus::kNoBuffer, nullptr};

  posix::PacedFrame paced{true, next_, 0};
  if (options_.pacing) {
    paced = posix::pace(clock_, next_, total_frames_, timeout_ns,
                        [this](std::uint64_t k) { return capture_ns(k); });
  }
  if (!paced.ready) {
    ring_.release(*frame);
    return {hal::CaptureStatus::kTimeout, nullptr};
  }

  const std::uint64_t seq = paced.index;
  const int slot = ring_.lent_index(*frame);
  const auto background = static_cast<std::uint64_t>(options_.background_frames);
  try {
    if (seq < background) {
      render_into(*frame, slot, empty_,
                  frame_seed(world_.scenario().seed, static_cast<std::uint32_t>(camera_index_),
                             kBackgroundSeedBase + seq),
                  static_cast<double>(seq) / camera_.fps);
    } else {
      const std::uint64_t k = seq - background;
      const double t = static_cast<double>(k) / camera_.fps;
      world_.set_time(t);
      render_into(*frame, slot, world_.scene(),
                  frame_seed(world_.scenario().seed, static_cast<std::uint32_t>(camera_index_), k),
                  t);
    }
  } catch (const std::exception& e) {
    ring_.release(*frame);
    set_error("rendering failed", e.what());
    return {hal::CaptureStatus::kError, nullptr};
  }
  frame->sequence = seq;
  frame->capture_ns = capture_ns(seq);
  const bool gap = last_delivered_ ? seq != *last_delivered_ + 1 : seq != 0;
  frame->flags = paced.skipped > 0 || gap ? hal::frame_flag::kAfterDrop : 0u;
  stats_.dropped += paced.skipped;
  ++stats_.captured;
  last_delivered_ = seq;
  next_ = seq + 1;
  return {hal::CaptureStatus::kOk, frame};
}

void SimFrameSource::enqueue(hal::Frame& frame) {
  ring_.release(frame);
}

bool SimFrameSource::render_background(std::uint64_t k, hal::Frame& frame) {
  const int slot = ring_.lent_index(frame);
  if (slot < 0) {
    ++extra_usage_errors_;
    return false;
  }
  ring_.restore(slot);
  try {
    render_into(frame, slot, empty_,
                frame_seed(world_.scenario().seed, static_cast<std::uint32_t>(camera_index_),
                           kBackgroundSeedBase + k),
                static_cast<double>(k) / camera_.fps);
  } catch (const std::exception& e) {
    set_error("rendering the empty cell failed", e.what());
    return false;
  }
  return true;
}

bool SimFrameSource::set_robot_joints(std::span<const double> q) {
  try {
    world_.set_joint_state(q);
  } catch (const std::invalid_argument& e) {
    set_error("robot joint state rejected", e.what());
    return false;
  }
  return true;
}

}  // namespace vigil::sim
