// The depth blind layer as static unseen pieces (see blind_layer.hpp).
#include "shared/pipeline/blind_layer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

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
  corner_rows_.assign(2 * (static_cast<std::size_t>(width_) + 1), geo::Vec3::Zero());
  tiles_.resize(static_cast<std::size_t>((width_ + params_.tile_px - 1) / params_.tile_px) *
                static_cast<std::size_t>((height_ + params_.tile_px - 1) / params_.tile_px));
  if (cones_.distorted()) {
    const double f_min = std::min(camera.intrinsics.fx, camera.intrinsics.fy);
    beta_ = kDistortionMarginPx / f_min;
  }
  pointers_.assign(pieces_.size(), nullptr);
  tile_used_ = params_.tile_px;
}

bool BlindLayer::update(std::span<const float> threshold) {
  count_ = 0;
  overflow_ = false;
  if (threshold.size() != exit_.size()) {
    // Unknown thresholds: the whole image's cone in the volume (the safe state).
    add_piece(0, 0, width_ - 1, height_ - 1, {});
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

bool BlindLayer::has_segment(std::span<const float> threshold, std::size_t i, double& t) const {
  const float thr = threshold[i];
  if (!std::isfinite(thr)) return false;  // unknown background: always foreground
  t = std::max(static_cast<double>(thr), 0.0);
  const double thickness = static_cast<double>(exit_[i]) - t;
  return thickness > 0.0 && thickness >= static_cast<double>(params_.detection_capability_m);
}

bool BlindLayer::build(std::span<const float> threshold, int tile) {
  count_ = 0;
  // Sub-tiles only at the configured tile size (not while merging on overflow).
  const bool split =
      params_.fit_plane && params_.split_tiles && tile == params_.tile_px && tile >= 2;
  std::size_t k = 0;
  for (int y0 = 0; y0 < height_; y0 += tile) {
    const int y1 = std::min(y0 + tile, height_) - 1;
    for (int x0 = 0; x0 < width_; x0 += tile, ++k) {
      const int x1 = std::min(x0 + tile, width_) - 1;
      if (split) tiles_[k] = TileRecord{};
      if (!any_segment(threshold, x0, y0, x1, y1)) continue;
      if (static_cast<int>(count_) == params_.max_pieces) return false;
      const std::size_t slot = count_;
      if (add_piece(x0, y0, x1, y1, threshold) && split) tiles_[k] = {slot, last_score_};
    }
  }
  if (split) split_worst(threshold, tile);
  return true;
}

bool BlindLayer::any_segment(std::span<const float> threshold, int x0, int y0, int x1,
                             int y1) const {
  double t = 0.0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x)
      if (has_segment(threshold, index(x, y), t)) return true;
  }
  return false;
}

void BlindLayer::split_worst(std::span<const float> threshold, int tile) {
  const std::size_t cols = static_cast<std::size_t>((width_ + tile - 1) / tile);
  const int half = tile / 2;
  // Up to 4 pieces replace one; they are built after the others (then the last moves to the
  // tile's slot): while 4 more fit. O(tiles + tile pixels) per split.
  while (static_cast<int>(count_) + 4 <= params_.max_pieces) {
    std::size_t best = tiles_.size();
    for (std::size_t k = 0; k < tiles_.size(); ++k) {
      if (tiles_[k].score > 0.0 && (best == tiles_.size() || tiles_[k].score > tiles_[best].score))
        best = k;
    }
    if (best == tiles_.size()) return;
    TileRecord& rec = tiles_[best];
    rec.score = 0.0;  // split once
    const int x0 = static_cast<int>(best % cols) * tile, y0 = static_cast<int>(best / cols) * tile;
    const int x1 = std::min(x0 + tile, width_) - 1, y1 = std::min(y0 + tile, height_) - 1;
    const std::size_t first = count_;
    for (int sy = y0; sy <= y1; sy += half) {
      for (int sx = x0; sx <= x1; sx += half) {
        const int ex = std::min(sx + half - 1, x1), ey = std::min(sy + half - 1, y1);
        if (any_segment(threshold, sx, sy, ex, ey)) add_piece(sx, sy, ex, ey, threshold);
      }
    }
    // The last sub-piece takes the tile's slot; none (not expected: a qualified pixel's
    // segment has volume): the tile's piece stays, a superset.
    if (count_ > first) {
      pieces_[rec.slot] = pieces_[count_ - 1];
      --count_;
    }
  }
}

std::size_t BlindLayer::near_planes(std::span<const float> threshold, int x0, int y0, int x1,
                                    int y1) {
  const geo::Vec3 f = camera_.focal_point();
  // Candidates: k = 0 the axis plane, k = 1 the fitted plane.
  std::array<geo::Vec3, 2> m{geo::Vec3::Zero(), geo::Vec3::Zero()};
  std::array<bool, 2> ok{false, false};
  std::array<double, 2> o{std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity()};
  for (const geo::Vec3& v : cone_.vertices())
    m[0] += (v - f).normalized();
  ok[0] = m[0].norm() > 0.0;
  if (ok[0]) m[0].normalize();

  if (!params_.fit_plane) {
    // Before the fit: n . (x - f) >= t_min x c, c the smallest n . (unit corner ray of the cone).
    double start = std::numeric_limits<double>::infinity(), t = 0.0;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x)
        if (has_segment(threshold, index(x, y), t)) start = std::min(start, t);
    }
    if (!ok[0] || !std::isfinite(start) || !(start > 0.0)) return 0;
    double c = 1.0;
    for (const geo::Vec3& v : cone_.vertices())
      c = std::min(c, m[0].dot((v - f).normalized()));
    if (!(c > 0.0)) return 0;  // only for a cone narrower than a half-space (always, for a tile)
    near_[0] = {-m[0], -(m[0].dot(f) + start * c)};
    return 1;
  }

  // Pass 1: the least-squares plane of the threshold points (relative to f) of the pixels with
  // a segment. O(tile pixels), one ray each.
  std::size_t count = 0;
  geo::Vec3 sum = geo::Vec3::Zero();
  Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
  double t = 0.0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if (!has_segment(threshold, index(x, y), t)) continue;
      const geo::Vec3 p = t * camera_.ray_world(geo::Vec2(x, y));
      ++count;
      sum += p;
      sq += p * p.transpose();
    }
  }
  if (count >= 3) {
    const double nc = static_cast<double>(count);
    const geo::Vec3 mean = sum / nc;
    const Eigen::Matrix3d cov = sq / nc - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    // Collinear points (a single row or column, or one surface line) fix no plane.
    constexpr double kMinSpreadM2 = 1e-8;  // (0.1 mm)^2
    if (es.info() == Eigen::Success && es.eigenvalues()(1) > kMinSpreadM2 &&
        es.eigenvectors().col(0).allFinite()) {
      m[1] = es.eigenvectors().col(0).normalized();
      if (m[1].dot(mean) < 0.0) m[1] = -m[1];  // away from the camera
      ok[1] = true;
    }
  }

  // Pass 2: the offsets, over the footprint corners (header: the minimum over a footprint is at
  // a corner, less beta with distortion). Two rolling rows of corner rays: O(tile pixels).
  const std::size_t row = static_cast<std::size_t>(width_) + 1;
  const auto corner_row = [&](int y, std::size_t slot) {
    for (int x = x0; x <= x1 + 1; ++x) {
      corner_rows_[slot * row + static_cast<std::size_t>(x - x0)] =
          camera_.ray_world(geo::Vec2(x - 0.5, y - 0.5));
    }
  };
  // Score (split_worst): sum over the pixels of t^2 x (t - the plane's range along the centre
  // ray), about the piece's volume in front of the thresholds: sum t^3 - o_k sum t^2 / m_k . u.
  double cubes = 0.0;
  std::array<double, 2> weights{0.0, 0.0};
  std::size_t top = 0;
  corner_row(y0, top);
  for (int y = y0; y <= y1; ++y) {
    corner_row(y + 1, 1 - top);
    const geo::Vec3* up = &corner_rows_[top * row];
    const geo::Vec3* down = &corner_rows_[(1 - top) * row];
    for (int x = x0; x <= x1; ++x) {
      if (!has_segment(threshold, index(x, y), t)) continue;
      const std::size_t c = static_cast<std::size_t>(x - x0);
      const std::array<const geo::Vec3*, 4> u{&up[c], &up[c + 1], &down[c], &down[c + 1]};
      const geo::Vec3 centre = (*u[0] + *u[1] + *u[2] + *u[3]).normalized();
      cubes += t * t * t;
      for (std::size_t k = 0; k < 2; ++k) {
        if (!ok[k]) continue;
        for (const geo::Vec3* uc : u) {
          const double along = m[k].dot(*uc) - beta_;
          if (!(along > 0.0)) {
            ok[k] = false;  // the plane does not face this light path: not a bound
            break;
          }
          o[k] = std::min(o[k], t * along);
        }
        const double along = m[k].dot(centre);
        if (along > 0.0) weights[k] += t * t / along;
      }
    }
    top = 1 - top;
  }
  std::size_t n = 0;
  last_score_ = cubes;
  for (std::size_t k = 0; k < 2; ++k) {
    if (!ok[k] || !std::isfinite(o[k])) continue;
    near_[n++] = {-m[k], -(m[k].dot(f) + o[k])};
    last_score_ = std::min(last_score_, cubes - o[k] * weights[k]);
  }
  return n;
}

bool BlindLayer::add_piece(int x0, int y0, int x1, int y1, std::span<const float> threshold) {
  BlindPiece& piece = pieces_[count_];
  const std::array<geo::Pixel, 4> corners{geo::Pixel{x0, y0}, geo::Pixel{x1, y0},
                                          geo::Pixel{x1, y1}, geo::Pixel{x0, y1}};
  // The whole cone of the tile, then the half-spaces beyond the thresholds (see the header).
  const ConeResult cr = cones_.build(corners, 0.0, cone_);
  bool whole_box = cone_.empty();  // not even the image cone fitted: the whole volume
  if (!whole_box) {
    if (!cr.ok()) overflow_ = true;  // the image cone: a superset
    const geo::Vec3 f = camera_.focal_point();
    last_score_ = 0.0;
    const std::size_t near_count = threshold.empty() ? 0 : near_planes(threshold, x0, y0, x1, y1);
    // With the fitted planes the cone's near plane (the only one with f outside) is replaced.
    const bool drop_cone_near = near_count > 0 && params_.fit_plane;
    std::size_t n = 0;
    for (const geo::Plane& pl : cone_.planes()) {
      if (drop_cone_near && pl.signed_distance(f) > 0.0) continue;
      if (n < planes_.size()) planes_[n++] = pl;
    }
    for (std::size_t k = 0; k < near_count; ++k) {
      if (n < planes_.size()) planes_[n++] = near_[k];  // always: capacity (header)
    }
    switch (geo::polytope_from_planes(std::span<const geo::Plane>(planes_.data(), n), volume_,
                                      scratch_, piece)) {
      case geo::ClipStatus::kNonEmpty:
        break;
      case geo::ClipStatus::kEmpty:
        return false;  // the tile's rays beyond the thresholds miss the volume: nothing to add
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
    if (!whole_box) return false;
    overflow_ = true;
    piece.set_aabb(volume_);
  }
  pointers_[count_] = &piece;
  ++count_;
  return true;
}

bool BlindLayer::contains(const geo::Vec3& p, double tol) const {
  for (std::size_t i = 0; i < count_; ++i)
    if (pointers_[i]->contains(p, tol)) return true;
  return false;
}

}  // namespace vigil::pipeline
