#pragma once
// Helpers for the fusion tests: synthetic cameras made of axis-aligned boxes (whose
// intersections and distances have closed forms, the independent oracle), and a spherical robot.
#include <memory>
#include <vector>

#include "gateway/fusion/fusion.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/pipeline/safety_distance.hpp"

namespace vigil::fusion::test {

using BoxPoly = geo::FixedPolytope<64, 64>;

inline geo::Aabb box(const geo::Vec3& lo, const geo::Vec3& hi) {
  geo::Aabb b;
  b.min = lo;
  b.max = hi;
  return b;
}

// One synthetic camera: pieces are boxes (or any polytope copied in).
struct TestCamera {
  std::uint16_t id = 0;
  int level = 4;
  std::uint64_t capture_ns = 0;
  std::vector<std::unique_ptr<BoxPoly>> polys;
  std::vector<Piece> pieces;
  std::vector<geo::Aabb> boxes;  // the oracle's copy

  void add(const geo::Aabb& b, PieceKind kind) {
    polys.push_back(std::make_unique<BoxPoly>());
    polys.back()->set_aabb(b);
    boxes.push_back(b);
    pieces.push_back({polys.back().get(), kind, b});  // the unique_ptr keeps the address
  }
  CameraOccupancy occupancy() const {
    CameraOccupancy o;
    o.camera_id = id;
    o.level = level;
    o.capture_ns = capture_ns;
    o.pieces = pieces;
    o.valid = true;
    return o;
  }
};

// A robot made of one sphere; the zone is it grown by margin.
inline pipeline::SafetyZone sphere_zone(const geo::Vec3& c, double radius, double margin = 0.0) {
  robot::RobotGeometry g;
  g.count = 1;
  g.primitives[0].kind = robot::PrimitiveKind::kSphere;
  g.primitives[0].link = 0;
  g.primitives[0].sphere = {c, radius};
  pipeline::SafetyZone z;
  pipeline::build_safety_zone(g, margin, z);
  return z;
}

// Closed forms: box intersection, distance from a sphere to a box, box volume.
inline geo::Aabb meet(const geo::Aabb& a, const geo::Aabb& b) {
  geo::Aabb c;
  c.min = a.min.cwiseMax(b.min);
  c.max = a.max.cwiseMin(b.max);
  return c;
}
inline bool solid(const geo::Aabb& b) {
  return ((b.max - b.min).array() > 1e-9).all();
}
inline double sphere_box_distance(const geo::Vec3& c, double r, const geo::Aabb& b) {
  const geo::Vec3 q = c.cwiseMax(b.min).cwiseMin(b.max);
  return std::max(0.0, (q - c).norm() - r);
}
inline double box_volume(const geo::Aabb& b) {
  return solid(b) ? (b.max - b.min).prod() : 0.0;
}

inline FusionConfig test_config() {
  FusionConfig c;
  c.monitored_volume = box({-3, -3, 0}, {3, 3, 3});
  c.max_cameras = 6;
  c.max_pieces_per_camera = 64;
  return c;
}

}  // namespace vigil::fusion::test
