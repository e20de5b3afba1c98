#pragma once
// Fixed-size geometric primitives shared by every step of the pipeline. SI units (metres).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vigil::geo {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Pose = Eigen::Isometry3d;  // rigid transform, e.g. link-to-world

// Half-space {x : normal . x <= offset}; normal has unit length.
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;
  double signed_distance(const Vec3& p) const { return normal.dot(p) - offset; }
};

// Axis-aligned bounding box; empty when min > max on any axis (the default).
struct Aabb {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());

  bool empty() const { return (min.array() > max.array()).any(); }
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb& o) {
    min = min.cwiseMin(o.min);
    max = max.cwiseMax(o.max);
  }
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  // o lies within this box (closed; a polytope is inside a box iff its bounding box is).
  bool contains(const Aabb& o) const {
    return (o.min.array() >= min.array()).all() && (o.max.array() <= max.array()).all();
  }
  bool intersects(const Aabb& o) const {
    return !empty() && !o.empty() && (min.array() <= o.max.array()).all() &&
           (o.min.array() <= max.array()).all();
  }
  Vec3 center() const { return 0.5 * (min + max); }
  Vec3 size() const { return max - min; }
};

struct Sphere {
  Vec3 center = Vec3::Zero();
  double radius = 0.0;
};

// All points within `radius` of the segment a-b.
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;
};

// Oriented box: `pose` maps box-local coordinates to world, extents are half sizes.
struct Box {
  Pose pose = Pose::Identity();
  Vec3 half_extents = Vec3::Zero();
};

// Solid cylinder around the local z axis of `pose`, z in [-half_height, half_height].
// Used for ground truth (the simulated human); the pipeline uses capsules.
struct Cylinder {
  Pose pose = Pose::Identity();
  double radius = 0.0;
  double half_height = 0.0;
};

}  // namespace vigil::geo
