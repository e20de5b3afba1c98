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
// the tile's pixel footprints (cone_hull.hpp: every light path of every pixel of the tile, its
// side and far planes) intersected with two half-spaces {m . x >= o} that hold every pixel's
// segment, clipped to the monitored volume: a convex superset of the union of its pixels'
// segments.
//  - The fitted plane: m is the normal of the least-squares plane through the tile's threshold
//    points f + t_i u_i (centre rays; the smallest eigenvector of their covariance), oriented
//    away from the focal point f; on a floor tile it follows the threshold surface, so the piece
//    is a slab about as thick as the layer instead of starting at the nearest pixel's threshold.
//  - The axis plane: m = n, the unit mean of the tile cone's corner rays (the plane before the
//    fit; kept because a poor fit, a tile over a depth edge, can be worse than it).
// Offset o = min over the tile's pixels i with a segment and the corners u_c of their
// footprints of m . f + t_i (m . u_c - beta). Proof that pixel i's segment {f + s u : u in its
// footprint, t_i <= s} lies in {m . x >= o}: without distortion the footprint is the cone over
// the pixel square, whose corner rays are the u_c; g(u) = m . u / |u| has convex superlevel sets
// {m . v >= c |v|} for c > 0 (second-order cones), so when g > 0 at every corner its minimum
// over the square (the convex hull of the corners) is attained at a corner; and for m . u > 0,
// m . (f + s u) grows with s. With distortion the footprint's edges are curves that deviate from
// their chords by far less than kDistortionMarginPx (cone_hull.hpp's bound: below 1e-3 px for
// 2 px chords under its calibration assumption, a quarter of that for these 1 px chords; pixels
// at the focal length): every light path is within beta = kDistortionMarginPx / min(fx, fy)
// radians of the chord polygon's cone (a segment of length d in the plane z = 1 subtends at most
// d), so m . u drops by at most beta; beta = 0 without distortion. A plane whose m . u_c - beta <=
// 0 at some corner is not used (the fit falls back to the axis plane alone, as it does for fewer
// than 3 points or collinear ones). The cone's own near plane (camera z = near_m, which the half-
// spaces replace) is dropped, so the plane budget is that of the single near plane before.
// params.fit_plane = false gives the construction before the fit (the near plane at the
// tile's smallest threshold t, n . (x - f) >= t x c, c the smallest n . (unit corner ray), and
// the cone's near plane), for comparison. A tile has no piece when none of its pixels has a
// segment at least D = detection_capability_m long along its centre ray (objects thinner than
// D in front of the background are below the system's detection capability: README safety
// notes), or when it holds no pixel with a known background (those pixels are foreground
// whenever they return: A.d covers them; invalid rays are unseen regions); only those pixels
// (segment >= D) enter the fit and the offset.
// Sub-tiles (params.split_tiles, off by default: up to max_pieces pieces for the per-frame
// distance instead of one per tile; on tests/shared/pipeline/scenarios/blind_box.yaml the
// tighter pieces leave box points behind the robot arm to the arm's shadow cone alone, which
// principle 2 allows and the coarser pieces cover by accident): after the
// tiles, while 4 more pieces fit in max_pieces, the tile with the largest score (sum over its
// pixels of t_i^2 x (t_i - the near planes' range along the centre ray): about its piece's volume
// in front of the thresholds, large at depth edges) is replaced by the pieces of its 4 half-size
// sub-tiles, built the same way (each covers its own pixels' segments, so their union covers the
// tile's). More pieces than max_pieces: the tiles are doubled in size until they fit (bigger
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
  bool fit_plane = true;     // false: the near plane before the fit (for comparison only)
  bool split_tiles = false;  // with fit_plane: split the worst tiles while capacity lasts
};

// A piece: the tile cone (at most 4 + 4 corners with distortion: 8 side planes and the far
// plane, its near plane replaced by) the fitted and the axis plane, and the 6 box planes: 17
// planes, at most 2 x 17 - 4 = 30 vertices (before the fit: the cone's 10 and the plane at t).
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
  // O(pixels x 6 ray computations + tiles x clip) per pass, one more pass per doubling on
  // overflow.
  bool update(std::span<const float> threshold);
  // No pieces (as before the first update()).
  void clear() {
    count_ = 0;
    overflow_ = false;
  }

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
  // The near half-spaces of tile [x0, x1] x [y0, y1] (see the header) into near_[0..return),
  // from the tile cone in cone_. O(tile pixels), 5 rays per pixel with a segment.
  std::size_t near_planes(std::span<const float> threshold, int x0, int y0, int x1, int y1);
  // Piece count_: the cone of pixels [x0, x1] x [y0, y1] beyond the thresholds (none given:
  // the whole cone, the safe state) in the volume; false when it is empty (nothing added).
  // Sets last_score_.
  bool add_piece(int x0, int y0, int x1, int y1, std::span<const float> threshold);
  bool any_segment(std::span<const float> threshold, int x0, int y0, int x1, int y1) const;
  // Splits the tiles with the largest scores into 4 sub-tiles while the capacity lasts.
  void split_worst(std::span<const float> threshold, int tile);
  // Is pixel i's segment at least D (and the pixel's background known)? t: its threshold >= 0.
  bool has_segment(std::span<const float> threshold, std::size_t i, double& t) const;
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(x);
  }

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
  std::array<geo::Plane, cone_plane_capacity(4) + 1> planes_{};  // the cone's and the near ones
  std::array<geo::Plane, 2> near_{};                             // from near_planes()
  std::vector<geo::Vec3> corner_rows_;  // two rows of footprint corner rays (image width + 1)
  double beta_ = 0.0;                   // distortion bound on the corner rays (radians)
  struct TileRecord {
    std::size_t slot = 0;  // its piece
    double score = 0.0;    // > 0: may be split (about its volume in front of the thresholds)
  };
  std::vector<TileRecord> tiles_;  // per tile of params().tile_px
  double last_score_ = 0.0;        // of the last add_piece()
  geo::ClipScratch scratch_;
};

}  // namespace vigil::pipeline
