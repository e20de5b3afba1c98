#pragma once
// 3D convex hull of a point set with caller-owned fixed scratch memory (no heap).
#include <cstddef>
#include <span>

#include "shared/geometry/polytope.hpp"

namespace vigil::geo {

// Scratch memory for hull3d, sized once at start-up for at most max_points input points.
// Holds faces, conflict lists and the horizon; never reallocates.
class Hull3dScratch;

enum class HullStatus {
  kOk,          // out holds the exact hull
  kDegenerate,  // input was planar, collinear, a single point: out is the exact flat hull
  kEmpty,       // no input points: out is empty
  kOverflow,    // capacity exceeded: out is a conservative superset (bounding box) of the hull
};

// Computes the convex hull of points into out (vertices: the hull's extreme points; planes:
// outward face planes, coplanar faces merged). Degenerate input yields a valid flat polytope
// whose planes enclose exactly the flat hull. tol: coplanarity tolerance in metres.
HullStatus hull3d(std::span<const Vec3> points, Hull3dScratch& scratch, Polytope& out,
                  double tol = 1e-9);

}  // namespace vigil::geo
