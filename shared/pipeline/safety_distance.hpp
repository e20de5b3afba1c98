#pragma once
// C.a safety zone and C.b minimum distance (paper III.B, C.a / C.b): the robot's collision
// primitives at the current configuration grown by the safety margin, and the smallest distance
// between that zone and the occupied sets of one camera (unknown detected objects and the space
// it cannot see, as convex polytopes), with the closest points.
//
// Exactness: the zone is the Minkowski sum of each primitive with a ball of radius margin_m.
// For a capsule or a sphere that is the same shape with the radius grown (GJK treats the radius
// as an exact margin); for a box it is the rounded box, whose distance to a convex set X is
// max(0, d(box, X) - margin_m) exactly, so no approximation enters either way.
//
// Pruning: each object's bounding box is compared with each primitive's bounding sphere and box;
// the larger of the two gaps is a valid lower bound of the pair's distance, and a pair whose
// bound is not below the best distance found so far cannot lower it and is skipped. Objects are
// visited in order of their smallest bound (in chunks of kSortChunk), primitives per object
// likewise, so that the first exact distances are small and most pairs are skipped. The result is
// the brute-force minimum (ties aside: an equal distance may come with another pair).
#include <array>
#include <cstdint>
#include <limits>
#include <span>

#include "shared/geometry/distance.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"
#include "shared/robot/kinematic_model.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::pipeline {

// One primitive of the safety zone, in the world frame.
struct ZonePrimitive {
  robot::PrimitiveKind kind = robot::PrimitiveKind::kSphere;
  int link = -1;
  geo::Capsule capsule;     // kCapsule: radius already grown by the margin
  geo::Sphere sphere;       // kSphere: radius already grown by the margin
  geo::Box box;             // kBox: the box itself; the zone part is box + ball(rounding_m)
  double rounding_m = 0.0;  // kBox: the margin; 0 for capsule and sphere
  geo::Sphere bound;        // bounding sphere of the grown primitive (pruning)
  geo::Aabb bounds;         // bounding box of the grown primitive (pruning)

  // The shape GJK runs on (for a box without its rounding).
  geo::ShapeRef core() const;
};

struct SafetyZone {
  bool valid = false;  // false: built from bad input; minimum_distance() then reports 0
  double margin_m = 0.0;
  int count = 0;
  std::array<ZonePrimitive, robot::kMaxPrimitives> primitives{};
};

// C.a: the zone of geometry g grown by margin_m (metres). Returns false and leaves zone invalid
// (count 0) for a count outside 1..kMaxPrimitives (a robot without geometry cannot be known to
// be anywhere), a negative or non-finite margin, non-finite geometry, a negative size, or a box
// pose that is not a rotation. O(primitives), no heap.
bool build_safety_zone(const robot::RobotGeometry& g, double margin_m, SafetyZone& zone);

struct ZoneDistance {
  // >= 0; +inf exactly when no object was considered (object == -1, valid). 0 when the zone and
  // an object overlap, with robot_point == object_point a point of both.
  double distance = std::numeric_limits<double>::infinity();
  geo::Vec3 robot_point = geo::Vec3::Zero();   // on the zone (the grown robot)
  geo::Vec3 object_point = geo::Vec3::Zero();  // on the object
  int object = -1;                             // index into the objects span; -1: none
  int primitive = -1;                          // index into the zone's primitives
  bool unseen = false;  // the closest object is space the camera cannot see (kind kUnseen)
  bool intersecting = false;
  // False when a GJK query hit its iteration cap: the distance is then a lower bound (safe), and
  // the witness points the best pair found (their distance an upper bound).
  bool converged = true;
  // False for bad input: an invalid zone, kinds of another size than objects, an unknown kind,
  // or a null object pointer (object names it). distance is then 0: nothing is known safe.
  bool valid = true;
  int objects = 0;          // objects the minimum was taken over (detected and unseen, non-empty)
  int pairs_evaluated = 0;  // GJK queries
  int pairs_pruned = 0;     // pairs skipped by their lower bound
};

inline constexpr std::size_t kSortChunk = 64;

// A lower bound of the distance between the zone and anything inside box: the smallest gap
// between it and a primitive's bounding box or sphere (what minimum_distance prunes with). O(P).
double zone_lower_bound(const SafetyZone& zone, const geo::Aabb& box);

// C.b: the smallest distance between the zone and the objects. kinds[i] is the kind of
// objects[i] (empty: all kDetected); kRobot entries (the robot's own virtual detections) and
// empty polytopes are skipped, and with detected_only also kUnseen ones (the closest detected
// object alone, for the gateway's plausibility check). O(N (V + P log P) + E * GJK) for N objects
// of up to V vertices, P primitives and E evaluated pairs (at most N P; a GJK query is O(iterations
// x V)). No heap (about 10 KB of stack for one chunk's bounds).
ZoneDistance minimum_distance(const SafetyZone& zone, std::span<const geo::Polytope* const> objects,
                              std::span<const wire::ObjectKind> kinds = {},
                              bool detected_only = false);

}  // namespace vigil::pipeline
