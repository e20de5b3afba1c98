#include "gateway/fusion/grow.hpp"

#include <cmath>

namespace vigil::fusion {

geo::Aabb grow_box(const geo::Aabb& b, double r) {
  if (b.empty()) return b;
  geo::Aabb g;
  g.min = b.min.array() - r;
  g.max = b.max.array() + r;
  return g;
}

geo::Aabb intersect_boxes(const geo::Aabb& a, const geo::Aabb& b) {
  geo::Aabb c;
  c.min = a.min.cwiseMax(b.min);
  c.max = a.max.cwiseMin(b.max);
  return c;
}

geo::ClipStatus grow_polytope(const geo::Polytope& p, double r, const geo::Aabb& clip_box,
                              std::span<geo::Plane> plane_buffer, geo::ClipScratch& scratch,
                              geo::Polytope& out) {
  if (!std::isfinite(r) || r < 0.0 || !clip_box.min.allFinite() || !clip_box.max.allFinite()) {
    out.clear();
    return geo::ClipStatus::kInvalidInput;
  }
  const geo::Aabb pb = p.bounds();
  if (pb.empty()) {
    out.clear();
    return p.empty() ? geo::ClipStatus::kEmpty : geo::ClipStatus::kInvalidInput;
  }
  const geo::Aabb bound = intersect_boxes(grow_box(pb, r), clip_box);
  const std::span<const geo::Plane> planes = p.planes();
  std::size_t n = 0;
  if (planes.size() <= plane_buffer.size()) {
    for (const geo::Plane& q : planes) {
      plane_buffer[n].normal = q.normal;
      plane_buffer[n].offset = q.offset + r * q.normal.norm();
      ++n;
    }
  }
  // Without (room for) the planes: the grown, clipped box, a superset.
  return geo::polytope_from_planes(std::span<const geo::Plane>(plane_buffer.data(), n), bound,
                                   scratch, out);
}

}  // namespace vigil::fusion
