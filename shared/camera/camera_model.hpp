#pragma once
// Pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3) and camera-to-world pose.
// Camera frame as OpenCV: x right, y down, z forward (optical axis). Pixel centres at integers.
#include <cstdint>
#include <optional>

#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::cam {

enum class SensorType : std::uint8_t { kPmd, kColour };

struct Intrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  // OpenCV order: (k1, k2, p1, p2, k3)
};

struct CameraModel {
  SensorType type = SensorType::kPmd;
  Intrinsics intrinsics;
  geo::Pose camera_to_world = geo::Pose::Identity();
  double near_m = 0.1;  // view volume bounds along the optical axis (z in the camera frame)
  double far_m = 7.5;
  double fps = 10.0;

  // World point -> distorted pixel. nullopt when the point is not in front of the camera.
  std::optional<geo::Vec2> project(const geo::Vec3& world) const;
  // Distorted pixel -> unit ray direction in the world frame (iterative undistortion).
  geo::Vec3 ray_world(const geo::Vec2& pixel) const;
  // Distorted pixel -> ray direction in the camera frame, normalised to z = 1.
  geo::Vec3 ray_camera(const geo::Vec2& pixel) const;
  // Pixel + range (metres along the ray from the focal point, as a time-of-flight camera
  // measures it) -> world point.
  geo::Vec3 back_project(const geo::Vec2& pixel, double range_m) const;
  geo::Vec3 focal_point() const { return camera_to_world.translation(); }

  // View volume: convex polytope of the points between near_m and far_m (camera z) whose
  // projection lies inside the image. With distortion the true volume has curved sides; this
  // polytope lies inside it (every point of it is seen), so space outside it is "unseen".
  // Needs capacity for 8 vertices and 6 planes.
  void view_volume(geo::Polytope& out) const;
};

// Presets for the paper's sensors, looking along +z of camera_to_world.
// PMD vision 19k: 160x120, 40 deg horizontal aperture, up to 10 fps, unambiguous range 7.5 m.
CameraModel pmd_vision_19k(const geo::Pose& camera_to_world);
// FireWire colour camera: 640x480 Bayer RGGB 8 bit, 90 deg horizontal aperture, up to 30 fps.
CameraModel colour_firewire(const geo::Pose& camera_to_world);

// Camera-to-world pose of a camera at `position` looking at `target`, image "up" as close to
// world +z as possible (world z is up in the workcell).
geo::Pose look_at(const geo::Vec3& position, const geo::Vec3& target);

}  // namespace vigil::cam
