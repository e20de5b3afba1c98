#include "shared/pipeline/level_payload.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "shared/wire/payload_objects.hpp"
#include "shared/wire/payload_status.hpp"

namespace vigil::pipeline {
namespace {

using wire::Error;
using wire::PayloadType;

wire::CameraKind kind_of(cam::SensorType type) {
  return type == cam::SensorType::kPmd ? wire::CameraKind::kDepth : wire::CameraKind::kColour;
}

wire::Result<EncodedPayload> done(PayloadType type, wire::Result<std::size_t> r) {
  return {{type, r.value}, r.error};
}

}  // namespace

std::size_t max_level_payload(cam::SensorType type, int width, int height,
                              const PipelineCapacity& capacity, int level) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) return 0;
  const auto w = static_cast<std::uint16_t>(width);
  const auto h = static_cast<std::uint16_t>(height);
  const wire::CameraKind kind = kind_of(type);
  // Depth cameras may send amplitude (the larger size; colour ignores it).
  const bool amplitude = kind == wire::CameraKind::kDepth;
  const std::size_t pixels = std::size_t{w} * h;
  const std::size_t objects = static_cast<std::size_t>(std::max(0, capacity.max_objects)) +
                              static_cast<std::size_t>(std::max(0, capacity.max_unseen_objects));
  const std::size_t per_object =
      static_cast<std::size_t>(std::max(0, capacity.max_pixels_per_object));
  const std::size_t object_pixels = std::min(pixels, objects * per_object);
  // A truncated object is replaced by its silhouette corners (at most max_hull_vertices + 4).
  const std::size_t listed =
      std::max(object_pixels,
               objects * (static_cast<std::size_t>(std::max(0, capacity.max_hull_vertices)) + 4));
  switch (level) {
    case 0:
      return wire::raw_image_size(kind, w, h, amplitude);
    case 1:
      return wire::segmentation_size(kind, w, h, amplitude);
    case 2:
      return wire::object_pixels_size(kind, objects, std::min(listed, pixels), amplitude);
    case 3:
      return wire::object_points_size(objects, 2 * std::min(listed, pixels), amplitude);
    case 4:
      return wire::object_points_size(
          objects,
          objects * 2 * (static_cast<std::size_t>(std::max(0, capacity.max_hull_vertices)) + 4));
    case 5:
      return wire::kMinimumDistanceSize;
    default:
      return 0;
  }
}

std::size_t max_payload(cam::SensorType type, int width, int height,
                        const PipelineCapacity& capacity) {
  std::size_t m = 0;
  for (int level = 0; level <= wire::kMaxLevel; ++level) {
    m = std::max(m, max_level_payload(type, width, height, capacity, level));
  }
  return m;
}

LevelEncoder::LevelEncoder(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    throw std::invalid_argument("LevelEncoder: image size out of range 1..65535");
  }
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  mask_.assign(n, 0);
  valid_.assign(n, 0);
}

void LevelEncoder::sanitise(const DepthFrame& frame) {
  const bool amplitude = !frame.amplitude.empty();
  for (std::size_t i = 0; i < valid_.size(); ++i) {
    const float r = frame.range_m[i];
    const bool amplitude_ok =
        !amplitude || (std::isfinite(frame.amplitude[i]) && frame.amplitude[i] >= 0.0f);
    valid_[i] = (frame.valid[i] != 0 && std::isfinite(r) && r > 0.0f && amplitude_ok) ? 1 : 0;
  }
}

wire::Result<EncodedPayload> LevelEncoder::encode_objects(const FrameResult& result,
                                                          std::span<std::byte> out) const {
  const auto w = static_cast<std::uint16_t>(width_);
  const auto h = static_cast<std::uint16_t>(height_);
  switch (result.level) {
    case 2:
      return done(PayloadType::kObjectPixels,
                  wire::encode_object_pixels(result.info, w, h, result.objects, result.pixels,
                                             result.amplitude, out));
    case 3:
      return done(PayloadType::kObjectPoints,
                  wire::encode_object_points(result.info, result.objects, result.points,
                                             result.amplitude, out));
    case 4:
      return done(
          PayloadType::kHullVertices,
          wire::encode_hull_vertices(result.info, result.objects, result.hull_vertices, out));
    case 5:
      return done(PayloadType::kMinimumDistance,
                  wire::encode_minimum_distance(result.distance, out));
    default:
      return {{}, Error::kBadArgument};
  }
}

wire::Result<EncodedPayload> LevelEncoder::encode(const FrameResult& result,
                                                  const DepthFrame& frame,
                                                  std::span<std::byte> out) {
  const auto n = valid_.size();
  if (!result.ok || result.info.camera != wire::CameraKind::kDepth || frame.width != width_ ||
      frame.height != height_ || frame.range_m.size() != n || frame.valid.size() != n ||
      (!frame.amplitude.empty() && frame.amplitude.size() != n)) {
    return {{}, Error::kBadArgument};
  }
  const auto w = static_cast<std::uint16_t>(width_);
  const auto h = static_cast<std::uint16_t>(height_);
  if (result.level == 0) {
    sanitise(frame);
    return done(PayloadType::kRawImage,
                wire::encode_raw_depth({result.info, w, h, wire::BayerPattern::kRggb},
                                       frame.range_m, valid_, frame.amplitude, out));
  }
  if (result.level == 1) {
    if (!result.classes.same_shape(width_, height_)) return {{}, Error::kBadArgument};
    sanitise(frame);
    for (std::size_t i = 0; i < n; ++i)
      mask_[i] = result.classes.pixels[i] == kForeground;
    return done(PayloadType::kSegmentationImage,
                wire::encode_segmentation({result.info, w, h}, mask_, frame.range_m, valid_,
                                          frame.amplitude, out));
  }
  return encode_objects(result, out);
}

wire::Result<EncodedPayload> LevelEncoder::encode(const FrameResult& result,
                                                  const BayerFrame& frame,
                                                  wire::BayerPattern pattern,
                                                  std::span<std::byte> out) {
  const auto n = mask_.size();
  if (!result.ok || result.info.camera != wire::CameraKind::kColour || frame.width != width_ ||
      frame.height != height_ || frame.raw.size() != n) {
    return {{}, Error::kBadArgument};
  }
  const auto w = static_cast<std::uint16_t>(width_);
  const auto h = static_cast<std::uint16_t>(height_);
  if (result.level == 0) {
    return done(PayloadType::kRawImage,
                wire::encode_raw_colour({result.info, w, h, pattern}, frame.raw, out));
  }
  if (result.level == 1) {
    if (!result.classes.same_shape(width_, height_)) return {{}, Error::kBadArgument};
    for (std::size_t i = 0; i < n; ++i)
      mask_[i] = result.classes.pixels[i] == kForeground;
    return done(PayloadType::kSegmentationImage,
                wire::encode_segmentation({result.info, w, h}, mask_, {}, {}, out));
  }
  return encode_objects(result, out);
}

}  // namespace vigil::pipeline
