#pragma once
// The gateway's fusion over cameras (paper III.B: A.e object fusion, B.b robot fusion, C.b
// minimum distance, C.c distance fusion), with the time accounting of ARCHITECTURE.md principle 1
// and the robot-shadow plausibility of principle 2. Rules and their safety argument: FUSION.md.
//
// One cycle: run(input) takes every camera's CameraOccupancy (levels 0..4: complete; level 5:
// the virtual part only) and the level-5 cameras' CameraDistance, and reports the minimum
// distance between the robot's safety zone (at the configuration the caller built it for) and
// anything that may be an unknown object at the reference time t_ref (the newest capture).
//
//  1. Prepare: each level 0..4 camera's pieces are grown by v_h * (t_ref - capture) (grow.hpp)
//     and cut to the monitored volume.
//  2. A.e/B.b + C.b: the intersection over those cameras of the unions of their pieces is the
//     union over tuples (one piece per camera) of the pieces' intersections. Tuples are never
//     enumerated: a depth-first search over cameras (fewest pieces first) extends a partial
//     intersection one camera at a time, skips pieces whose bounding box misses it, and prunes by
//     branch and bound on the distance to the zone (an intersection lies inside each of its
//     pieces, so the distance of a partial tuple bounds that of every completion from below).
//     Tuple rule: a fused piece is robot (suppressed) only when all its pieces are kRobotShadow
//     or kUnseen, at least one kRobotShadow, and it lies within shadow_contact_m of the zone;
//     anything else is unknown (occupied), unseen-only included.
//  3. Fused robot shadow: the same search restricted to shadow and unseen pieces, without the
//     distance bound, sums the volume of the suppressed pieces (what could hide there).
//  4. C.c: candidates are the fused group ("virtual camera") and every level-5 camera, whose
//     distance is aged by (v_h + robot speed) * (t_ref - capture). A candidate is implausible when
//     its robot shadow or blind space holds another candidate's closest point and that point is
//     closer than its own distance. Result: the largest plausible candidate; with none plausible,
//     the smallest candidate; with none, 0.
//
// Memory: everything is allocated in the constructor from FusionConfig; run() allocates nothing.
// Overflow of a capacity degrades conservatively and is flagged: a camera with more pieces than
// max_pieces_per_camera is left out of the intersection (a superset); a piece with more planes
// than max_piece_planes becomes its bounding box; when the fused-piece budget runs out, the
// distance becomes the smallest lower bound of the tuples not explored. Not thread-safe.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "gateway/fusion/occupancy.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"
#include "shared/pipeline/safety_distance.hpp"

namespace vigil::fusion {

struct FusionConfig {
  geo::Aabb monitored_volume;               // workcell frame, metres; must not be empty
  double human_speed_mps = 1.6;             // v_h (ISO 13855)
  double shadow_contact_m = 0.05;           // a fused robot piece farther from the zone is unknown
  std::size_t max_cameras = 8;              // cameras per cycle (all levels)
  std::size_t max_pieces_per_camera = 256;  // pieces of one CameraOccupancy
  std::size_t max_piece_planes = 72;        // planes of one input piece (more: its bounding box)
  std::size_t max_fused_planes = 128;       // planes of a (partial) fused piece (more: its box)
  std::size_t max_fused_pieces = 20000;     // non-empty intersections per cycle and search pass
  bool measure_shadow_volume = true;        // step 3
  // Guarded volumes (FUSION.md): boxes no part of a person can enter (a solid pedestal, a space
  // enclosed with ISO 13857 reach distances). Unknown fused space inside one does not count for
  // the fused distance. Finite, non-empty, meeting the monitored volume; at most
  // kMaxGuardedVolumes.
  std::vector<geo::Aabb> guarded_volumes;
};
inline constexpr std::size_t kMaxGuardedVolumes = 8;

struct FusionInput {
  std::span<const CameraOccupancy> occupancies;  // at most one per camera id
  std::span<const CameraDistance> distances;     // level-5 cameras
  const pipeline::SafetyZone* zone = nullptr;    // C.a at the caller's configuration
  // Upper bound of the speed of any point of the robot (m/s) over the ages of the level-5
  // distances, which were measured against the robot at their capture time. The default, +inf,
  // makes every level-5 distance older than t_ref zero: the caller must say.
  double robot_speed_mps = std::numeric_limits<double>::infinity();
};

// What became of a camera in this cycle.
enum class CameraUse : std::uint8_t {
  kFused,         // level 0..4: its pieces entered the intersection
  kChosen,        // level 5: its distance is the result
  kPlausible,     // level 5: plausible, not the largest
  kImplausible,   // level 5: its shadow or blind space holds another's closest point
  kNoOccupancy,   // level 5: no valid virtual occupancy to check plausibility: excluded
  kInvalid,       // occupancy not valid, a null or corrupt piece, or level out of 0..5: excluded
  kOverflow,      // more pieces than max_pieces_per_camera: left out of the intersection
  kDuplicate,     // a second occupancy or distance with the same camera id: ignored
  kOverCapacity,  // more cameras than max_cameras: ignored
  kAbsent,        // not in this cycle's input (the caller had nothing usable from it)
};
const char* to_string(CameraUse use);

inline constexpr std::uint16_t kNoCamera = 0xFFFF;
inline constexpr std::uint16_t kFusedGroup = 0xFFFE;  // the virtual camera of levels 0..4

struct CameraReport {
  std::uint16_t camera_id = 0;
  int level = 0;
  CameraUse use = CameraUse::kInvalid;
  std::uint64_t age_ns = 0;  // t_ref - capture
  double growth_m = 0.0;     // level 0..4: v_h * age; level 5: (v_h + robot speed) * age
  int pieces_in = 0;         // pieces given
  int pieces_used = 0;       // inside the monitored volume, after growth
  int pieces_boxed = 0;      // replaced by their bounding box (too many planes, clip overflow)
  double distance = std::numeric_limits<double>::infinity();  // level 5: aged distance
  int closest_piece = -1;  // level 0..4: its piece in the closest fused tuple
  // What this camera has at its candidate's closest point, so that a report can say what limits
  // the distance: level 0..4, the kind of its piece in the closest fused tuple; level 5, kUnseen
  // when its own closest is space it cannot see, else kUnknown. Meaningful when has_closest.
  bool has_closest = false;
  PieceKind closest_kind = PieceKind::kUnknown;
  std::uint16_t implausible_by = kNoCamera;  // whose closest point (camera id or kFusedGroup)
};

enum class Step : std::uint8_t { kPrepare, kFuseDistance, kShadowVolume, kDistanceFusion, kCount };
inline constexpr const char* kStepNames[] = {"prepare (growth)", "A.e/B.b fusion + C.b distance",
                                             "fused robot shadow volume", "C.c distance fusion"};

struct FusionCounters {
  std::uint64_t bbox_tests = 0;    // piece against a partial intersection
  std::uint64_t bbox_pruned = 0;   // boxes disjoint
  std::uint64_t bound_pruned = 0;  // piece or partial tuple not closer than the best so far
  std::uint64_t clips = 0;         // polytope intersections computed
  std::uint64_t clips_empty = 0;
  std::uint64_t distance_queries = 0;  // exact zone distances (GJK)
  std::uint64_t unknown_pieces = 0;    // complete tuples classified unknown (not pruned)
  std::uint64_t robot_pieces = 0;      // complete tuples suppressed as robot (search pass)
  std::uint64_t detached_shadow = 0;   // robot-kind tuples too far from the zone: unknown
  std::uint64_t guarded = 0;           // unknown tuples wholly inside a guarded volume
};

enum class Source : std::uint8_t { kNone, kFused, kLevel5 };

struct FusionReport {
  // Result (C.c over all candidates).
  double distance = 0.0;  // metres, >= 0; +inf when nothing may be occupied
  geo::Vec3 robot_point = geo::Vec3::Zero();
  geo::Vec3 object_point = geo::Vec3::Zero();
  Source source = Source::kNone;
  std::uint16_t camera_id = kNoCamera;  // level-5 source, or kFusedGroup
  bool unseen_only = false;             // the closest is space no camera sees (or the level-5 flag)
  bool no_candidate = false;            // no usable input at all: distance 0
  bool overflow = false;       // some capacity or budget ran out: conservative, see counters
  bool degraded = false;       // some camera left out or a piece boxed
  std::uint64_t t_ref_ns = 0;  // the time the distance refers to (newest capture)

  // The fused group (levels 0..4).
  int fused_cameras = 0;
  double fused_distance = std::numeric_limits<double>::infinity();
  geo::Vec3 fused_robot_point = geo::Vec3::Zero();
  geo::Vec3 fused_object_point = geo::Vec3::Zero();
  bool fused_unseen_only = false;
  bool fused_budget_exhausted = false;
  const geo::Polytope* closest_piece = nullptr;  // the closest fused piece; null: none

  // The fused robot shadow (step 3). shadow_volume_m3 sums the suppressed fused pieces (pieces
  // of one camera may overlap: an upper bound of their union). robot_volume_m3 sums the zone's
  // primitives without the margin (an upper bound of the robot's volume), so
  // shadow_beyond_robot_m3 = max(0, shadow - robot) is a lower estimate of what could hide; the
  // truth lies between it and shadow_volume_m3. +inf when the pass ran out of budget.
  double shadow_volume_m3 = 0.0;
  double robot_volume_m3 = 0.0;
  double shadow_beyond_robot_m3 = 0.0;
  bool shadow_volume_complete = true;

  FusionCounters counters;
  std::array<std::uint64_t, static_cast<std::size_t>(Step::kCount)> step_ns{};
  std::uint64_t total_ns = 0;
  std::span<const CameraReport> cameras;  // one per input occupancy or distance, input order
};

// The rule of step 2 on kinds only: true when a tuple of these kinds is a robot piece (given
// contact with the zone). O(n).
bool robot_tuple(std::span<const PieceKind> kinds);

class Fusion {
 public:
  // Allocates every buffer. Throws std::invalid_argument for an empty or non-finite monitored
  // volume, a negative or non-finite speed or contact distance, or a capacity of zero.
  explicit Fusion(const FusionConfig& config);
  ~Fusion();
  Fusion(const Fusion&) = delete;
  Fusion& operator=(const Fusion&) = delete;

  // One cycle. The report (and what it points to) is valid until the next call. An invalid or
  // missing zone gives distance 0 (the robot's place is unknown). No heap. Time: see FUSION.md.
  const FusionReport& run(const FusionInput& input);

  const FusionConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vigil::fusion
