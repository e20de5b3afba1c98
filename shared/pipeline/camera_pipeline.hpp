#pragma once
// The per-camera pipeline of the paper (section III.B), cut after the step its distributed
// processing level names (Table I). One body of code for camera and gateway: the level moves the
// cut, it never selects another implementation.
//
//   level 0  raw image                      (nothing computed)
//   level 1  A.a segmentation image         (+ range, depth cameras)
//   level 2  A.b object pixels              (detected objects, and unseen regions of depth
//                                            cameras: rays with invalid depth)
//   level 3  A.c object points              (per pixel: near and far point of its ray)
//   level 4  A.d hull vertices              (the cone hull of each object)
//   level 5  B.a + C.a/C.b minimum distance (robot virtual detection, safety zone, distance to
//                                            every unknown object and to the space this camera
//                                            cannot see, outside the guarded volumes; with the
//                                            closest points)
//
// Start-up (constructor, learn(), finish_learning()) allocates everything from the capacities;
// configure() and process() never allocate. Not thread-safe: one pipeline thread owns it.
#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"
#include "shared/pipeline/colour_background.hpp"
#include "shared/pipeline/depth_background.hpp"
#include "shared/pipeline/image.hpp"
#include "shared/robot/kinematic_model.hpp"
#include "shared/wire/payload_common.hpp"
#include "shared/wire/payload_status.hpp"

namespace vigil::pipeline {

// Fixed capacities (from the board description).
struct PipelineCapacity {
  int max_objects = 32;              // detected objects per image (A.b; the last takes overflow)
  int max_unseen_objects = 16;       // unseen regions per image (depth: invalid-ray components)
  int max_pixels_per_object = 4096;  // pixel list of one object (levels 2, 3)
  int max_hull_vertices = 64;        // silhouette corners of one object (A.d)
  // A.d builds one cone per object and image tile of this many pixels square, so that a large
  // or non-convex region (a person's outline, invalid rays wrapping around the robot) is not
  // replaced by one convex hull that covers what lies between its parts. 0: one cone per object.
  int cone_tile_px = 32;
};

// Run-time settings (the gateway's configuration message maps onto these; wire::Configuration).
struct PipelineSettings {
  int level = 5;                      // 0..5
  float depth_k_sigma = 4.0f;         // A.a depth: noise multiples in front of the background
  float depth_min_margin_m = 0.03f;   // A.a depth: ... and at least this much
  float colour_min_margin_dn = 6.0f;  // A.a colour: difference threshold floor
  int min_object_pixels = 1;          // A.b: smaller components are noise
  float surface_margin_m = 0.05f;     // A.d depth: floor of the per-pixel margin by which a cone
                                      // starts before the measured surface (cone_hull.hpp)
  float safety_margin_m = 0.0f;       // C.a: added to the robot's collision primitives
  std::uint64_t max_robot_state_age_ns = 200'000'000;  // older robot state is stale (level 5)
};

// Robot configuration the gateway sent (or, standalone in simulation, the scenario's).
struct RobotJoints {
  std::uint32_t sequence = wire::kNoRobotState;
  std::uint64_t measured_ns = 0;
  int dof = 0;
  std::array<double, robot::kMaxJoints> q{};
};

struct FrameMeta {
  std::uint32_t frame_number = 0;
  std::uint64_t capture_ns = 0;
  bool corrupt = false;  // hal frame_flag::kCorrupt: every pixel is treated as invalid
  // The capture stamp is not on the gateway's time base (no time reference yet): the frame
  // carries frame_flag::kNotSynchronised, and the gateway does not use it.
  bool unsynchronised = false;
};

// Stage times of the last process() call (steady clock), nanoseconds; 0 for skipped stages.
enum class Stage : std::uint8_t {
  kSegment,
  kLabel,
  kLift,
  kHull,
  kVirtualRobot,
  kDistance,
  kCount
};
inline constexpr const char* kStageNames[] = {"A.a segment", "A.b label", "A.c lift",
                                              "A.d hull",    "B.a robot", "C.b distance"};

struct FrameResult {
  bool ok = false;       // false: frame rejected (wrong shape); nothing below is meaningful
  int level = 0;         // the level this frame was processed at
  wire::FrameInfo info;  // frame number, robot state sequence, frame_flag bits, camera kind
  // Level >= 1: the segmentation image (kBackground / kForeground / kInvalid per pixel).
  ImageView<const std::uint8_t> classes;
  // Levels 2..4: the objects (entries: count, kind kDetected / kUnseen, flags kMerged), their
  // elements concatenated in object order, as the wire payloads of PROTOCOL.md 5.3 want them.
  std::span<const wire::ObjectEntry> objects;
  std::span<const wire::PixelSample> pixels;  // level 2
  // Levels 2, 3, depth frames with an amplitude image: the amplitude of each pixel sample (same
  // order; unseen-region pixels 0, unusable amplitudes 0: robot_render's "no usable amplitude");
  // empty otherwise.
  std::span<const float> amplitude;
  std::span<const wire::Point3f> points;         // level 3 (2 per pixel: near, far)
  std::span<const wire::Point3f> hull_vertices;  // level 4
  std::span<const geo::Polytope* const> hulls;   // levels 4, 5: one per object, same order
  // Level 5.
  wire::MinimumDistance distance;
  std::array<std::uint64_t, static_cast<std::size_t>(Stage::kCount)> stage_ns{};
};

// The camera's occupancy of the last frame (gateway completion, issue 4): every hull the frame
// produced with its kind, then the pieces of the monitored volume outside the view volume
// (unseen_space.hpp, kind kUnseen) and, depth cameras after finish_learning(), the blind-layer
// pieces behind the foreground thresholds (blind_layer.hpp, kind kUnseen; merged into bigger
// pieces: every occupancy is flagged kCapacityOverflow).
// After complete() (and process() at level 5): detected objects (kDetected), unseen regions
// (kUnseen), the robot's shadow cones (kRobot: B.a ran when info.robot_state_sequence !=
// kNoRobotState), outside pieces. After process() at level 4: the same (B.a ran when the camera
// held a fresh robot state; without one the robot is among the kDetected hulls). Otherwise
// (levels 0..3, a rejected frame, level 5 without a robot state) ok is false and both spans are
// empty. Spans valid until the next call.
struct Occupancy {
  bool ok = false;
  wire::FrameInfo info;  // flags: kDegraded, kCapacityOverflow, kRobotStateStale
  std::span<const geo::Polytope* const> hulls;
  std::span<const wire::ObjectKind> kinds;  // same length and order as hulls
  std::size_t outside_first = 0;            // hulls[outside_first..]: the static unseen pieces
};

struct PipelineCounters {
  std::uint64_t frames = 0;
  std::uint64_t rejected_frames = 0;
  std::uint64_t corrupt_frames = 0;
  std::uint64_t overflow_frames = 0;     // frames with any capacity overflow (flagged)
  std::uint64_t stale_robot_frames = 0;  // level 5 without a fresh robot state
};

class CameraPipeline {
 public:
  // guarded_volumes: the workcell's (guarded_distance.hpp); level 5 does not count occupied
  // space inside them, as the gateway's fusion does not. Throws std::invalid_argument for
  // invalid camera intrinsics, an empty monitored volume, capacities below their minimum,
  // invalid settings, or a bad guarded volume.
  CameraPipeline(const cam::CameraModel& camera, const robot::KinematicModel& robot,
                 const geo::Aabb& monitored_volume, const PipelineCapacity& capacity,
                 const PipelineSettings& settings, std::span<const geo::Aabb> guarded_volumes = {});
  ~CameraPipeline();
  CameraPipeline(const CameraPipeline&) = delete;
  CameraPipeline& operator=(const CameraPipeline&) = delete;

  // Background learning at start-up (allocates): frames of the empty cell until
  // learning_done(), then finish_learning(). Throws std::invalid_argument for a frame of the
  // wrong kind or shape; finish_learning() throws std::logic_error before any frame.
  int learning_frames() const;
  void learn(const DepthFrame& frame);
  void learn(const BayerFrame& frame);
  bool learning_done() const;
  void finish_learning();

  // Applies new settings without allocating (thresholds are recomputed in place). Returns
  // false and keeps the old settings when a value is out of range.
  bool configure(const PipelineSettings& settings);
  const PipelineSettings& settings() const;

  // One frame, through the steps of settings().level. `robot` is the newest robot state (null:
  // none). Level 5 without a robot state no older than max_robot_state_age_ns (against
  // meta.capture_ns) reports distance 0 with frame_flag::kRobotStateStale: the robot's place is
  // unknown, so nothing is known to be safe. The result and its spans stay valid until the next
  // call. No heap.
  const FrameResult& process(const DepthFrame& frame, const FrameMeta& meta,
                             const RobotJoints* robot);
  const FrameResult& process(const BayerFrame& frame, const FrameMeta& meta,
                             const RobotJoints* robot);

  // Gateway completion (issue 4): the steps a camera's level left, with this very code. The
  // level in settings() is ignored: A.b, A.d and B.a (at `robot`, the state nearest the capture
  // time; null, of the wrong dof, or older than max_robot_state_age_ns against meta.capture_ns:
  // B.a is skipped, the robot's pixels stay unknown objects, frame_flag::kRobotStateStale) are
  // run, then the outside pieces are added; C.b is not (distance stays 0). The result's hulls
  // and occupancy() hold the hulls with their kinds; the result's level is 5.
  //  - From a segmentation image (levels 1..3): classes holds kBackground / kForeground /
  //    kInvalid (any other value is read as kInvalid: unseen, the safe side); depth cameras give
  //    the range of every pixel (what a level-1 payload carries; 0 or non-finite: unknown),
  //    colour cameras an empty range view. Depth cameras give the amplitude image the camera's
  //    payload carried (B.a then uses it exactly as process() does), or an empty view (none:
  //    B.a's fixed-sigma tolerance, as process() on a frame without amplitude). A wrong shape
  //    rejects the frame (ok false).
  //  - From a frame (level 0): A.a with the background learned here first (process() rules; the
  //    frame's amplitude feeds A.a's amplitude cue and B.a, as at the camera).
  // No heap. Throws std::logic_error for a frame before finish_learning(), std::invalid_argument
  // for a frame of the other camera kind (as process()).
  const FrameResult& complete(ImageView<const std::uint8_t> classes, ImageView<const float> range,
                              ImageView<const float> amplitude, const FrameMeta& meta,
                              const RobotJoints* robot);
  const FrameResult& complete(ImageView<const std::uint8_t> classes, ImageView<const float> range,
                              const FrameMeta& meta, const RobotJoints* robot);
  const FrameResult& complete(const DepthFrame& frame, const FrameMeta& meta,
                              const RobotJoints* robot);
  const FrameResult& complete(const BayerFrame& frame, const FrameMeta& meta,
                              const RobotJoints* robot);
  // Foreground thresholds (PROTOCOL.md 5.9, issue 4: the gateway needs them to know what a depth
  // camera's segmentation cannot see). Camera: the own thresholds (empty for a colour camera or
  // before finish_learning()) and their generation, 1..255 (+1 whenever they change:
  // finish_learning(), configure() with a new noise factor or margin; 0 before), which every
  // depth frame names in its info (FrameInfo::thresholds).
  std::span<const float> foreground_thresholds() const;
  std::uint8_t thresholds_generation() const;
  // Gateway: builds the blind layer from a camera's thresholds (one per pixel), for complete()
  // from that camera's segmentation images and for its level-4/5 virtual part (no heap; the
  // blind layer's update(), about 1.4 ms for a PMD). false (nothing changed) for a colour camera
  // or a wrong count. forget_thresholds() drops adopted ones (no blind pieces then, the caller
  // refuses such frames: camera_completer.hpp). complete() from a frame (level 0) rebuilds the
  // blind layer from the gateway's own thresholds first when they are not in use.
  bool adopt_thresholds(std::span<const float> threshold);
  void forget_thresholds();
  bool has_adopted_thresholds() const;

  // The robot's virtual detection alone (gateway: the virtual part of a level-4 or level-5
  // camera, whose images it does not see): complete() of an image with nothing in it (empty:
  // every pixel kBackground; depth: range all 0), except that each robot part's cone is its whole
  // cone from the camera. A camera's own robot cones start where its measurements say (up to
  // B.a's tolerance in front of the robot, or at the camera: robot_render.hpp), which the gateway
  // cannot know: the whole cone holds them. No heap.
  const FrameResult& complete_virtual(ImageView<const std::uint8_t> empty,
                                      ImageView<const float> range, const FrameMeta& meta,
                                      const RobotJoints* robot);

  // The occupancy of the last process() / complete() call (see Occupancy).
  const Occupancy& occupancy() const;
  bool background_learned() const;  // finish_learning() has run

  const cam::CameraModel& camera() const;
  const PipelineCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vigil::pipeline
