#pragma once
// Pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3) and camera-to-world pose.
// Camera frame as OpenCV: x right, y down, z forward (optical axis). Pixel centres at integers;
// the sensor area is [-0.5, width - 0.5] x [-0.5, height - 0.5]. All members are allocation-free.
// Distortion model details and its inverse: distortion.hpp.
#include <cstdint>
#include <limits>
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
  // Largest trustworthy range (distance from the focal point), e.g. a time-of-flight camera's
  // unambiguous range; infinity when the sensor has none. The view volume stays inside it.
  double max_range_m = std::numeric_limits<double>::infinity();
  double fps = 10.0;

  // World point -> distorted pixel. nullopt when the point is not in front of the camera (z <= 0),
  // when it lies beyond the radius where the distortion model folds back (see
  // radially_monotonic() in distortion.hpp: there cv::projectPoints would put points from far
  // outside the field of view into the image), or when the intrinsics are not valid().
  std::optional<geo::Vec2> project(const geo::Vec3& world) const;
  // Same for a point given in the camera frame.
  std::optional<geo::Vec2> project_camera(const geo::Vec3& camera) const;
  // True when the pixel lies on the sensor area [-0.5, width - 0.5] x [-0.5, height - 0.5].
  bool in_image(const geo::Vec2& pixel) const;
  // Distorted pixel -> unit ray direction in the world frame (iterative undistortion).
  geo::Vec3 ray_world(const geo::Vec2& pixel) const;
  // Distorted pixel -> ray direction in the camera frame, normalised to z = 1 (Newton, see
  // undistort() in distortion.hpp; exact to round-off for a one-to-one calibration; for a pixel
  // the model cannot reach, the closest point found). Deterministic, O(1).
  geo::Vec3 ray_camera(const geo::Vec2& pixel) const;
  // Pixel + range (metres along the ray from the focal point, as a time-of-flight camera
  // measures it) -> world point.
  geo::Vec3 back_project(const geo::Vec2& pixel, double range_m) const;
  geo::Vec3 focal_point() const { return camera_to_world.translation(); }

  // View volume: convex polytope of the points between near_m and far_m (camera z) whose
  // projection lies inside the image. With distortion the true volume has curved sides; this
  // polytope lies inside it (every point of it is seen), so space outside it is "unseen".
  // Needs capacity for 8 vertices and 6 planes.
  // Construction (view_volume.cpp): the four side planes pass through the focal point and
  // through lines in the normalised image plane that lie inside the undistorted image border
  // (the border of the pixel-centre rectangle [0, w-1] x [0, h-1], a half pixel inside the
  // sensor area): each line starts through two undistorted corners and moves inward until the
  // undistorted border samples of its side are all on or outside it; the resulting quadrilateral
  // is then verified by projecting its boundary, and shrunk if any sample falls outside. The far
  // face is pulled in so that no point exceeds max_range_m. Every point of the result projects
  // inside the sensor area (to within 0.01 px of the pixel-centre rectangle). Empty (nothing is
  // seen: conservative) for invalid intrinsics, near_m <= 0, far_m <= near_m, distortion that
  // cannot be bounded, or a polytope with too little capacity.
  void view_volume(geo::Polytope& out) const;
};

// Presets for the paper's sensors, looking along +z of camera_to_world.
// Both: square pixels, fx = (width / 2) / tan(aperture / 2) (the aperture spans the sensor
// area), principal point at the image centre ((w - 1) / 2, (h - 1) / 2), no distortion (a
// calibration overrides the intrinsics), near_m = 0.1.
// PMD vision 19k: 160x120, 40 deg horizontal aperture, up to 10 fps, unambiguous range 7.5 m
// (far_m = max_range_m = 7.5).
CameraModel pmd_vision_19k(const geo::Pose& camera_to_world);
// FireWire colour camera: 640x480 Bayer RGGB 8 bit, 90 deg horizontal aperture, up to 30 fps,
// far_m = 10 m (the workcell scale; a colour camera has no range limit of its own).
CameraModel colour_firewire(const geo::Pose& camera_to_world);

// Camera-to-world pose of a camera at `position` looking at `target`, image "up" (camera -y) as
// close to world +z as possible (world z is up in the workcell). Looking straight down the image
// up is world +y (camera x = world +x); straight up, camera x = world -x. Throws
// std::invalid_argument when position and target coincide or are not finite.
geo::Pose look_at(const geo::Vec3& position, const geo::Vec3& target);

}  // namespace vigil::cam
