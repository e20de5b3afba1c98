// C.a safety zone and C.b minimum distance with exact lower-bound pruning. See
// safety_distance.hpp.
#include "shared/pipeline/safety_distance.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::pipeline {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finite_nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

bool rotation_ok(const geo::Pose& pose) {
  if (!pose.matrix().allFinite()) return false;
  const geo::Mat3 r = pose.linear();
  return (r.transpose() * r).isApprox(geo::Mat3::Identity(), 1e-6) && r.determinant() > 0.0;
}

// Gap between two boxes (0 when they overlap); NaN stays NaN (never prunes).
double gap(const geo::Aabb& a, const geo::Aabb& b) {
  const geo::Vec3 d = (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0);
  return d.norm();
}

// Gap between a sphere and a box.
double gap(const geo::Sphere& s, const geo::Aabb& b) {
  const geo::Vec3 d = (b.min - s.center).cwiseMax(s.center - b.max).cwiseMax(0.0);
  return std::max(d.norm() - s.radius, 0.0);
}

struct Candidate {
  double bound = 0.0;
  int index = 0;
};

void sort_by_bound(Candidate* c, std::size_t n) {
  std::sort(c, c + n, [](const Candidate& a, const Candidate& b) { return a.bound < b.bound; });
}

ZoneDistance invalid_result(int object) {
  ZoneDistance r;
  r.distance = 0.0;
  r.valid = false;
  r.intersecting = true;
  r.object = object;
  return r;
}

}  // namespace

geo::ShapeRef ZonePrimitive::core() const {
  switch (kind) {
    case robot::PrimitiveKind::kCapsule:
      return &capsule;
    case robot::PrimitiveKind::kBox:
      return &box;
    case robot::PrimitiveKind::kSphere:
      break;
  }
  return &sphere;
}

bool build_safety_zone(const robot::RobotGeometry& g, double margin_m, SafetyZone& zone) {
  zone.valid = false;
  zone.count = 0;
  zone.margin_m = margin_m;
  if (g.count < 1 || g.count > robot::kMaxPrimitives || !finite_nonneg(margin_m)) return false;
  for (int k = 0; k < g.count; ++k) {
    const robot::WorldPrimitive& w = g.primitives[static_cast<std::size_t>(k)];
    ZonePrimitive& z = zone.primitives[static_cast<std::size_t>(k)];
    z = ZonePrimitive{};
    z.kind = w.kind;
    z.link = w.link;
    z.bounds = geo::Aabb{};
    switch (w.kind) {
      case robot::PrimitiveKind::kCapsule: {
        const geo::Capsule& c = w.capsule;
        if (!c.a.allFinite() || !c.b.allFinite() || !finite_nonneg(c.radius)) return false;
        z.capsule = {c.a, c.b, c.radius + margin_m};
        const geo::Vec3 r = geo::Vec3::Constant(z.capsule.radius);
        z.bound = {0.5 * (c.a + c.b), 0.5 * (c.b - c.a).norm() + z.capsule.radius};
        z.bounds.min = c.a.cwiseMin(c.b) - r;
        z.bounds.max = c.a.cwiseMax(c.b) + r;
        break;
      }
      case robot::PrimitiveKind::kSphere: {
        const geo::Sphere& s = w.sphere;
        if (!s.center.allFinite() || !finite_nonneg(s.radius)) return false;
        z.sphere = {s.center, s.radius + margin_m};
        z.bound = z.sphere;
        z.bounds.min = s.center - geo::Vec3::Constant(z.sphere.radius);
        z.bounds.max = s.center + geo::Vec3::Constant(z.sphere.radius);
        break;
      }
      case robot::PrimitiveKind::kBox: {
        const geo::Box& b = w.box;
        if (!rotation_ok(b.pose) || !b.half_extents.allFinite() ||
            !(b.half_extents.array() >= 0.0).all())
          return false;
        z.box = b;
        z.rounding_m = margin_m;
        const geo::Vec3 c = b.pose.translation();
        z.bound = {c, b.half_extents.norm() + margin_m};
        // World half extents of the rotated box: |R| h.
        const geo::Vec3 e =
            b.pose.linear().cwiseAbs() * b.half_extents + geo::Vec3::Constant(margin_m);
        z.bounds.min = c - e;
        z.bounds.max = c + e;
        break;
      }
      default:
        return false;
    }
  }
  zone.count = g.count;
  zone.valid = true;
  return true;
}

double zone_lower_bound(const SafetyZone& zone, const geo::Aabb& box) {
  double smallest = kInf;
  const int n = std::clamp(zone.count, 0, static_cast<int>(robot::kMaxPrimitives));
  for (int k = 0; k < n; ++k) {
    const ZonePrimitive& z = zone.primitives[static_cast<std::size_t>(k)];
    const double b = std::max(gap(z.bounds, box), gap(z.bound, box));
    if (std::isnan(b)) return 0.0;  // bad input bounds nothing
    smallest = std::min(smallest, b);
  }
  return smallest;
}

ZoneDistance minimum_distance(const SafetyZone& zone, std::span<const geo::Polytope* const> objects,
                              std::span<const wire::ObjectKind> kinds, bool detected_only) {
  if (!zone.valid || zone.count < 1 || zone.count > robot::kMaxPrimitives)
    return invalid_result(-1);
  if (!kinds.empty() && kinds.size() != objects.size()) return invalid_result(-1);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i] == nullptr) return invalid_result(static_cast<int>(i));
    if (!kinds.empty() && !wire::valid_object_kind(static_cast<std::uint8_t>(kinds[i])))
      return invalid_result(static_cast<int>(i));
  }
  auto kind_of = [&](std::size_t i) {
    return kinds.empty() ? wire::ObjectKind::kDetected : kinds[i];
  };

  ZoneDistance best;
  const std::size_t p_count = static_cast<std::size_t>(zone.count);
  std::array<Candidate, kSortChunk> order;  // index: the slot in bounds
  std::array<std::array<double, robot::kMaxPrimitives>, kSortChunk> bounds;
  std::array<int, kSortChunk> object_of;
  std::array<Candidate, robot::kMaxPrimitives> prims;  // index: the primitive

  for (std::size_t first = 0; first < objects.size(); first += kSortChunk) {
    const std::size_t last = std::min(objects.size(), first + kSortChunk);
    // Lower bounds of every pair of the chunk; objects by their smallest.
    std::size_t n = 0;
    for (std::size_t i = first; i < last; ++i) {
      const geo::Polytope& obj = *objects[i];
      const wire::ObjectKind kind = kind_of(i);
      if (kind == wire::ObjectKind::kRobot || obj.empty() ||
          (detected_only && kind == wire::ObjectKind::kUnseen))
        continue;
      ++best.objects;
      const geo::Aabb box = obj.bounds();
      double smallest = kInf;
      for (std::size_t k = 0; k < p_count; ++k) {
        const ZonePrimitive& z = zone.primitives[k];
        // Both gaps are valid lower bounds. A NaN (bad input) must never prune: it becomes
        // -inf, which every comparison below keeps.
        double b = std::max(gap(z.bounds, box), gap(z.bound, box));
        if (std::isnan(b)) b = -kInf;
        bounds[n][k] = b;
        smallest = std::min(smallest, b);
      }
      order[n] = {smallest, static_cast<int>(n)};
      object_of[n] = static_cast<int>(i);
      ++n;
    }
    sort_by_bound(order.data(), n);
    for (std::size_t j = 0; j < n; ++j) {
      if (order[j].bound >= best.distance) {  // sorted: no later object of the chunk can help
        best.pairs_pruned += static_cast<int>((n - j) * p_count);
        break;
      }
      const std::size_t slot = static_cast<std::size_t>(order[j].index);
      const int i = object_of[slot];
      const geo::Polytope* obj = objects[static_cast<std::size_t>(i)];
      for (std::size_t k = 0; k < p_count; ++k)
        prims[k] = {bounds[slot][k], static_cast<int>(k)};
      sort_by_bound(prims.data(), p_count);
      for (std::size_t m = 0; m < p_count; ++m) {
        if (prims[m].bound >= best.distance) {
          best.pairs_pruned += static_cast<int>(p_count - m);
          break;
        }
        const ZonePrimitive& z = zone.primitives[static_cast<std::size_t>(prims[m].index)];
        const geo::DistanceResult r = geo::distance(z.core(), obj);
        ++best.pairs_evaluated;
        best.converged = best.converged && r.converged;
        // The rounded box: max(0, d - rounding); capsules and spheres have rounding 0.
        const double d = std::max(r.distance - z.rounding_m, 0.0);
        if (!(d < best.distance)) continue;
        best.distance = d;
        best.object = i;
        best.primitive = prims[m].index;
        best.unseen = kind_of(static_cast<std::size_t>(i)) == wire::ObjectKind::kUnseen;
        best.intersecting = d == 0.0;
        best.object_point = r.point_b;
        if (d == 0.0) {
          // Overlap: a point of both. GJK's overlap point, or (rounded box) the object's closest
          // point, which lies within the rounding of the box.
          best.robot_point = r.intersecting ? r.point_a : r.point_b;
          if (r.intersecting) best.object_point = r.point_a;
        } else if (z.rounding_m > 0.0) {
          // Move the box's closest point toward the object by the rounding.
          best.robot_point = r.point_a + (r.point_b - r.point_a) * (z.rounding_m / r.distance);
        } else {
          best.robot_point = r.point_a;
        }
      }
    }
  }
  return best;
}

}  // namespace vigil::pipeline
