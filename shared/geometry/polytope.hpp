#pragma once
// Convex polytope with fixed capacity, kept as both vertices (V-rep) and face planes (H-rep).
// Polytope is capacity-erased (ETL style): algorithms take Polytope& and never depend on the
// capacity the board chose; FixedPolytope<V, F> owns the storage. No heap, ever.
#include <array>
#include <cstddef>
#include <span>

#include "shared/geometry/types.hpp"

namespace vigil::geo {

class Polytope {
 public:
  Polytope(const Polytope&) = delete;
  Polytope& operator=(const Polytope& other) { return assign(other); }

  std::span<const Vec3> vertices() const { return {vertices_, vertex_count_}; }
  std::span<const Plane> planes() const { return {planes_, plane_count_}; }
  std::span<Vec3> mutable_vertices() { return {vertices_, vertex_count_}; }
  std::size_t vertex_capacity() const { return vertex_capacity_; }
  std::size_t plane_capacity() const { return plane_capacity_; }

  // An empty polytope has no vertices (the empty set).
  bool empty() const { return vertex_count_ == 0; }
  void clear() {
    vertex_count_ = 0;
    plane_count_ = 0;
  }
  // Return false (and change nothing) when the capacity is exhausted.
  bool push_vertex(const Vec3& v) {
    if (vertex_count_ == vertex_capacity_) return false;
    vertices_[vertex_count_++] = v;
    return true;
  }
  bool push_plane(const Plane& p) {
    if (plane_count_ == plane_capacity_) return false;
    planes_[plane_count_++] = p;
    return true;
  }

  // Copies other; returns *this. Truncation cannot happen silently: if other does not fit, this
  // becomes the bounding box of other (a conservative superset; every FixedPolytope has room
  // for a box). Check fits(other) first where the difference matters.
  Polytope& assign(const Polytope& other);

  bool fits(const Polytope& other) const {
    return other.vertex_count_ <= vertex_capacity_ && other.plane_count_ <= plane_capacity_;
  }

  Aabb bounds() const;
  // True when every plane has p on its inner side within tol (metres).
  bool contains(const Vec3& p, double tol = 1e-9) const;

  // Replace the contents with the box [b.min, b.max] (8 vertices, 6 planes).
  // Returns false if the capacity is below 8 vertices / 6 planes.
  bool set_aabb(const Aabb& b);

 protected:
  Polytope(Vec3* v, std::size_t vcap, Plane* p, std::size_t pcap)
      : vertices_(v), planes_(p), vertex_capacity_(vcap), plane_capacity_(pcap) {}
  ~Polytope() = default;

 private:
  Vec3* vertices_;
  Plane* planes_;
  std::size_t vertex_capacity_;
  std::size_t plane_capacity_;
  std::size_t vertex_count_ = 0;
  std::size_t plane_count_ = 0;
};

namespace detail {
// Storage is a base listed before Polytope so it is constructed before Polytope points into it.
template <std::size_t MaxVertices, std::size_t MaxPlanes>
struct PolytopeStorage {
  std::array<Vec3, MaxVertices> vbuf;
  std::array<Plane, MaxPlanes> pbuf;
};
}  // namespace detail

template <std::size_t MaxVertices, std::size_t MaxPlanes>
class FixedPolytope final : private detail::PolytopeStorage<MaxVertices, MaxPlanes>,
                            public Polytope {
  using Storage = detail::PolytopeStorage<MaxVertices, MaxPlanes>;

 public:
  FixedPolytope()
      : Storage{}, Polytope(Storage::vbuf.data(), MaxVertices, Storage::pbuf.data(), MaxPlanes) {}
  FixedPolytope(const FixedPolytope& o) : FixedPolytope() { assign(o); }
  FixedPolytope& operator=(const FixedPolytope& o) {
    assign(o);
    return *this;
  }
  FixedPolytope& operator=(const Polytope& o) {
    assign(o);
    return *this;
  }
};

// A polytope over caller-owned storage, for capacities chosen at run time (from a board file).
// The storage must outlive it.
class SpanPolytope final : public Polytope {
 public:
  SpanPolytope(std::span<Vec3> vertices, std::span<Plane> planes)
      : Polytope(vertices.data(), vertices.size(), planes.data(), planes.size()) {}
  SpanPolytope(const SpanPolytope&) = delete;
  SpanPolytope& operator=(const Polytope& o) {
    assign(o);
    return *this;
  }
};

}  // namespace vigil::geo
