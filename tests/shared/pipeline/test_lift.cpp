// A.c lift and its ray table against independent references: the camera model's ray_world() and
// back_project(), and a brute-force march along each ray through the monitored box and the
// camera's depth of view (the ray table uses a slab test; the march knows nothing of slabs).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/pipeline/lift.hpp"

namespace vigil::pipeline {
namespace {

const geo::Aabb kBox{geo::Vec3(-2, -2, 0), geo::Vec3(2, 2, 3)};  // the demo's monitored volume

cam::CameraModel demo_pmd() {
  return cam::pmd_vision_19k(cam::look_at({1.85, 1.85, 2.85}, {0, 0, 0.8}));
}
cam::CameraModel demo_colour() {
  return cam::colour_firewire(cam::look_at({1.85, -1.85, 2.85}, {0, 0, 0.8}));
}
cam::CameraModel distorted_pmd() {
  cam::CameraModel c = cam::pmd_vision_19k(cam::look_at({-1.85, -1.85, 2.85}, {0, 0, 0.8}));
  c.intrinsics.k1 = -0.25;
  c.intrinsics.k2 = 0.08;
  c.intrinsics.p1 = 0.002;
  c.intrinsics.p2 = -0.001;
  return c;
}
// Outside the box, looking away from it: no ray meets the box.
cam::CameraModel looking_away() {
  return cam::pmd_vision_19k(cam::look_at({5, 0, 1.5}, {9, 0, 1.5}));
}

// Watched part of the ray o + t d (d unit), by marching in steps of `step` metres.
struct March {
  bool hit = false;
  double t0 = 0.0, t1 = 0.0;
};
March march(const cam::CameraModel& c, const geo::Vec3& d, double step) {
  const geo::Vec3 o = c.focal_point();
  const geo::Vec3 axis = c.camera_to_world.linear().col(2);
  March m;
  for (double t = 0.0; t < 12.0; t += step) {
    const geo::Vec3 p = o + t * d;
    const double z = axis.dot(p - o);
    if (!kBox.contains(p) || z < c.near_m || z > c.far_m || t > c.max_range_m) continue;
    if (!m.hit) m.t0 = t;
    m.hit = true;
    m.t1 = t;
  }
  return m;
}

geo::Vec3 dir(const PixelRay& r) {
  return {r.dx, r.dy, r.dz};
}
geo::Vec3 vec(const wire::Point3f& p) {
  return {p.x, p.y, p.z};
}

TEST(RayTable, RaysAndIntervalsMatchTheCameraModelAndABruteForceMarch) {
  constexpr double kStep = 0.002;
  for (const cam::CameraModel& c : {demo_pmd(), demo_colour(), distorted_pmd(), looking_away()}) {
    const RayTable table(c, kBox);
    ASSERT_EQ(table.width(), c.intrinsics.width);
    int checked = 0, misses = 0;
    const int stride = c.intrinsics.width > 200 ? 29 : 7;
    for (int y = 0; y < table.height(); y += stride) {
      for (int x = 0; x < table.width(); x += stride) {
        const PixelRay& r = table.ray(x, y);
        const geo::Vec3 want = c.ray_world(geo::Vec2(x, y));
        EXPECT_LT((dir(r) - want).norm(), 1e-6) << x << "," << y;
        const March m = march(c, want, kStep);
        EXPECT_EQ(r.in_volume, m.hit) << x << "," << y;
        if (m.hit) {
          EXPECT_LE(r.t_enter, m.t0 + 1e-6);
          EXPECT_GT(r.t_enter, m.t0 - kStep - 1e-6);
          EXPECT_GE(r.t_exit, m.t1 - 1e-6);
          EXPECT_LT(r.t_exit, m.t1 + kStep + 1e-6);
        } else {
          // The camera's own interval: near plane to far plane (or the range limit).
          const double dz = c.camera_to_world.linear().col(2).dot(want);
          EXPECT_NEAR(r.t_enter * dz, c.near_m, 1e-6);
          EXPECT_NEAR(r.t_exit, std::min(c.far_m / dz, c.max_range_m), 1e-5);
          ++misses;
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 100);
    // The demo cameras sit inside the box: every ray starts in it. Looking away: none does.
    const bool away = c.focal_point().x() > 4.0;
    EXPECT_EQ(misses, away ? checked : 0);
    EXPECT_EQ(table.rays_outside_volume(), away ? table.width() * table.height() : 0u);
  }
}

TEST(RayTable, RejectsInvalidSetups) {
  cam::CameraModel c = demo_pmd();
  EXPECT_THROW(RayTable(c, geo::Aabb{}), std::invalid_argument);
  c.near_m = 0.0;
  EXPECT_THROW(RayTable(c, kBox), std::invalid_argument);
  c = demo_pmd();
  c.intrinsics.fx = -1.0;
  EXPECT_THROW(RayTable(c, kBox), std::invalid_argument);
  c = demo_pmd();
  c.far_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(RayTable(c, kBox), std::invalid_argument);
}

TEST(Lift, SurfacePointsAreTheBackProjectionAndTheFarEndOfTheWatchedRay) {
  const cam::CameraModel c = demo_pmd();
  const RayTable table(c, kBox);
  std::vector<wire::PixelSample> px;
  for (int y = 0; y < 120; y += 5)
    for (int x = 0; x < 160; x += 5)
      px.push_back({static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y),
                    1.0f + 0.01f * static_cast<float>(x + y)});
  std::vector<wire::Point3f> out(2 * px.size());
  const LiftStats st = lift_surface(table, px, out);
  ASSERT_TRUE(st.ok);
  EXPECT_EQ(st.points, 2 * px.size());
  EXPECT_EQ(st.no_range, 0u);
  const geo::Vec3 axis = c.camera_to_world.linear().col(2);
  for (std::size_t i = 0; i < px.size(); ++i) {
    const geo::Vec2 pixel(px[i].x, px[i].y);
    const geo::Vec3 want = c.back_project(pixel, px[i].range);
    EXPECT_LT((vec(out[2 * i]) - want).norm(), 1e-5) << i;
    const geo::Vec3 far = vec(out[2 * i + 1]);
    const double range = (far - c.focal_point()).norm();
    const PixelRay& r = table.ray(px[i].x, px[i].y);
    EXPECT_NEAR(range, std::max<double>(r.t_exit, px[i].range), 1e-5);
    // On the ray, and where the watched space ends: a box face, the far plane or the range limit.
    EXPECT_LT((far - c.back_project(pixel, range)).norm(), 1e-5);
    if (range > px[i].range + 1e-4) {
      const double face =
          std::min((far - kBox.min).cwiseAbs().minCoeff(), (far - kBox.max).cwiseAbs().minCoeff());
      const bool at_far = std::abs(axis.dot(far - c.focal_point()) - c.far_m) < 1e-4 ||
                          std::abs(range - c.max_range_m) < 1e-4;
      EXPECT_TRUE(face < 1e-4 || at_far) << i;
    }
  }
}

TEST(Lift, RangesBeyondTheVolumeAndUnknownRangesStayConservative) {
  const cam::CameraModel c = demo_pmd();
  const RayTable table(c, kBox);
  const PixelRay& r = table.ray(80, 60);
  const float beyond = r.t_exit + 1.0f;
  const std::vector<wire::PixelSample> px{{80, 60, beyond},
                                          {80, 60, std::numeric_limits<float>::quiet_NaN()},
                                          {80, 60, 0.0f},
                                          {80, 60, -1.0f},
                                          {80, 60, std::numeric_limits<float>::infinity()}};
  std::vector<wire::Point3f> out(2 * px.size());
  const LiftStats st = lift_surface(table, px, out);
  ASSERT_TRUE(st.ok);
  EXPECT_EQ(st.no_range, 4u);
  // Beyond the volume: both points on the measured surface (the watched ray is free).
  EXPECT_EQ(out[0], out[1]);
  EXPECT_NEAR((vec(out[0]) - c.focal_point()).norm(), beyond, 1e-5);
  // No range: the whole watched ray.
  for (std::size_t i = 1; i < px.size(); ++i) {
    EXPECT_NEAR((vec(out[2 * i]) - c.focal_point()).norm(), r.t_enter, 1e-5);
    EXPECT_NEAR((vec(out[2 * i + 1]) - c.focal_point()).norm(), r.t_exit, 1e-5);
  }
}

TEST(Lift, WholeRaysGoFromTheNearToTheFarEndInsideTheBox) {
  for (const cam::CameraModel& c : {demo_colour(), distorted_pmd()}) {
    const RayTable table(c, kBox);
    std::vector<wire::PixelSample> px;
    for (int y = 0; y < table.height(); y += 11)
      for (int x = 0; x < table.width(); x += 11)
        px.push_back({static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), 3.0f});
    std::vector<wire::Point3f> out(2 * px.size());
    const LiftStats st = lift_object(table, wire::ObjectKind::kUnseen, px, out);
    ASSERT_TRUE(st.ok);
    for (std::size_t i = 0; i < px.size(); ++i) {
      const PixelRay& r = table.ray(px[i].x, px[i].y);
      const geo::Vec3 a = vec(out[2 * i]), b = vec(out[2 * i + 1]);
      EXPECT_NEAR((a - c.focal_point()).norm(), r.t_enter, 1e-5);
      EXPECT_NEAR((b - c.focal_point()).norm(), r.t_exit, 1e-5);
      if (r.in_volume) {
        const geo::Aabb grown{(kBox.min.array() - 1e-5).matrix(),
                              (kBox.max.array() + 1e-5).matrix()};
        EXPECT_TRUE(grown.contains(a) && grown.contains(b) && grown.contains(0.5 * (a + b)));
      }
    }
  }
  // A colour camera's detected object is a whole ray too (no range).
  const RayTable colour(demo_colour(), kBox);
  const std::vector<wire::PixelSample> one{{320, 240, 2.0f}};
  std::vector<wire::Point3f> out(2);
  ASSERT_TRUE(lift_object(colour, wire::ObjectKind::kDetected, one, out).ok);
  EXPECT_NEAR((vec(out[0]) - colour.origin()).norm(), colour.ray(320, 240).t_enter, 1e-5);
}

TEST(Lift, RaysOutsideTheVolumeUseTheCameraIntervalAndAreCounted) {
  const cam::CameraModel c = looking_away();
  const RayTable table(c, kBox);
  EXPECT_EQ(table.rays_outside_volume(), 160u * 120u);
  const std::vector<wire::PixelSample> px{{0, 0, 2.0f}, {159, 119, 0.0f}};
  std::vector<wire::Point3f> out(4);
  const LiftStats st = lift_surface(table, px, out);
  EXPECT_TRUE(st.ok);
  EXPECT_EQ(st.outside_volume, 2u);
  EXPECT_NEAR((vec(out[0]) - c.focal_point()).norm(), 2.0, 1e-5);
}

TEST(Lift, BadPixelsAndShortOutputAreReported) {
  const RayTable table(demo_pmd(), kBox);
  const std::vector<wire::PixelSample> px{{10, 10, 2.0f}, {160, 10, 2.0f}, {10, 120, 2.0f}};
  std::vector<wire::Point3f> out(6);
  LiftStats st = lift_surface(table, px, out);
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.bad_pixels, 2u);
  EXPECT_EQ(st.points, 2u);
  st = lift_rays(table, px, out);
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.bad_pixels, 2u);
  std::vector<wire::Point3f> small(5);
  st = lift_surface(table, px, small);
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.points, 0u);
}

}  // namespace
}  // namespace vigil::pipeline
