#pragma once
// Internal to the GJK distance: every shape as GJK sees it, a convex core set given by a libccd
// support function (ccd_support_fn) plus a margin (radius) around it. Sphere = point + radius,
// capsule = segment + radius; box, cylinder and polytope have no margin.
#include <ccd/ccd.h>

#include "shared/geometry/distance.hpp"

namespace vigil::geo::detail {

struct CoreShape {
  enum class State { kOk, kEmpty, kInvalid };

  ccd_support_fn support = nullptr;  // support point of the core in a direction (not normalised)
  const void* object = nullptr;      // the shape, passed to support
  double margin = 0.0;               // radius around the core, >= 0
  Vec3 center = Vec3::Zero();        // a point of the core's hull, seeds the first direction
  State state = State::kOk;
};

// Checks the shape (null, non-finite, negative sizes -> kInvalid; empty polytope -> kEmpty).
// O(1), polytope O(vertices). Allocates nothing.
CoreShape make_core(ShapeRef shape);

inline void to_ccd(const Vec3& p, ccd_vec3_t* out) {
  ccdVec3Set(out, p.x(), p.y(), p.z());
}
inline Vec3 from_ccd(const ccd_vec3_t& c) {
  return {c.v[0], c.v[1], c.v[2]};
}

// Support point of the core of s in direction dir.
inline Vec3 core_support(const CoreShape& s, const Vec3& dir) {
  ccd_vec3_t d;
  ccd_vec3_t out;
  to_ccd(dir, &d);
  s.support(s.object, &d, &out);
  return from_ccd(out);
}

// Support of the full shape (core + margin) with the ccd_support_fn signature; obj is a
// const CoreShape*. Used by libccd's intersection test.
void full_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out);

}  // namespace vigil::geo::detail
