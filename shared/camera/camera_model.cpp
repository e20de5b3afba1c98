#include "shared/camera/camera_model.hpp"

#include <cmath>
#include <stdexcept>

#include "shared/camera/distortion.hpp"

namespace vigil::cam {

std::optional<geo::Vec2> CameraModel::project_camera(const geo::Vec3& p) const {
  const Intrinsics& k = intrinsics;
  if (!(p.z() > 0.0) || !valid(k)) return std::nullopt;  // !(>) also catches NaN
  const geo::Vec2 n(p.x() / p.z(), p.y() / p.z());
  if (!radially_monotonic(k, n.squaredNorm())) return std::nullopt;
  const geo::Vec2 d = distort(k, n);
  const geo::Vec2 px(k.fx * d.x() + k.cx, k.fy * d.y() + k.cy);
  if (!px.allFinite()) return std::nullopt;
  return px;
}

std::optional<geo::Vec2> CameraModel::project(const geo::Vec3& world) const {
  // Isometry inverse: transposed rotation, no general 4x4 inversion.
  const geo::Mat3 r = camera_to_world.linear();
  return project_camera(r.transpose() * (world - camera_to_world.translation()));
}

bool CameraModel::in_image(const geo::Vec2& px) const {
  return px.x() >= -0.5 && px.x() <= intrinsics.width - 0.5 && px.y() >= -0.5 &&
         px.y() <= intrinsics.height - 0.5;
}

geo::Vec3 CameraModel::ray_camera(const geo::Vec2& pixel) const {
  const Intrinsics& k = intrinsics;
  const geo::Vec2 d((pixel.x() - k.cx) / k.fx, (pixel.y() - k.cy) / k.fy);
  const geo::Vec2 n = undistort(k, d);
  return {n.x(), n.y(), 1.0};
}

geo::Vec3 CameraModel::ray_world(const geo::Vec2& pixel) const {
  return camera_to_world.linear() * ray_camera(pixel).normalized();
}

geo::Vec3 CameraModel::back_project(const geo::Vec2& pixel, double range_m) const {
  return focal_point() + range_m * ray_world(pixel);
}

geo::Pose look_at(const geo::Vec3& position, const geo::Vec3& target) {
  const geo::Vec3 forward = target - position;
  const double len = forward.norm();
  if (!position.allFinite() || !target.allFinite() || !(len > 1e-12)) {
    throw std::invalid_argument("look_at: position and target must be finite and distinct");
  }
  const geo::Vec3 z = forward / len;
  // Image up (-y) is world +z with its component along z removed, so x = y cross z = z cross
  // (world +z). The cross product form stays accurate close to vertical (no cancellation).
  geo::Vec3 x = z.cross(geo::Vec3::UnitZ());
  const double sin_tilt = x.norm();
  if (sin_tilt < 1e-9) {
    // Straight down (or up): world +z gives no direction in the image plane. Down: camera x =
    // world +x, so image up is world +y; up: camera x = world -x.
    x = z.z() < 0.0 ? geo::Vec3::UnitX() : geo::Vec3(-geo::Vec3::UnitX());
    x = (x - x.dot(z) * z)
            .normalized();  // exactly perpendicular also when z is only nearly vertical
  } else {
    x /= sin_tilt;
  }
  const geo::Vec3 y = z.cross(x);  // right-handed: x cross y = z
  geo::Pose pose = geo::Pose::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

}  // namespace vigil::cam
