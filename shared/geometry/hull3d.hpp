#pragma once
// 3D convex hull of a point set with caller-owned fixed scratch memory (no heap).
// Algorithm: Quickhull (Barber, Dobkin, Huhdanpaa 1996, the paper's reference [1]) with
// polygonal faces: new faces that are coplanar with or concave to a neighbour within the
// tolerance are merged at once, so the hull stays convex under rounding and coplanar input gives
// one face per geometric face.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/geometry/polytope.hpp"

namespace vigil::geo {

namespace detail {
class Hull3dBuilder;  // the algorithm (hull3d.cpp); works only inside a Hull3dScratch

struct HullVertex {  // one per input point, same index
  Vec3 p;            // input point relative to the cloud's centre (better rounding)
  std::int32_t prev = -1, next = -1;  // in the list of points still outside the hull
  std::int32_t face = -1;             // face whose outside set holds the point, -1: none
};
struct HullEdge {  // half-edge: runs from head of prev to head
  std::int32_t head = -1, face = -1, next = -1, prev = -1, twin = -1;
};
struct HullFace {
  Vec3 normal = Vec3::Zero();  // outward unit normal; zero for a face without area
  Vec3 centroid = Vec3::Zero();
  double offset = 0.0;  // normal . x = offset on the face
  double area = 0.0;
  std::int32_t edge = -1;     // any half-edge of the face; next free face when unused
  std::int32_t outside = -1;  // first point of this face's outside set, -1: none
  std::uint8_t mark = 0;      // live, merge candidate (non-convex), or deleted
};
struct HullHorizonEdge {  // horizon edge of the visible region, kept after its face is freed
  std::int32_t tail, head, twin;  // twin: the half-edge on the non-visible side
};
}  // namespace detail

// Scratch memory for hull3d, sized once at start-up for at most max_points input points.
// Holds faces, half-edges, outside sets, the horizon and the work stacks; never reallocates.
// Sized by the Euler bounds (a hull of n points has <= 2n - 4 faces, <= 6n - 12 half-edges):
// about 470 bytes per point. Throws std::invalid_argument above 1e8 points (start-up only).
class Hull3dScratch {
 public:
  explicit Hull3dScratch(std::size_t max_points);
  std::size_t max_points() const { return max_points_; }

 private:
  friend class detail::Hull3dBuilder;
  std::size_t max_points_;
  std::vector<detail::HullVertex> vertices_;
  std::vector<detail::HullEdge> edges_;
  std::vector<detail::HullFace> faces_;
  std::vector<detail::HullHorizonEdge> horizon_;
  std::vector<std::int32_t> stack_;      // visible-region search; 2D hull order; vertex degrees
  std::vector<std::int32_t> new_faces_;  // faces made for the current eye point
  std::vector<std::int32_t> unclaimed_;  // points waiting for a new (or horizon) face
  std::vector<std::int32_t> visible_;    // faces seen from the eye, then the horizon faces
  std::vector<std::int32_t> near_;       // points near the surface that planes must contain
  std::vector<double> planes_;           // output planes, structure of arrays
};

enum class HullStatus {
  kOk,            // out holds the exact hull
  kDegenerate,    // input was planar, collinear, a single point: out is the exact flat hull
  kEmpty,         // no input points: out is empty
  kOverflow,      // capacity exceeded: out is a conservative superset (bounding box) of the hull
  kInvalidInput,  // a coordinate is NaN or infinite: out is empty; the caller must treat the
                  // region as unknown (occupied), never as free
};

// Computes the convex hull of points into out (vertices: the hull's extreme points; planes:
// outward face planes, coplanar faces merged). Degenerate input yields a valid flat polytope
// whose planes enclose exactly the flat hull. tol: coplanarity tolerance in metres; the
// tolerance used is at least 3 * DBL_EPSILON * (sum over axes of the largest |coordinate|) so
// that rounding never decides topology. Points within tol of a face plane are not outside it.
// Guarantees: vertices are input points (exact copies); every input point is inside all planes
// within tol (points near the surface exactly: their planes' offsets are raised, as qhull's
// outer planes). kOverflow (points.size() > scratch.max_points(), out too small for the hull, or
// the mesh failed its consistency check): out is the points' bounding box; if out cannot hold
// even 8 vertices / 6 planes, out is empty and the caller must treat the region as unknown.
// Flat results (kDegenerate): planar: the 2D hull's corners, planes {n, -n} plus one plane per
// edge; collinear: the 2 end points, 6 planes around the segment; one point: 1 vertex and the
// 6 planes of the points' (zero-size) bounding box. The flat planes' offsets are maxima over
// all points. A cloud thinner than 100 tol whose solid hull collapses under the merging is also
// returned flat. Heap: none. Time: O(n log n) expected, O(n^2) worst case.
HullStatus hull3d(std::span<const Vec3> points, Hull3dScratch& scratch, Polytope& out,
                  double tol = 1e-9);

}  // namespace vigil::geo
