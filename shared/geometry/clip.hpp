#pragma once
// Intersection of convex polytopes by half-space clipping, with emptiness detection. No heap.
//
// Method: the body is a closed set of convex face polygons over a shared vertex pool. It starts
// as a bounding box and is clipped by one half-space at a time (Sutherland-Hodgman per face, the
// cut edges of the faces chained into the cap polygon). Only H-reps are clipped, the input V-reps
// only give the starting box, so the face topology is exact by construction (no face rebuilt from
// vertices within a tolerance) and a missing input plane can only make the result larger.
//
// Tolerance and touching contact: a vertex within tol of a plane counts as lying on it. A result
// thinner than tol along one of its face normals, e.g. two polytopes touching in a face, an edge
// or a point, is kEmpty. That is the right answer for the pipeline: the intersection of occupancy
// cones bounds where an object can be, and a set of zero volume cannot hold a physical object.
// The margins for measurement error belong in the cones themselves; tol is a numerical
// tolerance (default 1 nm), not a safety margin, and callers must not pass a large one.
// Slivers thinner than tol along a direction that is no face normal are kept (the safe side).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/geometry/polytope.hpp"

namespace vigil::geo {

namespace detail {
class Clipper;
}

// Working memory for clipping, owned by the caller and sized once at start-up; the clip functions
// then allocate nothing. max_planes bounds the faces of every intermediate body: at most 6 plus
// the number of clipping planes (planes of a and b, or the planes given). max_vertices bounds its
// vertices: a convex polytope with F faces has at most 2F - 4 vertices, so 2 * max_planes always
// suffices. Exceeding either gives ClipStatus::kOverflow, never a truncated result. One scratch
// serves one call at a time (one per thread); it keeps nothing between calls.
class ClipScratch {
 public:
  ClipScratch(std::size_t max_vertices, std::size_t max_planes);

  std::size_t max_vertices() const { return max_vertices_; }
  std::size_t max_planes() const { return max_planes_; }

 private:
  friend class detail::Clipper;

  struct Face {
    Plane plane;
    std::uint32_t begin = 0;  // first index in the index buffer
    std::uint32_t count = 0;  // vertices, counter-clockwise seen from outside
    bool from_bound = false;  // a plane of the starting box, not one of the clipping planes
  };
  struct Cut {  // the vertex created on edge (in, out) in the current round
    std::uint32_t in = 0;
    std::uint32_t next = 0;  // next cut on an edge of the same outside vertex
    std::uint32_t vertex = 0;
    Plane face;  // plane of the first face that met the edge
  };

  std::size_t max_vertices_;
  std::size_t max_planes_;
  std::vector<Vec3> pos_;                 // vertex pool: live vertices and not yet collected dead
  std::vector<double> dist_;              // signed distance to the current plane, per pool vertex
  std::vector<std::int8_t> side_;         // -1 inside, 0 on the plane (within tol), +1 outside
  std::vector<std::uint32_t> live_;       // pool indices of the body's vertices
  std::vector<std::uint32_t> live_next_;  // the same after the current round
  std::vector<std::uint32_t> link_;       // cap chain: successor of a vertex on the cap
  std::vector<std::uint32_t> cut_head_;   // first cut on an edge of an outside vertex
  std::vector<std::uint32_t> stamp_;      // round in which link_ (vertices not outside) or
                                          // cut_head_ (outside) was set: nothing to clear
  std::vector<std::uint32_t> remap_;      // pool compaction and vertex welding
  std::vector<Face> faces_;               // the body's faces
  std::vector<Face> faces_next_;          // the faces after the current round (dropped if it fails)
  std::vector<std::uint32_t> idx_;        // face vertex indices, faces rewritten by appending
  std::vector<std::uint32_t> spare_;      // second index buffer for compaction
  std::vector<Cut> cuts_;
};

enum class ClipStatus {
  kNonEmpty,  // out = a ∩ b (vertices and planes)
  kEmpty,     // a ∩ b is empty (or thinner than tol): out is empty
  kOverflow,  // capacity exceeded (scratch or out): out is a conservative superset, the bounding
              // box of the body clipped so far (of the exact result when only out is too small);
              // cleared if out cannot hold a box (8 vertices, 6 planes)
  // Added: some plane could not be applied consistently (its cap polygon did not close, which
  // happens only with features within a few tol of each other, e.g. many planes through nearly
  // one point) and was left out: out is a conservative superset, the body clipped by every other
  // plane (vertices and planes, as for kNonEmpty).
  kNumericalFailure,
  // Added: an input is corrupt (non-finite numbers, zero plane normal, negative or non-finite
  // tol): out is cleared. Callers must treat this as a fault (unknown space), never as empty.
  kInvalidInput,
};

// out = a ∩ b = {x : planes of a and b} ∩ bounds(a) ∩ bounds(b) (for consistent inputs exactly
// a ∩ b). Result: welded vertices (within tol) and the planes that bound a face of the result,
// each once; a box plane only where no plane of a or b coincides with it. Plane normals need not
// be unit length (they are normalised). Empty a or b gives kEmpty; so does a flat operand (e.g. the
// hull of coplanar points, planes {n, -n}), since a ∩ b then has zero volume.
// out may be a or b. Time O(P * (V + E)) for P = planes of a and b, V and E of the intermediate
// bodies; no allocation.
ClipStatus intersect_polytopes(const Polytope& a, const Polytope& b, ClipScratch& scratch,
                               Polytope& out, double tol = 1e-9);

// Volume of a polytope (for tests, reports and the shadow volume). O(F * V + sum of h * k) for
// k vertices on a face, h of them corners (a face of more than 128 vertices is rescanned per
// corner: O(h * V)). Uses the H-rep for the faces and the V-rep for their corners: a vertex lies
// on a face when within tol of its plane; each face's area is that of the convex hull of its
// vertices, so duplicates and non-extreme points do no harm; duplicate planes count once. 0 for an
// empty or flat polytope; +infinity when an input is not finite (the conservative side for "what
// could hide here"). No allocation.
double volume(const Polytope& p, double tol = 1e-9);

}  // namespace vigil::geo

namespace vigil::geo {

// Vertex enumeration of the H-rep {x : planes} ∩ bound (bound keeps unbounded sets finite).
// Returns kEmpty when the set is empty, kOverflow as intersect_polytopes (out = the bounding box
// of the body clipped so far, at worst bound). The result's planes are the given planes that bound
// a face, plus the planes of bound that do. An empty bound (e.g. Aabb{}) gives kEmpty, a
// non-finite one kInvalidInput.
ClipStatus polytope_from_planes(std::span<const Plane> planes, const Aabb& bound,
                                ClipScratch& scratch, Polytope& out, double tol = 1e-9);

}  // namespace vigil::geo
