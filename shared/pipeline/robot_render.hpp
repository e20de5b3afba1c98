#pragma once
// B.a virtual robot detection (paper III.B, B.a): the robot's collision primitives at the current
// configuration rendered into an empty depth image of one camera, and the segmentation's
// foreground / invalid pixels that the robot explains re-labelled kRobot.
//
// Rendering: per pixel the radial range of the first hit of the pixel-centre ray with any
// primitive (capsule, sphere, box), each grown as below; +inf where none is hit. Each primitive
// is tested only on the pixels of its projected row spans: a convex polygon in the normalised
// image plane contains its projection (a sphere: the octagon of its tangent lines in 8
// directions; a capsule: the hull of its end spheres' octagons; a box: the hull of its
// projected corners), and per pixel row the polygon's extent within the row's band of ray
// directions selects the columns whose rays can lie in it (per-row / per-column extents of the
// pixel rays, so it holds for any lens distortion; intervals padded against rounding). A
// primitive reaching behind the camera plane is tested everywhere. On the slanted links of an
// arm this tests a quarter fewer pixels than the bounding rectangles did (PMD benchmark, robot
// and six objects: 13.3k instead of 17.4k ray tests for 6.3k robot pixels; the rest is where
// links overlap). Primitives are drawn front to back by their nearest possible range, and a
// pixel already nearer than that skips the ray test.
//
// Footprint: a pixel integrates its whole footprint, not its centre ray (a time-of-flight pixel
// that straddles the robot's edge mixes robot and background: a "flying pixel"; a colour
// segmentation marks the 2x2 Bayer quad). So that such pixels are explained by the robot and not
// reported as unknown, each primitive is grown by inflate_m plus R sin(cover angle), R its
// farthest range from the focal point: then every pixel whose centre ray passes within the cover
// angle of a ray that hits the (inflated) primitive is rendered, at a range no farther than the
// nearest robot surface within that angle (the grown primitive contains the ball of radius
// t sin(angle) around every point at range t <= R). The cover angle is cover_px pixel pitches,
// the pitch being the largest angle between a pixel's centre ray and its footprint corners over
// the image, divided by sqrt(1/2); the default (half the pixel diagonal) covers each footprint.
// This grows the silhouette by exact ray tests instead of dilating an image: the range that
// classify() compares stays the nearest robot surface over the footprint, which a 3x3 minimum
// filter would only approximate. A box is grown by adding the growth to its half extents (a
// superset of the rounded box; conservative for coverage).
//
// Choice of cover, measured on the demo (test_robot_render_sim.cpp, release, all 200 frames per
// camera): every truth-robot pixel is rendered at any cover; with the centre rays alone (cover 0)
// truth-robot pixels stay unknown in 20 % of pmd1's frames (flying pixels where one link passes
// in front of another), with the footprint (0.71 px) in none. The segmentation grows the mask
// beyond the footprint (3x3 closing; colour: 2x2 Bayer quads), and what the cover leaves of that
// fringe is unknown foreground touching the robot, i.e. distance ~0 at level 5: at 0.71 px a
// third of the PMD frames and every colour frame have such a fringe; at recommended_cover_px()
// (depth 2.12, colour 3.54 px) 94 / 92 % of the PMD frames and 100 % of the colour frames have
// none, and what remains on PMD is the segmentation's own noise false positives near the robot.
//
// Classification (depth): a foreground pixel is kRobot when its measured range is not in front
// of the rendered robot range by more than the tolerance (it sees the robot's surface, or
// something behind it: the robot's shadow); an invalid pixel is kRobot where the robot is
// rendered (its own dark or specular surface returns no range; or what hides behind it). A
// foreground pixel clearly in front of the robot stays kForeground: an unknown object. Colour
// (no range): every foreground or invalid pixel where the robot is rendered is kRobot; the
// paper's known-object suppression. What this can hide is (a) an object in the robot's shadow
// (principle 2 of ARCHITECTURE.md: the robot's shadow cones, built by the glue from the kRobot
// mask, are fused at the gateway like detected objects, and the gateway's plausibility check
// handles level 5), (b) for depth an object within the tolerance (along the ray) of the grown
// robot surface, i.e. within inflate + growth + tolerance of the robot, and (c) for colour an
// object in front of the robot: no range can tell it apart; fusion with the other cameras does.
// So that (b) and (d) below lie in this camera's shadow cone, the pipeline starts a robot part's
// cone at its pixels' measured ranges less their margin, and at the camera when one of them was
// invalid (camera_pipeline.cpp, robot_min_start()), not at the rendered surface.
// Invalid pixels, why the grown silhouette: the robot's own invalid returns are its mixed
// pixels at its depth edge (footprint straddling robot and background: within 0.71 px of the
// outline) and its dark or specular surfaces (inside it). The depth cover (2.12 px) reaches one
// diagonal pixel step beyond the footprint, so an invalid pixel 8-adjacent to one whose
// footprint touches the robot is the robot's too: at most one pixel beyond what the robot can
// explain, the same ring unseen_mask grows the other way (it does not grow into kRobot pixels).
// Left unseen, these rays passed within a pixel of the robot, and two depth cameras' such rays
// crossing at the robot's surface were unknown fused space touching it (gateway/fusion/FUSION.md).
// Residual risk, (d): a dark object (no return) within one pixel of the robot's outline, or in
// front of it inside its silhouette, is counted as robot by this camera; it lies in the fused
// robot shadow, whose volume the gateway reports each cycle, or another camera detects it.
// The robot's virtual detection proper (the paper's "generated object") is the rendered
// silhouette, finite robot_range, whatever the segmentation saw.
#include <cstdint>
#include <limits>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/types.hpp"
#include "shared/pipeline/image.hpp"
#include "shared/pipeline/mask_morphology.hpp"
#include "shared/pipeline/range_noise.hpp"
#include "shared/robot/kinematic_model.hpp"

namespace vigil::pipeline {

inline constexpr std::uint16_t kNoRobotPrimitive = 0xFFFF;  // robot_primitive: nothing hit
inline constexpr double kPixelHalfDiagonal = 0.70711;       // sqrt(1/2), rounded up
inline constexpr double kMaxCoverPx = 8.0;

// The cover that absorbs what the segmentation adds around the robot, so that it is not reported
// as unknown objects touching the robot: the pixel footprint (kPixelHalfDiagonal), plus one
// diagonal pixel step (sqrt 2) for each 3x3 growth of the mask: the closing (a pixel it adds is
// within one such step of foreground), each of the dilate_px dilations, and for a colour camera
// the 2x2 Bayer quads (a quad is foreground when one of its sites differs). Opening only removes.
// Defaults: depth 2.12 px, colour 3.54 px (figures above). At most kMaxCoverPx.
double recommended_cover_px(cam::SensorType type, const MorphologyOptions& morphology);

struct RobotRenderStats {
  // False when anything was rejected: a wrong image shape (nothing written), a geometry count
  // outside 0..kMaxPrimitives or a negative / non-finite inflate_m (robot_range all +inf: nothing
  // is explained by the robot, the conservative reading), or invalid primitives (skipped: the
  // others are rendered). The glue flags such a frame degraded.
  bool ok = false;
  int primitives = 0;               // primitives rendered
  int invalid_primitives = 0;       // non-finite geometry, negative size, non-orthonormal box pose
  int full_image_primitives = 0;    // reaching behind the camera plane: tested on every pixel
  std::uint64_t pixels_tested = 0;  // pixels of the primitives' row spans (ray tests at most)
  std::uint32_t robot_pixels = 0;   // pixels with a finite robot range
};

// Bounds of a primitive's central projection onto the camera's normalised image plane (x/z, y/z
// in the camera frame). Internal to RobotRenderer.
struct UvBounds {
  enum State : std::uint8_t { kBounded, kEmpty, kFull };  // kFull: reaches behind the camera
  State state = kBounded;
  double u0 = std::numeric_limits<double>::infinity(), u1 = -u0;
  double v0 = std::numeric_limits<double>::infinity(), v1 = -v0;
};

class RobotRenderer {
 public:
  // Precomputes the unit world ray of every pixel centre, the per-row / per-column extent of the
  // rays in the normalised image plane, and the pixel pitch angle (start-up: allocates 24 bytes
  // per pixel). cover_px: growth of the silhouette in pixel pitches (see above), 0..kMaxCoverPx.
  // Throws std::invalid_argument for invalid intrinsics, a pixel the model gives no finite ray
  // for, or cover_px out of range.
  explicit RobotRenderer(const cam::CameraModel& camera, double cover_px = kPixelHalfDiagonal);

  // Renders g into robot_range (width x height of the camera; +inf where no primitive is hit)
  // and, when robot_primitive is not empty, the index of the primitive hit (kNoRobotPrimitive
  // where none). Every primitive grows by inflate_m (metres, >= 0) plus the cover growth.
  // Deterministic, no heap. O(pixels + sum over primitives of their spans' pixels + rows x
  // (polygon corners + log columns) + columns).
  RobotRenderStats render(const robot::RobotGeometry& g, float inflate_m,
                          ImageView<float> robot_range,
                          ImageView<std::uint16_t> robot_primitive = {}) const;

  int width() const { return width_; }
  int height() const { return height_; }
  std::span<const geo::Vec3> rays() const { return rays_; }
  // Angle (rad) of one pixel pitch (see above) and of the silhouette's growth.
  double pixel_pitch_rad() const { return pitch_rad_; }
  double cover_rad() const { return cover_rad_; }

 private:
  struct Rect {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  };
  // Pixels whose centre ray lies in the bounds. O(width + height).
  Rect rect_of(const UvBounds& b) const;

  int width_ = 0;
  int height_ = 0;
  geo::Vec3 origin_ = geo::Vec3::Zero();
  geo::Pose world_to_camera_ = geo::Pose::Identity();
  double pitch_rad_ = 0.0;
  double cover_rad_ = 0.0;
  double sin_cover_ = 0.0;
  std::vector<geo::Vec3> rays_;  // unit world direction per pixel, row-major
  // Extent of x/z over each column and of y/z over each row of the pixel-centre rays (camera
  // frame): a ray in [u0, u1] x [v0, v1] belongs to a column whose extent meets [u0, u1] and to a
  // row whose extent meets [v0, v1].
  std::vector<double> col_u_lo_, col_u_hi_, row_v_lo_, row_v_hi_;
  bool cols_monotone_ = false;  // both column extents non-decreasing in x (binary search)
};

// Exact first hit along a ray from `origin` in the unit direction `dir`: the distance t >= 0 to
// the first surface point of the solid, +inf on a miss, 0 when the origin lies inside (closed)
// the solid. Degenerate sizes are allowed (zero radius: a segment or point; a zero extent: a
// flat box). O(1), no heap. Non-finite input gives +inf or NaN (the caller checks geometry).
double ray_sphere(const geo::Vec3& origin, const geo::Vec3& dir, const geo::Sphere& s);
double ray_capsule(const geo::Vec3& origin, const geo::Vec3& dir, const geo::Capsule& c);
double ray_box(const geo::Vec3& origin, const geo::Vec3& dir, const geo::Box& b);

struct RobotClassifyParams {
  // Depth: a foreground pixel is robot when range >= robot_range - tolerance, with tolerance =
  // max(min_tolerance_m, k_sigma * sigma) and sigma the range noise of the pixel: with an
  // amplitude image, sigma_at_unit_amplitude_m / amplitude (a time-of-flight camera's phase noise
  // falls with the returned amplitude: depth_background.hpp), else sigma_at_unit_amplitude_m
  // (range_noise.hpp's noise_tolerance(), which A.d's cone start shares).
  // k_sigma 5, not the segmentation's 4: the robot covers some 5,000 pixels of a PMD frame, and
  // at 4 sigma (one-sided tail 3.2e-5) one frame in six would report a robot pixel unknown from
  // noise alone; at 5 sigma (2.9e-7) one in 700. An object less than this in front of the robot
  // along a ray cannot be told from the robot's own noisy surface there anyway.
  float k_sigma = 5.0f;
  float min_tolerance_m = 0.03f;
  float sigma_at_unit_amplitude_m = kPmdSigmaAtUnitAmplitudeM;  // range_noise.hpp
  float max_tolerance_m = 1.0f;  // cap (a near-zero amplitude would give any range)
};

struct RobotClassifyStats {
  bool ok = false;                     // false: shapes differ or params invalid (classes unchanged)
  std::uint32_t robot = 0;             // pixels now kRobot
  std::uint32_t robot_foreground = 0;  // of which were foreground
  std::uint32_t robot_invalid = 0;     // of which were invalid
  std::uint32_t unknown = 0;           // foreground pixels left kForeground (unknown objects)
  std::uint32_t in_front_of_robot = 0;  // of which inside the rendered robot, in front of it
  std::uint32_t invalid = 0;            // invalid pixels left kInvalid (unseen space)
};

// Re-labels the pixels of a depth camera's segmentation image that the rendered robot explains
// (see the file comment). range: the range the segmentation compared (frame or filtered);
// amplitude: the frame's amplitude image, or empty (then the fixed sigma). robot_mask, when not
// empty: receives 1 where the robot is rendered (finite robot_range), 0 elsewhere (the virtual
// detection's silhouette). All images of one size. Idempotent on kRobot pixels (they are counted
// again). Only the rendered span of each row is visited; the counts of the other pixels come
// from a pass over the classes 8 at a time: O(pixels / 4 + rendered spans), no heap.
RobotClassifyStats classify_robot_depth(ImageView<std::uint8_t> classes,
                                        ImageView<const float> range,
                                        ImageView<const float> amplitude,
                                        ImageView<const float> robot_range,
                                        const RobotClassifyParams& params = {},
                                        ImageView<std::uint8_t> robot_mask = {});

// The same for a colour camera: foreground and invalid pixels where the robot is rendered
// become kRobot; robot_mask as above. O(pixels / 4 + rendered spans), no heap.
RobotClassifyStats classify_robot_colour(ImageView<std::uint8_t> classes,
                                         ImageView<const float> robot_range,
                                         ImageView<std::uint8_t> robot_mask = {});

}  // namespace vigil::pipeline
