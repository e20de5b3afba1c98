// A.c lift: the ray table (start-up) and the per-pixel lifting (per frame). See lift.hpp.
#include "shared/pipeline/lift.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "shared/camera/distortion.hpp"

namespace vigil::pipeline {
namespace {

// Float rounding of the interval, outward: never shorter than the exact one.
float round_down(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) > t) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float round_up(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) < t) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// Clips [t0, t1] to the slabs of box b along o + t d (Kay-Kajiya). false: no overlap.
bool clip_to_box(const geo::Vec3& o, const geo::Vec3& d, const geo::Aabb& b, double& t0,
                 double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return false;
      continue;
    }
    double ta = (b.min[a] - o[a]) / d[a];
    double tb = (b.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

wire::Point3f to_wire(const geo::Vec3& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

bool fits(std::span<const wire::PixelSample> pixels, std::span<wire::Point3f> out) {
  return out.size() / 2 >= pixels.size();
}

}  // namespace

RayTable::RayTable(const cam::CameraModel& camera, const geo::Aabb& monitored_volume)
    : camera_(camera), volume_(monitored_volume), origin_(camera.focal_point()) {
  const cam::Intrinsics& k = camera.intrinsics;
  if (!cam::valid(k)) throw std::invalid_argument("RayTable: invalid camera intrinsics");
  if (!(camera.near_m > 0.0) || !(camera.far_m > camera.near_m) || !std::isfinite(camera.far_m))
    throw std::invalid_argument("RayTable: need 0 < near_m < far_m < infinity");
  if (!(camera.max_range_m > 0.0)) throw std::invalid_argument("RayTable: max_range_m must be > 0");
  if (volume_.empty() || !volume_.min.allFinite() || !volume_.max.allFinite())
    throw std::invalid_argument("RayTable: the monitored volume is empty or not finite");
  if (!origin_.allFinite() || !camera.camera_to_world.linear().allFinite())
    throw std::invalid_argument("RayTable: camera pose is not finite");
  width_ = k.width;
  height_ = k.height;
  rays_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
  const geo::Mat3 r = camera.camera_to_world.linear();
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const geo::Vec3 c = camera.ray_camera(geo::Vec2(x, y));
      const double len = c.norm();
      if (!std::isfinite(len) || !(c.z() > 0.0))
        throw std::invalid_argument("RayTable: camera model gives no ray for pixel (" +
                                    std::to_string(x) + ", " + std::to_string(y) + ")");
      const geo::Vec3 d = r * (c / len);
      const double dz = c.z() / len;  // camera z per metre of range
      // The camera's own interval: depth of view and range limit.
      const double cam0 = camera.near_m / dz;
      const double cam1 = std::max(cam0, std::min(camera.far_m / dz, camera.max_range_m));
      double t0 = cam0, t1 = cam1;
      const bool hit = clip_to_box(origin_, d, volume_, t0, t1);
      if (!hit) {
        t0 = cam0;
        t1 = cam1;
        ++outside_;
      }
      PixelRay& p = rays_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                          static_cast<std::size_t>(x)];
      p.dx = static_cast<float>(d.x());
      p.dy = static_cast<float>(d.y());
      p.dz = static_cast<float>(d.z());
      p.t_enter = round_down(t0);
      p.t_exit = round_up(t1);
      p.in_volume = hit;
    }
  }
}

LiftStats lift_surface(const RayTable& rays, std::span<const wire::PixelSample> pixels,
                       std::span<wire::Point3f> out) {
  LiftStats s;
  if (!fits(pixels, out)) return s;
  for (const wire::PixelSample& px : pixels) {
    if (!rays.contains(px.x, px.y)) {
      ++s.bad_pixels;
      continue;
    }
    const PixelRay& r = rays.ray(px.x, px.y);
    s.outside_volume += r.in_volume ? 0u : 1u;
    const double range = px.range;
    double t0 = range, t1 = std::max(range, static_cast<double>(r.t_exit));
    if (!(range > 0.0) || !std::isfinite(range)) {  // unknown depth: the whole ray
      ++s.no_range;
      t0 = r.t_enter;
      t1 = r.t_exit;
    }
    out[s.points++] = to_wire(rays.point(r, t0));
    out[s.points++] = to_wire(rays.point(r, t1));
  }
  s.ok = s.bad_pixels == 0;
  return s;
}

LiftStats lift_rays(const RayTable& rays, std::span<const wire::PixelSample> pixels,
                    std::span<wire::Point3f> out) {
  LiftStats s;
  if (!fits(pixels, out)) return s;
  for (const wire::PixelSample& px : pixels) {
    if (!rays.contains(px.x, px.y)) {
      ++s.bad_pixels;
      continue;
    }
    const PixelRay& r = rays.ray(px.x, px.y);
    s.outside_volume += r.in_volume ? 0u : 1u;
    out[s.points++] = to_wire(rays.point(r, r.t_enter));
    out[s.points++] = to_wire(rays.point(r, r.t_exit));
  }
  s.ok = s.bad_pixels == 0;
  return s;
}

LiftStats lift_object(const RayTable& rays, wire::ObjectKind kind,
                      std::span<const wire::PixelSample> pixels, std::span<wire::Point3f> out) {
  if (kind == wire::ObjectKind::kDetected && rays.camera().type == cam::SensorType::kPmd)
    return lift_surface(rays, pixels, out);
  return lift_rays(rays, pixels, out);
}

}  // namespace vigil::pipeline
