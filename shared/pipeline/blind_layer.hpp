#pragma once
// The depth camera's blind layer as static unseen space (issues 3 and 4, principle 1 of
// ARCHITECTURE.md). A.a calls a depth pixel foreground only when its range is below
// DepthSegmenter::foreground_threshold(); so along a background pixel's ray only the part in
// front of that threshold is known free. An object between the threshold and the background
// surface (the blind layer, up to 0.75 m thick for far, dark pixels), or behind the background
// surface inside the monitored volume (under a table), is not seen by this camera: that segment
// [threshold, far end of the ray in the monitored volume] is occupied-or-unseen.
//
// It depends only on the thresholds (the background model and the range margin), the camera and
// the monitored volume, not on the frame: the pieces are computed at start-up and again after
// the thresholds change (set_range_margin, relearning), then join the camera's other static
// unseen pieces (unseen_space.hpp) in the occupancy and the level-5 distance.
//
// Pieces: the image is cut into tiles of tile_px x tile_px pixels. A tile's piece is the cone of
// the tile's pixel footprints (cone_hull.hpp: every light path of every pixel of the tile)
// beyond the tile's smallest threshold t, clipped to the monitored volume: a convex superset of
// the union of its pixels' segments. "Beyond t" is the half-space n . (x - f) >= t x c, n the
// unit mean of the cone's corner rays, f the focal point, c the smallest n . (unit corner ray):
// over the cone's cross-section perpendicular to n the angle to n is largest at a corner, so
// every ray's point at range t lies in it. (A near plane at constant camera z, as A.d uses,
// would reach 5 cm in front of t for a 16 px tile 20 degrees off axis at 2.5 m; this one, 3 mm.) A
// tile has no piece when none of its pixels has a segment at least D = detection_capability_m long
// along its centre ray (objects thinner than D in front of the background are below the system's
// detection capability: README safety notes), or when it holds no pixel with a known background
// (those pixels are foreground whenever they return: A.d covers them; invalid rays are unseen
// regions). More pieces than max_pieces: the tiles are doubled in size until they fit (bigger
// pieces, a superset: conservative), flagged by overflow() and counted.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/clip.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"
#include "shared/pipeline/cone_hull.hpp"

namespace vigil::pipeline {

struct BlindLayerParams {
  int tile_px = 16;                      // tile edge in pixels (1..65535)
  int max_pieces = 128;                  // piece capacity (>= 1)
  float detection_capability_m = 0.05f;  // D: thinner segments are dropped (>= 0, finite)
};

// A piece: the tile cone (at most 4 + 4 corners with distortion, so 10 planes), the plane at t
// and the 6 box planes: 17 planes, at most 2 x 17 - 4 = 30 vertices.
using BlindPiece = geo::FixedPolytope<32, 18>;

class BlindLayer {
 public:
  // Allocates the pieces, the per-pixel exit ranges and the scratch (start-up). Throws
  // std::invalid_argument for params out of range, an empty or non-finite monitored volume, or a
  // camera the cone builder refuses (cone_hull.hpp). No pieces until update().
  BlindLayer(const cam::CameraModel& camera, const geo::Aabb& monitored_volume,
             const BlindLayerParams& params = {});
  BlindLayer(const BlindLayer&) = delete;  // pieces() points into this object
  BlindLayer& operator=(const BlindLayer&) = delete;

  // Recomputes the pieces from per-pixel thresholds (DepthSegmenter::foreground_threshold():
  // range below which a pixel is foreground; +inf or non-finite: background unknown, no
  // segment). Returns false (and leaves no pieces but the whole view: one piece, the image cone
  // in the volume, the safe state) when thresholds does not have one entry per pixel. No heap:
  // O(pixels + tiles x clip) per pass, one more pass per doubling on overflow.
  bool update(std::span<const float> threshold);

  std::span<const geo::Polytope* const> pieces() const { return {pointers_.data(), count_}; }
  // True when p lies in some piece (within tol metres). O(pieces).
  bool contains(const geo::Vec3& p, double tol = 1e-9) const;
  // The last update() needed bigger tiles than params().tile_px to fit max_pieces (or a clip
  // gave a superset). overflow_count(): updates that overflowed.
  bool overflow() const { return overflow_; }
  std::uint64_t overflow_count() const { return overflow_count_; }
  int tile_px() const { return tile_used_; }  // tile edge of the last update()
  const BlindLayerParams& params() const { return params_; }
  // Far end of pixel i's centre ray in the monitored volume (range, metres; 0 when the ray
  // misses the volume). For tests and the D criterion.
  std::span<const float> exit_range() const { return exit_; }

 private:
  // One pass with tile edge `tile`; false when more than max_pieces pieces are needed.
  bool build(std::span<const float> threshold, int tile);
  // Piece count_ from the cone of pixels [x0, x1] x [y0, y1] from range start.
  void add_piece(int x0, int y0, int x1, int y1, double start);

  cam::CameraModel camera_;
  geo::Aabb volume_;
  BlindLayerParams params_;
  int width_ = 0;
  int height_ = 0;
  std::vector<float> exit_;
  std::vector<BlindPiece> pieces_;
  std::vector<const geo::Polytope*> pointers_;
  std::size_t count_ = 0;
  int tile_used_ = 0;
  bool overflow_ = false;
  std::uint64_t overflow_count_ = 0;
  ConeHullBuilder cones_;
  geo::FixedPolytope<cone_vertex_capacity(4), cone_plane_capacity(4)> cone_;
  std::array<geo::Plane, cone_plane_capacity(4) + 1> planes_{};  // the cone's and the plane at t
  geo::ClipScratch scratch_;
};

}  // namespace vigil::pipeline
