// The depth blind layer as static unseen pieces (see blind_layer.hpp).
#include "shared/pipeline/blind_layer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shared/pipeline/lift.hpp"

namespace vigil::pipeline {
namespace {

const BlindLayerParams& checked(const BlindLayerParams& p) {
  if (p.tile_px < 1 || p.tile_px > 65535 || p.max_pieces < 1 ||
      !std::isfinite(p.detection_capability_m) || p.detection_capability_m < 0.0f) {
    throw std::invalid_argument(
        "BlindLayer: tile_px must be 1..65535, max_pieces >= 1, detection_capability_m finite "
        "and >= 0");
  }
  return p;
}

const geo::Aabb& checked(const geo::Aabb& v) {
  if (v.empty() || !v.min.allFinite() || !v.max.allFinite())
    throw std::invalid_argument("BlindLayer: the monitored volume is empty or not finite");
  return v;
}

}  // namespace

BlindLayer::BlindLayer(const cam::CameraModel& camera, const geo::Aabb& monitored_volume,
                       const BlindLayerParams& params)
    : camera_(camera),
      volume_(checked(monitored_volume)),
      params_(checked(params)),
      width_(camera.intrinsics.width),
      height_(camera.intrinsics.height),
      cones_(camera, monitored_volume, 4),
      scratch_(40, 24) {
  const RayTable rays(camera, monitored_volume);  // throws for a camera without rays
  exit_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), 0.0f);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const PixelRay& r = rays.ray(x, y);
      exit_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
            static_cast<std::size_t>(x)] = r.in_volume ? r.t_exit : 0.0f;
    }
  }
  pieces_.resize(static_cast<std::size_t>(params_.max_pieces));
  pointers_.assign(pieces_.size(), nullptr);
  tile_used_ = params_.tile_px;
}

bool BlindLayer::update(std::span<const float> threshold) {
  count_ = 0;
  overflow_ = false;
  if (threshold.size() != exit_.size()) {
    // Unknown thresholds: the whole image's cone in the volume (the safe state).
    add_piece(0, 0, width_ - 1, height_ - 1, 0.0);
    overflow_ = true;
    ++overflow_count_;
    return false;
  }
  int tile = params_.tile_px;
  const int whole = std::max(width_, height_);
  // One tile of the whole image gives at most one piece, and max_pieces >= 1: this ends.
  while (!build(threshold, tile)) {
    overflow_ = true;
    tile = std::min(2 * tile, whole);
  }
  tile_used_ = tile;
  if (overflow_) ++overflow_count_;
  return true;
}

bool BlindLayer::build(std::span<const float> threshold, int tile) {
  count_ = 0;
  const double d = static_cast<double>(params_.detection_capability_m);
  for (int y0 = 0; y0 < height_; y0 += tile) {
    const int y1 = std::min(y0 + tile, height_) - 1;
    for (int x0 = 0; x0 < width_; x0 += tile) {
      const int x1 = std::min(x0 + tile, width_) - 1;
      double start = std::numeric_limits<double>::infinity();
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                                static_cast<std::size_t>(x);
          const float thr = threshold[i];
          if (!std::isfinite(thr)) continue;  // unknown background: always foreground
          const double t = std::max(static_cast<double>(thr), 0.0);
          const double thickness = static_cast<double>(exit_[i]) - t;
          if (thickness > 0.0 && thickness >= d) start = std::min(start, t);
        }
      }
      if (!std::isfinite(start)) continue;
      if (static_cast<int>(count_) == params_.max_pieces) return false;
      add_piece(x0, y0, x1, y1, start);
    }
  }
  return true;
}

void BlindLayer::add_piece(int x0, int y0, int x1, int y1, double start) {
  BlindPiece& piece = pieces_[count_];
  const std::array<geo::Pixel, 4> corners{geo::Pixel{x0, y0}, geo::Pixel{x1, y0},
                                          geo::Pixel{x1, y1}, geo::Pixel{x0, y1}};
  // The whole cone of the tile, then the half-space beyond start (see the header).
  const ConeResult cr = cones_.build(corners, 0.0, cone_);
  bool whole_box = cone_.empty();  // not even the image cone fitted: the whole volume
  if (!whole_box) {
    if (!cr.ok()) overflow_ = true;  // the image cone: a superset
    const geo::Vec3 f = camera_.focal_point();
    geo::Vec3 axis = geo::Vec3::Zero();
    for (const geo::Vec3& v : cone_.vertices())
      axis += (v - f).normalized();
    std::size_t n = 0;
    for (const geo::Plane& pl : cone_.planes()) {
      if (n + 1 < planes_.size()) planes_[n++] = pl;
    }
    if (axis.norm() > 0.0 && std::isfinite(start) && start > 0.0) {
      axis.normalize();
      double c = 1.0;
      for (const geo::Vec3& v : cone_.vertices())
        c = std::min(c, axis.dot((v - f).normalized()));
      // Only for a cone narrower than a half-space (always, for a camera's tile).
      if (c > 0.0) planes_[n++] = {-axis, -(axis.dot(f) + start * c)};
    }
    switch (geo::polytope_from_planes(std::span<const geo::Plane>(planes_.data(), n), volume_,
                                      scratch_, piece)) {
      case geo::ClipStatus::kNonEmpty:
        break;
      case geo::ClipStatus::kEmpty:
        return;  // the tile's rays beyond start miss the volume: nothing to add
      case geo::ClipStatus::kOverflow:
      case geo::ClipStatus::kNumericalFailure:
        overflow_ = true;  // a conservative superset
        break;
      case geo::ClipStatus::kInvalidInput:
        whole_box = true;
        break;
    }
  }
  if (whole_box || piece.empty()) {
    if (!whole_box) return;
    overflow_ = true;
    piece.set_aabb(volume_);
  }
  pointers_[count_] = &piece;
  ++count_;
}

bool BlindLayer::contains(const geo::Vec3& p, double tol) const {
  for (std::size_t i = 0; i < count_; ++i)
    if (pointers_[i]->contains(p, tol)) return true;
  return false;
}

}  // namespace vigil::pipeline
