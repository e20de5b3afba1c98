#include "shared/geometry/polytope.hpp"

namespace vigil::geo {

Polytope& Polytope::assign(const Polytope& other) {
  if (this == &other) return *this;
  if (other.vertex_count_ <= vertex_capacity_ && other.plane_count_ <= plane_capacity_) {
    vertex_count_ = other.vertex_count_;
    plane_count_ = other.plane_count_;
    for (std::size_t i = 0; i < vertex_count_; ++i)
      vertices_[i] = other.vertices_[i];
    for (std::size_t i = 0; i < plane_count_; ++i)
      planes_[i] = other.planes_[i];
    return *this;
  }
  // Does not fit: grow to the bounding box rather than drop vertices (conservative).
  if (!set_aabb(other.bounds())) clear();
  return *this;
}

Aabb Polytope::bounds() const {
  Aabb b;
  for (std::size_t i = 0; i < vertex_count_; ++i)
    b.extend(vertices_[i]);
  return b;
}

bool Polytope::contains(const Vec3& p, double tol) const {
  if (empty()) return false;
  for (std::size_t i = 0; i < plane_count_; ++i) {
    if (planes_[i].signed_distance(p) > tol) return false;
  }
  return true;
}

bool Polytope::set_aabb(const Aabb& b) {
  if (vertex_capacity_ < 8 || plane_capacity_ < 6) return false;
  clear();
  if (b.empty()) return true;
  for (int i = 0; i < 8; ++i) {
    push_vertex(Vec3((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(),
                     (i & 4) ? b.max.z() : b.min.z()));
  }
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 n = Vec3::Zero();
    n[axis] = 1.0;
    push_plane({n, b.max[axis]});
    push_plane({-n, -b.min[axis]});
  }
  return true;
}

}  // namespace vigil::geo
