#pragma once
// Time growth of an occupancy piece (gateway fusion, principle 1: a person moves up to
// v_h * age between a camera's capture and the fusion's reference time). Offsetting every face
// plane of a convex polytope outward by r gives a convex superset of its Minkowski sum with a
// ball of radius r; the result is also cut to the piece's bounding box grown by r (which holds the
// Minkowski sum too) and to a clip box (the monitored volume), so it stays finite and tight near
// sharp apexes, where the offset planes alone would reach far beyond r.
#include <span>

#include "shared/geometry/clip.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::fusion {

// Box b grown by r on every side (r >= 0); an empty b stays empty.
geo::Aabb grow_box(const geo::Aabb& b, double r);
// Intersection of two boxes (empty when they do not overlap).
geo::Aabb intersect_boxes(const geo::Aabb& a, const geo::Aabb& b);

// out = {x : n_i . x <= o_i + r |n_i|} ∩ grow_box(p.bounds(), r) ∩ clip_box, a superset of
// (p ⊕ ball(r)) ∩ clip_box. plane_buffer holds the offset planes (at least p.planes().size());
// when it is too small, or p has no planes, the result is the grown, clipped bounding box (a
// superset). Status as geo::polytope_from_planes: kEmpty when the result is empty (the piece lies
// outside clip_box), kOverflow / kNumericalFailure with a conservative superset in out,
// kInvalidInput (non-finite p, r or clip box) with out cleared: the caller must then treat the
// piece as unknown space. r = 0 gives p ∩ clip_box. O(planes * (V + E)) of the clipping; no heap.
geo::ClipStatus grow_polytope(const geo::Polytope& p, double r, const geo::Aabb& clip_box,
                              std::span<geo::Plane> plane_buffer, geo::ClipScratch& scratch,
                              geo::Polytope& out);

}  // namespace vigil::fusion
