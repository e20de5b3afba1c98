#pragma once
// Gateway completion (issue 4, "Fusion and distance"): per camera, the per-image steps the
// camera's processing level left (paper Table I), run with the very shared/pipeline code the
// camera runs, ending in the camera's occupancy (gateway/fusion/occupancy.hpp).
//
//   level 0 raw image        A.a here (background learned here, see below), then A.b..B.a
//   level 1 segmentation     A.b..B.a from the segmentation image (+ range and amplitude,
//                            depth cameras)
//   level 2 object pixels    the segmentation image rebuilt from the pixels, then as level 1
//   level 3 object points    each pixel recovered from its points, then as level 2
//   level 4 hull vertices    each hull rebuilt (hull3d); B.a here: a hull counts as the robot's
//                            shadow only when provably inside a rendered shadow cone, and only
//                            a robot part of the camera's or, without its B.a, a colour
//                            camera's detected hull (level 4 robot rule below)
//   level 5 minimum distance only the virtual part: robot shadow cones and outside pieces, for
//                            the plausibility check of ARCHITECTURE.md principle 2
//
// B.a always runs here, at the robot state the caller picks (nearest the capture time): the
// cameras run it only at levels 4 and 5.
//
// Rebuilding the segmentation image (levels 2, 3): unseen-object pixels become kInvalid, then
// detected-object pixels kForeground with their range (a pixel in both, the camera's grown ring
// around invalid rays, is the detected pixel it was at the camera; the gateway grows the invalid
// rays again, a superset of the camera's unseen regions). An object flagged kMerged may carry only
// its silhouette corners (object_summary.hpp's reduction): its silhouette is filled (every pixel
// centre inside the convex hull of its pixels; unlisted pixels get the smallest range of the
// listed ones, which the camera sets so that the filled cone starts no later than its own
// (object_summary.hpp, reduced_range_m; the filled pixels have amplitude kNoAmplitude, the fixed
// margin), and never overwrite an invalid pixel), a superset of its pixels. So the gateway's
// pieces contain the camera's own level-4/5 pieces.
//
// Level 3: the pixel of a point pair is its far point projected and rounded (as
// ConeHullBuilder::build_from_points), its range |near point - focal point|; a detected pixel
// whose near point lies at its ray's entry into the watched space (within 1e-5 relative, the
// float rounding of the wire) may be one the camera lifted as a whole ray (no usable range): it
// gets range 0 (unknown depth, the whole ray): conservative for the rare true range there.
//
// Degraded frames: at levels 0 and 1 the camera flags a frame degraded when it was corrupt (its
// segmentation then set every pixel invalid, which a level-1 mask cannot carry) — and a colour
// camera at level 1 also for a clamped illumination gain, which the wire cannot tell apart: such
// a frame is completed with every ray unseen (conservative, and visible: degraded is set).
//
// Level 4 robot rule: the gateway renders the robot's shadow cones itself, as whole cones from
// the camera (CameraPipeline::complete_virtual(): a depth camera's own robot cones start where its
// measurements say, which the gateway cannot know). A robot-kind hull of the camera is
// kRobotShadow when every one of its vertices lies inside one such cone grown by
// shadow_tolerance_m (plane offsets); vertices span the hull (convex), so the hull lies in that
// cone grown by the tolerance. The tolerance absorbs the float rounding of the wire (some 1e-6 m
// at workcell scale) where a camera's robot piece and the gateway's rendered cone share a plane;
// it amounts to growing the robot by it (1 mm default, far below the renderer's cover growth). A
// detected hull is the camera's unknown object when the camera ran B.a (its frame names a robot
// state): kUnknown. Without a robot state the robot is among the camera's detected hulls. A
// colour camera's is kRobotShadow when it lies inside a cone (no range: a hull in front of the
// robot along its silhouette counts as its shadow, as at the camera's level 5, robot_render.hpp
// (c)). A depth camera's stays kUnknown: from a whole cone the gateway cannot tell the robot from
// a hand in front of it (a robot part's nearest surface bounds nothing for the rest of it: a link
// may reach a metre away), and a camera without a robot state is a degraded input anyway. An
// unseen-kind hull stays kUnseen.
// The robot's rendered shadow cones are in the occupancy as kRobotShadow pieces at every level,
// then the outside pieces, then the hulls of the payload (levels 4) in payload order.
//
// Level 0 background: learned only from raw images the caller hands to learn() — frames of the
// empty cell the service declares as such (commissioning; never during operation, so a person
// in the cell is never learned), frames flagged degraded refused. Until finish_learning(), a
// level-0 frame gives the safe state below (error kNotLearned).
//
// Amplitude (depth cameras): the payloads of levels 0..3 carry the PMD's amplitude when the
// camera has it (PROTOCOL.md 5.2, 5.3), and it is used exactly as the camera's process() uses
// it: level 0's A.a amplitude cue (the background is learned with it; training frames must all
// have it or all lack it), and B.a's per-pixel range noise at every level. A payload without
// amplitude (a camera or recording without it) is completed as the camera would process such a
// frame: range-only A.a, B.a's fixed sigma. Levels 2, 3: each listed pixel has its amplitude;
// a filled-in pixel of a reduced object gets kNoAmplitude (1: B.a's fixed-sigma tolerance, the
// narrowest, so such pixels are the last to be explained away as robot).
//
// Blind layer (depth cameras, PROTOCOL.md 5.9): a background pixel's ray is known free only in
// front of its foreground threshold; behind it lies the camera's blind layer (blind_layer.hpp),
// unseen space. Level 0: the gateway segments with its own learned thresholds and builds the
// layer from them. Levels 1..4: the camera segmented, so its thresholds are needed: the camera
// sends them (type 6, set_thresholds()) and every frame names their generation; a frame whose
// generation is 0 or not the kept one gets the safe state (kNoThresholds). Level 5: the blind
// pieces of the kept thresholds, if any, join the virtual part (more space in which another
// camera's detected object refutes this camera's distance: only ever more conservative).
//
// Safe state (bad payload, wrong camera kind, an unsynchronised capture stamp, shape mismatch,
// counts beyond capacity, level 0 before learning, depth levels 1..4 without their thresholds,
// level 5 without a robot state, a pool overflow): valid = false and one piece, the whole monitored
// volume as kUnseen, so a consumer that ignores `valid` still stays safe; last_error() says why,
// counters() count it.
//
// Memory: everything at construction (pipeline, wire buffers for the capacities, hull pool, 3D
// hull scratch); learn()/finish_learning() allocate (start-up). complete() never allocates.
// Not thread-safe: one thread owns a completer.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "gateway/fusion/occupancy.hpp"
#include "shared/camera/camera_model.hpp"
#include "shared/geometry/hull2d.hpp"
#include "shared/geometry/hull3d.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/lift.hpp"
#include "shared/robot/kinematic_model.hpp"
#include "shared/wire/message.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::completion {

struct CompleterCapacity {
  pipeline::PipelineCapacity pipeline;  // the gateway's own A.b..A.d capacities for this camera
  // Received payloads (levels 2..4); larger counts are rejected (safe state, kCapacity).
  // Objects per payload; 0: the most a camera with the same pipeline capacities sends (its
  // level-4 cones: two per image tile, plus robot parts and outside pieces).
  std::uint32_t max_objects = 0;
  std::uint32_t max_pixels = 0;             // level 2 pixels (3: pairs) per payload; 0: 2 x image
  std::uint32_t max_pixels_per_object = 0;  // level 2 pixels (3: pairs) per object; 0: image
  std::uint32_t max_hull_vertices = 2 * (64 + 4);  // level 4 vertices per object
};

struct CompleterSettings {
  pipeline::PipelineSettings pipeline;  // A.a thresholds (level 0), A.b, A.d, robot state age
  double shadow_tolerance_m = 0.001;    // level 4 robot rule (above)
};

enum class CompletionError : std::uint8_t {
  kOk = 0,
  kMalformed,        // the payload does not decode (wire error)
  kCapacity,         // counts beyond this completer's capacities
  kWrongCameraKind,  // frame info names the other camera kind
  kShapeMismatch,    // image size differs from the camera model, odd point count, bad pixel
  kUnsupportedType,  // not a level payload (0..5)
  kNotLearned,       // level 0 before finish_learning()
  kNoRobotState,     // level 5 without a usable robot state: the shadow is unknown
  kPoolOverflow,     // more pieces than the pool holds
  kNoThresholds,     // depth levels 1..4: the frame's foreground thresholds are not known here
  kNotSynchronised,  // captured before the camera's first time reference: its age is unknown
};
std::string_view to_string(CompletionError e);

struct CompleterCounters {
  std::uint64_t frames = 0;
  std::uint64_t safe_states = 0;  // frames answered with the safe state
  std::uint64_t malformed = 0, capacity = 0, wrong_kind = 0, shape = 0, unsupported = 0,
                not_learned = 0, no_robot_state = 0, pool_overflow = 0, no_thresholds = 0,
                not_synchronised = 0;
  std::uint64_t degraded = 0;             // valid frames with degraded set
  std::uint64_t robot_skipped = 0;        // frames (levels 0..4) completed without B.a
  std::uint64_t shadow_hulls = 0;         // level-4 hulls counted as robot shadow
  std::uint64_t unknown_hulls = 0;        // level-4 detected hulls left unknown
  std::uint64_t learned_frames = 0;       // level-0 background frames taken
  std::uint64_t refused_learning = 0;     // learn() refusals
  std::uint64_t thresholds_received = 0;  // set_thresholds() accepted
  std::uint64_t thresholds_refused = 0;   // set_thresholds() refused
};

class CameraCompleter {
 public:
  // Throws std::invalid_argument as CameraPipeline's constructor does, and for capacities of 0
  // or a negative / non-finite shadow tolerance.
  CameraCompleter(std::uint16_t camera_id, const cam::CameraModel& camera,
                  const robot::KinematicModel& robot, const geo::Aabb& monitored_volume,
                  const CompleterCapacity& capacity, const CompleterSettings& settings);
  ~CameraCompleter();
  CameraCompleter(const CameraCompleter&) = delete;
  CameraCompleter& operator=(const CameraCompleter&) = delete;

  // Level-0 background (see the file comment). learn() takes one raw-image payload of the empty
  // cell; false (counted, last_error()) for a bad payload, a degraded frame, the wrong kind or
  // size, or when learning is done. Allocates (start-up only).
  int learning_frames() const;
  bool learn(std::span<const std::byte> raw_payload);
  bool learning_done() const;
  // Throws std::logic_error before any frame or when already learned.
  void finish_learning();
  bool background_learned() const;

  // One received payload, of type `type`, captured at capture_ns (gateway clock), completed at
  // `robot` (the joint state nearest the capture time; null: none). Levels 0..4 without a
  // usable robot state: completed without B.a (the robot is an unknown object, the safe side),
  // robot_sequence kNoRobotState. The occupancy and its pieces stay valid until the next call.
  // No heap. O(payload + pixels + robot render) per frame.
  const fusion::CameraOccupancy& complete(wire::PayloadType type,
                                          std::span<const std::byte> payload,
                                          std::uint64_t capture_ns,
                                          const pipeline::RobotJoints* robot);
  const fusion::CameraOccupancy& complete_raw(std::span<const std::byte> payload,
                                              std::uint64_t capture_ns,
                                              const pipeline::RobotJoints* robot);
  const fusion::CameraOccupancy& complete_segmentation(std::span<const std::byte> payload,
                                                       std::uint64_t capture_ns,
                                                       const pipeline::RobotJoints* robot);
  const fusion::CameraOccupancy& complete_pixels(std::span<const std::byte> payload,
                                                 std::uint64_t capture_ns,
                                                 const pipeline::RobotJoints* robot);
  const fusion::CameraOccupancy& complete_points(std::span<const std::byte> payload,
                                                 std::uint64_t capture_ns,
                                                 const pipeline::RobotJoints* robot);
  const fusion::CameraOccupancy& complete_hulls(std::span<const std::byte> payload,
                                                std::uint64_t capture_ns,
                                                const pipeline::RobotJoints* robot);
  const fusion::CameraOccupancy& complete_distance(std::span<const std::byte> payload,
                                                   std::uint64_t capture_ns,
                                                   const pipeline::RobotJoints* robot);

  // Depth cameras' foreground thresholds (PROTOCOL.md 5.9; see the file comment): a type-6
  // payload of this camera. Builds the blind layer (no heap, about 1.4 ms). false (counted,
  // thresholds_error(); the kept thresholds stay) for a bad payload, a colour camera or a wrong
  // size. forget_thresholds(): the sender restarted (a new session): none kept.
  // thresholds_generation(): of the kept thresholds, 0 = none.
  bool set_thresholds(std::span<const std::byte> payload);
  void forget_thresholds();
  std::uint8_t thresholds_generation() const { return thresholds_generation_; }
  CompletionError thresholds_error() const { return thresholds_error_; }

  const fusion::CameraOccupancy& occupancy() const { return occupancy_; }
  CompletionError last_error() const { return error_; }
  const CompleterCounters& counters() const { return counters_; }
  // The camera's frame info of the last accepted payload (level 5: also its distance; after a
  // safe state the distance is 0).
  const wire::FrameInfo& frame_info() const { return frame_; }
  const wire::MinimumDistance& distance() const { return distance_; }
  // The segmentation image the last level 0..3 frame was completed from (after B.a: kRobot
  // pixels); empty otherwise.
  pipeline::ImageView<const std::uint8_t> segmentation() const { return segmentation_; }
  const pipeline::CameraPipeline& pipeline() const { return *pipe_; }
  std::uint16_t camera_id() const { return camera_id_; }

 private:
  const fusion::CameraOccupancy& safe_state(int level, std::uint64_t capture_ns, CompletionError e);
  const fusion::CameraOccupancy& from_pipeline(int level, std::uint64_t capture_ns,
                                               const pipeline::FrameResult& r);
  // B.a on an empty image: the robot's shadow cones and the outside pieces into pieces_.
  bool virtual_part(std::uint64_t capture_ns, const pipeline::RobotJoints* robot, std::size_t& n);
  bool push(std::size_t& n, const geo::Polytope* hull, fusion::PieceKind kind);
  const fusion::CameraOccupancy& finish(int level, std::uint64_t capture_ns, std::size_t n,
                                        bool degraded);
  // The frame names this camera's kind; else e = kWrongCameraKind.
  bool check_frame(const wire::FrameInfo& f, CompletionError& e) const;
  // Levels 1..4: a depth frame names the kept thresholds' generation (else kNoThresholds).
  bool thresholds_known(const wire::FrameInfo& f) const;
  // Levels 2, 3: objects_/pixels_ into classes_/range_; false: a pixel outside the image.
  // amplitude: sample_amplitude_ holds each pixel's amplitude (into amplitude_).
  bool rebuild_segmentation(std::size_t objects, bool amplitude);
  void fill_silhouette(std::span<const wire::PixelSample> pixels, bool detected, float range);
  const fusion::CameraOccupancy& from_rebuilt(int level, std::uint64_t capture_ns,
                                              std::size_t objects, bool amplitude,
                                              const pipeline::RobotJoints* robot);
  // amplitude_ as an image when the payload carried amplitude (depth), else an empty view.
  pipeline::ImageView<const float> amplitude_view(bool has_amplitude) const;
  pipeline::FrameMeta meta_for(std::uint64_t capture_ns, bool corrupt) const;

  std::uint16_t camera_id_;
  cam::CameraModel camera_;
  geo::Aabb volume_;
  CompleterCapacity capacity_;
  CompleterSettings settings_;
  bool depth_;
  int width_, height_;
  std::size_t pixel_count_;
  std::unique_ptr<pipeline::CameraPipeline> pipe_;
  std::unique_ptr<pipeline::RayTable> rays_;  // depth cameras (level 3 range recovery)
  wire::Limits image_limits_, pixel_limits_, point_limits_, hull_limits_;

  std::vector<std::uint8_t> classes_, empty_classes_, mask_, valid_, bayer_;
  std::vector<float> range_, zero_range_;
  // Depth: the amplitude image of the payload (levels 0, 1) or rebuilt from the pixels (2, 3),
  // and the decoded per-pixel amplitudes of a level-2/3 payload.
  std::vector<float> amplitude_, sample_amplitude_;
  bool learned_amplitude_ = false;  // the level-0 training frames carry amplitude
  std::vector<float> thresholds_;   // depth: the last accepted type-6 payload's thresholds
  std::uint8_t thresholds_generation_ = 0;
  CompletionError thresholds_error_ = CompletionError::kOk;
  std::vector<wire::ObjectEntry> objects_;
  std::vector<wire::PixelSample> pixels_;
  std::vector<wire::Point3f> points_;
  std::vector<geo::Vec3> hull_points_;
  std::vector<std::int32_t> row_lo_, row_hi_;
  std::vector<geo::Pixel> fill_points_, fill_hull_;
  geo::Hull3dScratch hull_scratch_;
  std::vector<geo::Vec3> hull_vertex_store_;
  std::vector<geo::Plane> hull_plane_store_;
  std::vector<std::unique_ptr<geo::SpanPolytope>> hull_pool_;
  geo::FixedPolytope<8, 6> whole_volume_;
  std::vector<fusion::Piece> pieces_;

  fusion::CameraOccupancy occupancy_;
  CompletionError error_ = CompletionError::kOk;
  CompleterCounters counters_;
  wire::FrameInfo frame_;
  wire::MinimumDistance distance_;
  pipeline::ImageView<const std::uint8_t> segmentation_;
};

}  // namespace vigil::completion
