#pragma once
// A.d cone hulls: each object becomes the convex cone behind its measured surface (the paper's
// o_id: colour objects and unseen regions the whole cone, depth objects the part behind the
// measured surface), built directly as a polytope from the object's silhouette (no 3D hull).
//
// Construction, for the pixels of one object:
//  1. Silhouette: the convex hull corners of the pixel centres (A.b's Component::silhouette; on
//     the gateway from level-2 pixels or level-3 points projected back to pixels, computed the
//     same way). More than max_hull_vertices corners: the bounding box corners instead (a
//     superset, flagged), exactly as A.b does, so every path gives the same polygon.
//  2. Footprints: the Minkowski sum with the pixel square [-0.5, 0.5]^2 (in doubled integer
//     coordinates: exact; the convex hull of the corners +-0.5, computed in O(corners) by merging
//     the edges of a hull2d silhouette with the square's, else by hull2d of the 4 x corners
//     points; at most corners + 4 vertices, always a proper polygon, also for 1 pixel, a row or
//     a column). It covers every light path of every pixel of the silhouette, including its
//     sub-pixel rays.
//  3. Rays: the polygon's corners mapped to camera rays (ray_camera, normalised to z = 1). Without
//     lens distortion this map is affine: the polygon of mapped corners is exactly the image of
//     the footprint polygon. With distortion the footprint's edges map to curves; the bound:
//     every edge is sampled every kDistortionSampleSpacingPx pixels, the convex hull of the
//     mapped corners is taken (strong distortion can bend a nearly straight corner inward), and
//     that polygon is offset outward uniformly (so no edge vanishes) until it contains every
//     sample with a margin of kDistortionMarginPx (in pixels at the focal length). The curve
//     between two samples deviates from their chord by spacing^2 x curvature / 8, below 1e-3 px
//     for any calibration whose distortion bends a full image side by less than a tenth of its
//     length: the margin covers it more than 100 times. The price of the uniform offset (the
//     largest bulge of any edge, applied to all): with k1 = -0.25 the cone reaches up to 0.93 px
//     beyond the footprints (tests/shared/pipeline/test_cone_hull.cpp); without distortion it is
//     exact.
//  4. Polytope, in the world frame: side planes through the focal point and consecutive corner
//     rays, a near plane z = z_near and a far plane z = z_far (camera frame); vertices: the corner
//     rays at z_near (first n) and at z_far (next n), in the polygon's order. 2n vertices, n + 2
//     planes for n polygon corners (n <= max_hull_vertices + 4).
//
// Near plane: depth-detected objects start at range start = max(0, min over the object's pixels
// i of (range_i - margin_i)) (pixel_start_range(), cone_start_of()); every point of the cone's
// rays with range >= start has camera z >= start x min over the polygon of the ray's z per
// metre, which is attained at a corner (|n|^2 is convex): z_near = start x that minimum, at least
// near_m. This uses one number per object (its minimum start), so the camera, the gateway from
// level-2 pixels and level-3 points (each with its amplitude, PROTOCOL.md 5.3) get the same
// cone, and reduce_to_silhouette()'s corner pixels (object_summary.hpp) one no shorter.
// The margin (SurfaceMargin) covers the sensor's range noise at each pixel: margin_i =
// max(surface_margin_m, k sigma_i), sigma_i the pixel's range noise as B.a computes it
// (range_noise.hpp: 5 mm / amplitude), at most kMaxSurfaceMarginM as B.a's tolerance; without an
// amplitude image the fixed sigma (5 mm: the floor wins). Every pixel's true surface then lies
// behind the cone's start unless its own noise exceeds k sigma_i, whatever the other pixels of
// its piece measured; with the fixed 5 cm alone it did not on 31 % of pmd1's interior object
// pixels on the demo (far, dark: the true surface up to 0.58 m in front of range - 5 cm), and
// only the minimum over each piece's pixels (biased low) kept the cones whole there
// (tests/shared/pipeline/test_cone_margin_sim.cpp, which also checks that the simulator's noise
// is this model: (range - truth) / sigma has mean 0, sd 1.0). k = kSurfaceMarginKSigma = 5, as
// B.a: what can fail is the one pixel nearest the truth of a piece, some 7 pieces per PMD frame
// against B.a's 5,000 robot pixels, so 5 sigma (one-sided tail 2.9e-7) makes a piece starting
// behind its nearest pixel's surface rarer than one frame in 10^5; a smaller k would match B.a's
// per-frame rate (k = 3.5: one in 700) but B.a's failure is the safe side (a robot pixel left
// unknown) and this one is not. The price (demo, all 200 frames, pmd1 / pmd2): pieces start
// 0.51 / 0.22 m earlier (mean; k = 4: 0.40 / 0.17, k = 3: 0.28 / 0.12), the distance from the
// robot to the closest detected object drops from 0.39 to 0.25 m / 0.19 to 0.15 m mean; the
// level-5 distance of a single PMD camera is 0 before and after (its unseen space reaches the
// robot). The floor covers what the noise model does not (mixed pixels, systematic error). The
// cap: at the PMD's confidence threshold (amplitude 0.03, hal/sim PmdNoise::min_amplitude) 5 sigma
// is 0.83 m, so 1 m binds only below amplitude 0.025, which the sensor flags invalid. A valid pixel
// beside an invalid one may hold part of a surface the sensor could not measure, in front of its
// own range: the unseen regions are therefore grown by a pixel (unseen_mask.hpp).
// Colour objects and unseen regions: start 0, z_near = near_m (the whole cone).
// Far plane: the largest camera z of the monitored volume's 8 corners, at most far_m (points
// beyond the box do not matter; for a range-limited sensor the plane stays at far_m: a superset).
// An object wholly beyond the volume gets z_far = z_near (a flat cone: nothing in the volume).
//
// Bad input (a pixel outside the image, a non-finite point, an odd point count, no pixels) gives
// the safe state: the cone of the whole image (everything this camera could see counts as
// occupied), with status kBadInput. Space outside the view volume is unseen_space.hpp's.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/hull2d.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"
#include "shared/pipeline/range_noise.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::pipeline {

inline constexpr double kDistortionSampleSpacingPx = 2.0;
inline constexpr double kDistortionMarginPx = 0.25;

// Polytope capacity a cone needs for silhouettes of up to max_hull_vertices corners.
constexpr std::size_t cone_vertex_capacity(int max_hull_vertices) {
  return 2 * (static_cast<std::size_t>(max_hull_vertices) + 4);
}
constexpr std::size_t cone_plane_capacity(int max_hull_vertices) {
  return static_cast<std::size_t>(max_hull_vertices) + 6;
}

inline constexpr float kSurfaceMarginKSigma = 5.0f;  // k (near plane, above)
inline constexpr float kMaxSurfaceMarginM = 1.0f;    // RobotClassifyParams::max_tolerance_m

// How far in front of a depth pixel's measured range its object's true surface may lie (near
// plane, above). The camera and the gateway use the defaults with min_m from
// PipelineSettings::surface_margin_m.
struct SurfaceMargin {
  float min_m = 0.05f;  // floor (PipelineSettings::surface_margin_m)
  float k_sigma = kSurfaceMarginKSigma;
  float sigma_at_unit_amplitude_m = kPmdSigmaAtUnitAmplitudeM;
  float max_m = kMaxSurfaceMarginM;  // cap (a floor above it wins)
  // Margin of a pixel with normalised amplitude `amplitude`: k sigma within [min_m, max(min_m,
  // max_m)] (range_noise.hpp's noise_tolerance(): an unusable amplitude, <= 0 or NaN, gives the
  // cap); +infinity (the whole ray) when a member is negative or not finite. O(1).
  float at(float amplitude) const;
  // Without an amplitude image: the fixed sigma's margin, at(1). O(1).
  float fixed() const { return at(1.0f); }
};

// One pixel's contribution to its cone's start: range - margin (negative when the margin
// exceeds the range); 0 when the range is unusable (not finite or <= 0: unknown depth, the whole
// ray) or the margin is not finite or negative. A cone starts at cone_start_of(the minimum over
// its pixels). O(1).
double pixel_start_range(float range_m, double margin_m);
// Range (metres) at which a cone starts, from the minimum of its pixels' pixel_start_range():
// that minimum when positive and finite, else 0 (the whole cone). O(1).
double cone_start_of(double min_pixel_start_m);

// Range at which a cone starts for one margin on every pixel: depth-detected objects max(0,
// min_range - margin); 0 (the whole cone) when min_range is not finite (no range known) or not
// measured.
double cone_start_range(float min_range_m, double surface_margin_m);

enum class ConeStatus : std::uint8_t {
  kOk,
  kBoxSilhouette,  // more than max_hull_vertices corners: the bounding box's (superset; flag it)
  kBadInput,       // out = the whole image's cone (safe state); the input is corrupt
  kNoCapacity,     // out too small for this cone: the whole image's cone, or empty if even that
                   // does not fit (a caller error: size out with cone_*_capacity)
};

struct ConeResult {
  ConeStatus status = ConeStatus::kBadInput;
  std::uint32_t corners = 0;  // polygon corners n: 2n vertices, n + 2 planes
  double z_near = 0.0;        // camera frame
  double z_far = 0.0;
  bool ok() const { return status == ConeStatus::kOk || status == ConeStatus::kBoxSilhouette; }
};

class ConeHullBuilder {
 public:
  // Sizes the scratch for silhouettes of up to max_hull_vertices corners and pixel lists of any
  // length (start-up: allocates O(max_hull_vertices + image height + perimeter samples)), and
  // builds the whole-image cone (the safe state). Throws std::invalid_argument for invalid
  // intrinsics, near_m <= 0, far_m <= near_m or not finite, a non-finite pose, an empty or
  // non-finite monitored volume, max_hull_vertices < 4, or a camera model that gives no ray for
  // the image corners.
  ConeHullBuilder(const cam::CameraModel& camera, const geo::Aabb& monitored_volume,
                  int max_hull_vertices);

  // A.d on the camera: the cone of the pixels `silhouette` (A.b's silhouette corners; any pixel
  // set works, its convex hull is taken), starting at range start_range_m (cone_start_range()).
  // More than max_hull_vertices pixels: their bounding box (kBoxSilhouette). Empty input or a
  // pixel outside the image: kBadInput. O(corners log corners) without distortion; with it
  // O(corners x perimeter / spacing). No heap.
  ConeResult build(std::span<const geo::Pixel> silhouette, double start_range_m,
                   geo::Polytope& out);

  // Gateway, level 2: the cone of an object's pixel list. measured: a depth camera's detected
  // object (the cone starts at the minimum over its pixels of range - margin.at(amplitude);
  // amplitude empty: margin.fixed()); otherwise the whole cone. Same polytope as build() with the
  // object's silhouette and cone_start_of() its ObjectSummary::min_start_m. amplitude neither
  // empty nor one per pixel: kBadInput. O(pixels + image height), no heap.
  ConeResult build_from_pixels(std::span<const wire::PixelSample> pixels,
                               std::span<const float> amplitude, bool measured,
                               const SurfaceMargin& margin, geo::Polytope& out);
  // The same with one margin for every pixel (min range - surface_margin_m).
  ConeResult build_from_pixels(std::span<const wire::PixelSample> pixels, bool measured,
                               double surface_margin_m, geo::Polytope& out);

  // Gateway, level 3: the cone of an object's point pairs as lift.hpp writes them (per pixel
  // near/measured point, far point), amplitude one per pair (or empty). The pixel is the far
  // point projected and rounded, the range |first point - focal point| (rounded to float). Same
  // polytope as build_from_pixels() (to float rounding of the points). An odd count, a
  // non-finite point or one that projects outside the image, an amplitude count other than 0 or
  // the pairs': kBadInput. O(points + image height), no heap.
  ConeResult build_from_points(std::span<const wire::Point3f> points,
                               std::span<const float> amplitude, bool measured,
                               const SurfaceMargin& margin, geo::Polytope& out);
  ConeResult build_from_points(std::span<const wire::Point3f> points, bool measured,
                               double surface_margin_m, geo::Polytope& out);

  const cam::CameraModel& camera() const { return camera_; }
  int max_hull_vertices() const { return max_corners_; }
  double z_far() const { return z_far_; }  // far plane of every cone (camera z)
  bool distorted() const { return distorted_; }
  // The safe state: the cone of every pixel of the image, from near_m to z_far().
  const geo::Polytope& image_cone() const { return image_cone_; }

 private:
  struct Row {
    std::int32_t lo, hi;
  };
  // Silhouette corners of the pixels collected in rows_ (y0..y1) into corners_; false: none.
  bool silhouette_from_rows(int y0, int y1, std::size_t& count, bool& box);
  ConeResult build_polygon(std::span<const geo::Pixel> corners, double start_range_m,
                           geo::Polytope& out);
  // The two gateway paths; amplitude empty: fixed_margin_m on every pixel.
  ConeResult pixels_cone(std::span<const wire::PixelSample> pixels,
                         std::span<const float> amplitude, bool measured,
                         const SurfaceMargin& margin, double fixed_margin_m, geo::Polytope& out);
  ConeResult points_cone(std::span<const wire::Point3f> points, std::span<const float> amplitude,
                         bool measured, const SurfaceMargin& margin, double fixed_margin_m,
                         geo::Polytope& out);
  ConeResult safe_state(ConeStatus status, geo::Polytope& out) const;
  // Footprint polygon (doubled pixel coordinates) -> convex polygon of normalised rays in poly_.
  std::size_t map_polygon(std::span<const geo::Pixel> doubled);

  cam::CameraModel camera_;
  geo::Aabb volume_;
  int max_corners_ = 0;
  double z_far_ = 0.0;
  bool distorted_ = false;
  std::vector<geo::Pixel> expand_in_;   // 4 per corner
  std::vector<geo::Pixel> expand_out_;  // footprint polygon (doubled coordinates)
  std::vector<geo::Pixel> corners_;     // silhouette corners from rows_
  std::vector<geo::Pixel> row_points_;  // row extremes for hull2d
  std::vector<Row> rows_;               // per image row: leftmost, rightmost pixel
  std::vector<geo::Vec2> mapped_;       // mapped footprint corners
  std::vector<geo::Vec2> poly_;         // final normalised polygon
  std::vector<geo::Vec2> samples_;      // distortion: mapped edge samples
  std::vector<std::uint32_t> order_;    // distortion: sort order for the float hull
  geo::FixedPolytope<8, 6> image_cone_;
};

// Level 4: the hull's vertices as the wire carries them (all 2n, near ring then far ring).
// Returns the count written, 0 when out is too small. O(vertices).
std::size_t write_vertices(const geo::Polytope& hull, std::span<wire::Point3f> out);

}  // namespace vigil::pipeline
