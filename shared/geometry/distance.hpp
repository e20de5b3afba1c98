#pragma once
// Minimum distance, witness points and intersection test between convex shapes by GJK, built on
// libccd's support-function model. Zero heap allocations per query.
#include <variant>

#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::geo {

// Non-owning reference to any convex shape the pipeline uses.
using ShapeRef = std::variant<const Sphere*, const Capsule*, const Box*, const Cylinder*,
                              const Polytope*>;

struct DistanceResult {
  double distance = 0.0;  // >= 0; 0 when the shapes touch or overlap
  Vec3 point_a = Vec3::Zero();  // closest point on a (a point of the overlap when intersecting)
  Vec3 point_b = Vec3::Zero();  // closest point on b
  bool intersecting = false;
  int iterations = 0;
  bool converged = true;  // false: iteration cap hit; distance is then a lower bound (safe side)
};

// Euclidean distance between two convex shapes. An empty polytope is at +infinity from anything.
DistanceResult distance(ShapeRef a, ShapeRef b);

// True when the shapes overlap (distance 0), via libccd's allocation-free GJK intersection.
bool intersect(ShapeRef a, ShapeRef b);

}  // namespace vigil::geo
