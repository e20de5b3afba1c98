#pragma once
// Minimum distance, witness points and intersection test between convex shapes by GJK, built on
// libccd's support-function model. Zero heap allocations per query.
//
// Spheres and capsules are run as their core (point, segment) and the radius is subtracted
// afterwards, which makes those cases exact and well conditioned. The simplex sub-algorithm is the
// signed-volumes method (Montanari, Petrinic, Barbieri 2017) with explicit handling of degenerate
// simplices. Cost: O(iterations * (vertices of a polytope)), at most max_iterations iterations.
#include <variant>

#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::geo {

// Non-owning reference to any convex shape the pipeline uses.
using ShapeRef =
    std::variant<const Sphere*, const Capsule*, const Box*, const Cylinder*, const Polytope*>;

struct DistanceResult {
  double distance = 0.0;        // >= 0; 0 when the shapes touch or overlap
  Vec3 point_a = Vec3::Zero();  // closest point on a (a point of the overlap when intersecting)
  Vec3 point_b = Vec3::Zero();  // closest point on b
  bool intersecting = false;
  int iterations = 0;
  bool converged = true;  // false: iteration cap hit; distance is then a lower bound (safe side)
};
// Details of DistanceResult:
// - converged: distance = |point_a - point_b|, within the termination tolerance of the true
//   distance: 1e-12 of the query's scale (largest support point coordinate magnitude), so any
//   overestimate is bounded by that.
// - !converged (iteration cap, or progress stalled at round-off with a gap above 1e-9 of the
//   scale): distance is a proven lower bound (possibly 0); point_a / point_b are the best pair
//   found, still on a and on b, and |point_a - point_b| is an upper bound.
// - intersecting == (distance == 0). When the overlap is proven (always, if converged) point_a ==
//   point_b is a point of both shapes.
// - An empty polytope is at +infinity from anything: distance = +inf, intersecting = false,
//   points left at zero (meaningless).
// - Bad input (null pointer, NaN/inf coordinates, negative radius/extent/height) gives the
//   conservative answer: distance 0, intersecting = true, converged = false.

struct DistanceOptions {
  int max_iterations = 128;  // support evaluations of the Minkowski difference
};

// Euclidean distance between two convex shapes. An empty polytope is at +infinity from anything.
DistanceResult distance(ShapeRef a, ShapeRef b);
DistanceResult distance(ShapeRef a, ShapeRef b, const DistanceOptions& options);

// True when the shapes overlap (distance 0), via libccd's allocation-free GJK intersection.
// libccd's "no" is only trusted with its separating direction (checked here); when libccd gives
// up (iteration cap, degenerate simplex e.g. coplanar segments, touching) the answer comes from
// distance(). Gaps below libccd's absolute epsilon (~1e-8 m) may count as touching.
// Empty polytope: false. Bad input: true (conservative).
bool intersect(ShapeRef a, ShapeRef b);

}  // namespace vigil::geo
