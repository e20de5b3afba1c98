#include "shared/geometry/support.hpp"

#include <cmath>

namespace vigil::geo::detail {
namespace {

// Support functions of the cores. dir need not be normalised; ties go to the positive side.
// A pose's linear part is used through its transpose for the direction, which is the exact support
// of the mapped shape for any linear part (not only rotations).

void support_point(const void* obj, const ccd_vec3_t* /*dir*/, ccd_vec3_t* out) {
  to_ccd(static_cast<const Sphere*>(obj)->center, out);
}

void support_segment(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& c = *static_cast<const Capsule*>(obj);
  const Vec3 d = from_ccd(*dir);
  to_ccd(d.dot(c.b - c.a) > 0.0 ? c.b : c.a, out);
}

void support_box(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& b = *static_cast<const Box*>(obj);
  const Vec3 local = b.pose.linear().transpose() * from_ccd(*dir);
  const Vec3& h = b.half_extents;
  const Vec3 corner(local.x() >= 0.0 ? h.x() : -h.x(), local.y() >= 0.0 ? h.y() : -h.y(),
                    local.z() >= 0.0 ? h.z() : -h.z());
  to_ccd(b.pose.linear() * corner + b.pose.translation(), out);
}

void support_cylinder(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& c = *static_cast<const Cylinder*>(obj);
  const Vec3 local = c.pose.linear().transpose() * from_ccd(*dir);
  Vec3 p(0.0, 0.0, local.z() >= 0.0 ? c.half_height : -c.half_height);
  double radial = std::sqrt(local.x() * local.x() + local.y() * local.y());
  if (radial == 0.0) radial = std::hypot(local.x(), local.y());  // squares underflowed
  // Direction along the axis: the cap centre is a support point (the whole cap is).
  if (radial > 0.0) {
    p.x() = c.radius * local.x() / radial;
    p.y() = c.radius * local.y() / radial;
  }
  to_ccd(c.pose.linear() * p + c.pose.translation(), out);
}

void support_polytope(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto v = static_cast<const Polytope*>(obj)->vertices();
  const Vec3 d = from_ccd(*dir);
  std::size_t best = 0;
  double best_dot = d.dot(v[0]);
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double s = d.dot(v[i]);
    if (s > best_dot) {
      best_dot = s;
      best = i;
    }
  }
  to_ccd(v[best], out);
}

bool finite_size(double x) {
  return std::isfinite(x) && x >= 0.0;
}
bool finite_pose(const Pose& p) {
  return p.matrix().allFinite();
}

CoreShape invalid() {
  CoreShape s;
  s.state = CoreShape::State::kInvalid;
  return s;
}

CoreShape make(const Sphere* s) {
  if (s == nullptr || !s->center.allFinite() || !finite_size(s->radius)) return invalid();
  return {support_point, s, s->radius, s->center, CoreShape::State::kOk};
}

CoreShape make(const Capsule* c) {
  if (c == nullptr || !c->a.allFinite() || !c->b.allFinite() || !finite_size(c->radius)) {
    return invalid();
  }
  return {support_segment, c, c->radius, 0.5 * (c->a + c->b), CoreShape::State::kOk};
}

CoreShape make(const Box* b) {
  if (b == nullptr || !finite_pose(b->pose) || !b->half_extents.allFinite() ||
      (b->half_extents.array() < 0.0).any()) {
    return invalid();
  }
  return {support_box, b, 0.0, b->pose.translation(), CoreShape::State::kOk};
}

CoreShape make(const Cylinder* c) {
  if (c == nullptr || !finite_pose(c->pose) || !finite_size(c->radius) ||
      !finite_size(c->half_height)) {
    return invalid();
  }
  return {support_cylinder, c, 0.0, c->pose.translation(), CoreShape::State::kOk};
}

CoreShape make(const Polytope* p) {
  if (p == nullptr) return invalid();
  if (p->empty()) {
    CoreShape s;
    s.state = CoreShape::State::kEmpty;
    return s;
  }
  // One pass gives the seed point and the finiteness check: a NaN or inf coordinate anywhere
  // makes the sum non-finite (a support scan would silently skip a NaN vertex).
  Vec3 sum = Vec3::Zero();
  for (const Vec3& v : p->vertices())
    sum += v;
  if (!sum.allFinite()) return invalid();
  return {support_polytope, p, 0.0, sum / static_cast<double>(p->vertices().size()),
          CoreShape::State::kOk};
}

}  // namespace

CoreShape make_core(ShapeRef shape) {
  return std::visit([](auto* s) { return make(s); }, shape);
}

void full_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& s = *static_cast<const CoreShape*>(obj);
  s.support(s.object, dir, out);
  if (s.margin > 0.0) {
    const Vec3 d = from_ccd(*dir);
    const double len = d.norm();
    if (len > 0.0) to_ccd(from_ccd(*out) + (s.margin / len) * d, out);
  }
}

}  // namespace vigil::geo::detail
