#pragma once
// Intersection of convex polytopes by half-space clipping, with emptiness detection. No heap.
#include <span>

#include "shared/geometry/polytope.hpp"

namespace vigil::geo {

// Scratch memory for clipping polytopes of up to max_vertices vertices / max_planes planes.
class ClipScratch;

enum class ClipStatus {
  kNonEmpty,  // out = a ∩ b (vertices and planes)
  kEmpty,     // a ∩ b is empty (or thinner than tol): out is empty
  kOverflow,  // capacity exceeded: out is a conservative superset (bounding box of a, clipped)
};

ClipStatus intersect_polytopes(const Polytope& a, const Polytope& b, ClipScratch& scratch,
                               Polytope& out, double tol = 1e-9);

// Volume of a polytope (for tests, reports and the shadow volume). O(F * V).
double volume(const Polytope& p);

}  // namespace vigil::geo

namespace vigil::geo {

// Vertex enumeration of the H-rep {x : planes} ∩ bound (bound keeps unbounded sets finite).
// Returns kEmpty when the set is empty, kOverflow as intersect_polytopes.
ClipStatus polytope_from_planes(std::span<const Plane> planes, const Aabb& bound,
                                ClipScratch& scratch, Polytope& out, double tol = 1e-9);

}  // namespace vigil::geo
