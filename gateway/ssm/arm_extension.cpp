// Arm extension from the robot's collision geometry (see arm_extension.hpp).
#include "gateway/ssm/arm_extension.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::ssm {
namespace {

double horizontal(const geo::Vec3& p, const geo::Vec3& axis) {
  return std::hypot(p.x() - axis.x(), p.y() - axis.y());
}

}  // namespace

double arm_reach_m(const robot::KinematicModel& model, const robot::RobotGeometry& g) {
  const geo::Vec3 axis = model.base_to_world.translation();
  double reach = 0.0;
  for (int i = 0; i < g.count; ++i) {
    const robot::WorldPrimitive& w = g.primitives[static_cast<std::size_t>(i)];
    double r = 0.0;
    switch (w.kind) {
      case robot::PrimitiveKind::kCapsule:
        r = std::max(horizontal(w.capsule.a, axis), horizontal(w.capsule.b, axis)) +
            w.capsule.radius;
        break;
      case robot::PrimitiveKind::kSphere:
        r = horizontal(w.sphere.center, axis) + w.sphere.radius;
        break;
      case robot::PrimitiveKind::kBox:
        for (int c = 0; c < 8; ++c) {
          const geo::Vec3 local((c & 1) ? w.box.half_extents.x() : -w.box.half_extents.x(),
                                (c & 2) ? w.box.half_extents.y() : -w.box.half_extents.y(),
                                (c & 4) ? w.box.half_extents.z() : -w.box.half_extents.z());
          r = std::max(r, horizontal(w.box.pose * local, axis));
        }
        break;
    }
    if (std::isnan(r)) return r;
    reach = std::max(reach, r);
  }
  return reach;
}

double arm_extension(const robot::KinematicModel& model, const robot::RobotGeometry& g,
                     double reach_m) {
  const double r = arm_reach_m(model, g);
  if (std::isnan(r) || !(reach_m > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return std::clamp(r / reach_m, 0.0, 1.0);
}

}  // namespace vigil::ssm
