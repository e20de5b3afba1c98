#pragma once
// Shared by the geometry tests, oracles and benchmarks: seeded random points, rotations and
// poses, and closed-form membership of the primitive shapes (independent of the code under
// test). Pure C++ and Eigen (no qhull or FCL): usable by the test_*.cpp that also run on aarch64.
#include <algorithm>
#include <cmath>
#include <random>

#include "shared/geometry/distance.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::geo::testutil {

// Deterministic random geometry from one seed (std::mt19937, so the sequences are the same on
// every platform for the engine; the distributions are libstdc++'s).
class RandomGeometry {
 public:
  explicit RandomGeometry(unsigned seed) : gen_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(gen_); }
  // Uniform in the cube [-r, r]^3.
  Vec3 point(double r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
  // Uniformly distributed rotation (normalised Gaussian quaternion).
  Mat3 rotation() {
    std::normal_distribution<> g;
    return Eigen::Quaterniond(g(gen_), g(gen_), g(gen_), g(gen_)).normalized().matrix();
  }
  // Random rotation, translation uniform in [-r, r]^3.
  Pose pose(double r) {
    Pose p = Pose::Identity();
    p.linear() = rotation();
    p.translation() = point(r);
    return p;
  }
  std::mt19937& engine() { return gen_; }

 private:
  std::mt19937 gen_;
};

// Distance from p to the segment a-b (a point when a == b).
inline double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 t = b - a;
  const double tt = t.squaredNorm();
  const double u = tt > 0.0 ? std::clamp((p - a).dot(t) / tt, 0.0, 1.0) : 0.0;
  return (p - (a + u * t)).norm();
}

// Closed-form membership, within tol.
inline bool contains(const Sphere& s, const Vec3& p, double tol) {
  return (p - s.center).norm() <= s.radius + tol;
}
inline bool contains(const Capsule& c, const Vec3& p, double tol) {
  return segment_distance(p, c.a, c.b) <= c.radius + tol;
}
inline bool contains(const Box& b, const Vec3& p, double tol) {
  const Vec3 l = b.pose.inverse() * p;
  return (l.cwiseAbs().array() <= b.half_extents.array() + tol).all();
}
inline bool contains(const Cylinder& c, const Vec3& p, double tol) {
  const Vec3 l = c.pose.inverse() * p;
  return std::hypot(l.x(), l.y()) <= c.radius + tol && std::abs(l.z()) <= c.half_height + tol;
}

inline bool contains(const Polytope& p, const Vec3& x, double tol) {
  return p.contains(x, tol);
}

// One of a shape holder's members by kind, the index in ShapeRef (0 sphere, 1 capsule, 2 box,
// 3 cylinder, otherwise the polytope).
inline ShapeRef shape_ref(int kind, const Sphere& sphere, const Capsule& capsule, const Box& box,
                          const Cylinder& cylinder, const Polytope& polytope) {
  switch (kind) {
    case 0:
      return &sphere;
    case 1:
      return &capsule;
    case 2:
      return &box;
    case 3:
      return &cylinder;
    default:
      return &polytope;
  }
}

}  // namespace vigil::geo::testutil
