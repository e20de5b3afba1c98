#pragma once
// A.c lift: object pixels to 3D points (level 3 of the paper's Table I), through a per-pixel ray
// table built once at start-up.
//
// RayTable: per pixel the unit ray of its centre in the world frame and the radial interval
// [t_enter, t_exit] (metres from the focal point) in which that ray crosses the space this camera
// watches: the monitored volume (an axis-aligned box) ∩ the camera's depth of view
// (near_m <= camera z <= far_m) ∩ (range <= max_range_m). A ray that misses that space is marked
// (PixelRay::in_volume false) and gets the camera's own interval instead ([near_m, far_m] in z,
// radially capped at max_range_m). Such a ray carries no space we watch, but the footprint of its
// pixel may still graze the volume (A.d covers footprints, not centre rays), and the gateway must
// see exactly the pixels the camera saw (it rebuilds A.d from level-3 points by projecting them
// back to pixels), so its points are still produced, on a well-defined segment.
//
// Lift, per object pixel two points in the world frame (wire::Point3f, float as the wire has
// them), in the order of the input pixels:
//  - depth camera, detected object (lift_surface): the measured point (range along the ray) and
//    the far end at max(t_exit, range). The measured point is kept as measured even when it lies
//    outside the watched interval, so that the gateway recovers the range as |point - focal
//    point| (A.d's near plane needs it); a range beyond t_exit gives two equal points (the ray
//    is free inside the volume). A pixel without a usable range (non-finite or <= 0) is lifted
//    as a whole ray (below) and counted: unknown depth counts as occupied.
//  - colour objects and unseen regions (rays with invalid depth; lift_rays): the near end t_enter
//    and the far end t_exit: the whole watched segment of the ray.
//
// Float: rays are stored as float (unit vectors, error ~6e-8), intervals rounded outward; the
// points are computed in double and rounded once to float: well below a millimetre at workcell
// scale. Memory: 24 bytes per pixel (0.46 MB for 160x120, 7.4 MB for 640x480).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/types.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::pipeline {

struct PixelRay {
  float dx = 0.0f, dy = 0.0f, dz = 0.0f;  // unit direction, world frame
  float t_enter = 0.0f;                   // metres along the direction from the focal point
  float t_exit = 0.0f;                    // >= t_enter
  bool in_volume = false;  // false: misses the watched space; the camera's interval is given
};
static_assert(sizeof(PixelRay) == 24, "the table's memory figure above");

class RayTable {
 public:
  // Computes every pixel's ray and interval (start-up: allocates width x height entries).
  // Throws std::invalid_argument for invalid intrinsics, near_m <= 0, far_m <= near_m or not
  // finite, max_range_m <= 0, an empty or non-finite monitored volume, or a pixel the camera
  // model gives no forward ray for. O(pixels) (one undistortion each).
  RayTable(const cam::CameraModel& camera, const geo::Aabb& monitored_volume);

  int width() const { return width_; }
  int height() const { return height_; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  // Precondition: contains(x, y).
  const PixelRay& ray(int x, int y) const {
    return rays_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                 static_cast<std::size_t>(x)];
  }
  // focal point + t * direction, in double.
  geo::Vec3 point(const PixelRay& r, double t) const {
    return origin_ + t * geo::Vec3(r.dx, r.dy, r.dz);
  }
  const geo::Vec3& origin() const { return origin_; }
  const cam::CameraModel& camera() const { return camera_; }
  const geo::Aabb& monitored_volume() const { return volume_; }
  // Pixels whose centre ray misses the watched space (PixelRay::in_volume false).
  std::size_t rays_outside_volume() const { return outside_; }

 private:
  cam::CameraModel camera_;
  geo::Aabb volume_;
  geo::Vec3 origin_ = geo::Vec3::Zero();
  int width_ = 0;
  int height_ = 0;
  std::size_t outside_ = 0;
  std::vector<PixelRay> rays_;
};

struct LiftStats {
  std::size_t points = 0;            // points written: 2 per lifted pixel
  std::uint32_t bad_pixels = 0;      // outside the image: skipped (corrupt input)
  std::uint32_t outside_volume = 0;  // rays missing the watched space (camera interval used)
  std::uint32_t no_range = 0;        // lift_surface: no usable range, lifted as a whole ray
  // false when out is too small (nothing written) or some pixel was bad: the caller must treat
  // the object as a fault (unknown space), never as lifted.
  bool ok = false;
};

// Depth camera, detected object: (measured point, far end) per pixel, see above. out needs
// 2 x pixels.size() elements. O(pixels), no heap.
LiftStats lift_surface(const RayTable& rays, std::span<const wire::PixelSample> pixels,
                       std::span<wire::Point3f> out);

// Colour objects, unseen regions: (near end, far end) per pixel; ranges are ignored. out needs
// 2 x pixels.size() elements. O(pixels), no heap.
LiftStats lift_rays(const RayTable& rays, std::span<const wire::PixelSample> pixels,
                    std::span<wire::Point3f> out);

// lift_surface for a detected object of a depth camera, lift_rays for everything else (colour
// objects, unseen regions).
LiftStats lift_object(const RayTable& rays, wire::ObjectKind kind,
                      std::span<const wire::PixelSample> pixels, std::span<wire::Point3f> out);

}  // namespace vigil::pipeline
