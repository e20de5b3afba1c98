// A.d cone hulls against an independent description of what they must be: a camera ray through
// sensor point q (ray_camera(), the camera model's own undistortion) belongs to an object's cone
// iff the pixel square around q meets the convex hull of the object's pixel centres, i.e. iff q
// lies in the hull of the pixel footprints. The oracle decides that in pixel space by the
// separating-axis test (edge normals of the silhouette and of the square), knowing nothing of the
// doubled-coordinate hull, the ray mapping or the planes the builder uses. Without distortion the
// cone must match the oracle exactly (both ways); with distortion it must contain every footprint
// and stay within a pixel of it. Also: counts, near and far planes, degenerate and border
// objects, capacity overflow, bad input, and the gateway paths (level-2 pixels, level-3 points,
// reduced pixel lists) giving the same polytope as the camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/labelling.hpp"
#include "shared/pipeline/lift.hpp"
#include "shared/pipeline/object_summary.hpp"

namespace vigil::pipeline {
namespace {

using geo::Vec2;
using geo::Vec3;

const geo::Aabb kBox{Vec3(-2, -2, 0), Vec3(2, 2, 3)};
constexpr int kMaxCorners = 64;
using Cone =
    geo::FixedPolytope<cone_vertex_capacity(kMaxCorners), cone_plane_capacity(kMaxCorners)>;

cam::CameraModel pmd() {
  return cam::pmd_vision_19k(cam::look_at({1.85, 1.85, 2.85}, {0, 0, 0.8}));
}
cam::CameraModel colour() {
  return cam::colour_firewire(cam::look_at({1.85, -1.85, 2.85}, {0, 0, 0.8}));
}
cam::CameraModel distorted() {
  cam::CameraModel c = cam::pmd_vision_19k(cam::look_at({-1.85, -1.85, 2.85}, {0, 0, 0.8}));
  c.intrinsics.k1 = -0.25;
  c.intrinsics.k2 = 0.08;
  c.intrinsics.p1 = 0.002;
  c.intrinsics.p2 = -0.001;
  return c;
}

// How far (pixels, along the best separating axis) the pixel square around q is from the convex
// polygon `sil` (1 corner, 2 corners, or a convex polygon in either orientation); <= 0: they
// meet. Axes: both normals of every edge and the square's: a superset of the facet normals of the
// Minkowski sum, so the test is exact.
double footprint_slack(std::span<const geo::Pixel> sil, const Vec2& q) {
  std::vector<Vec2> axes{{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  const std::size_t n = sil.size();
  if (n >= 2) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a(sil[i].x, sil[i].y), b(sil[(i + 1) % n].x, sil[(i + 1) % n].y);
      const Vec2 u = Vec2(b.y() - a.y(), a.x() - b.x()).normalized();
      axes.push_back(u);
      axes.push_back(-u);
    }
  }
  double slack = -std::numeric_limits<double>::infinity();
  for (const Vec2& u : axes) {
    double hp = -std::numeric_limits<double>::infinity();
    for (const geo::Pixel& c : sil)
      hp = std::max(hp, u.dot(Vec2(c.x, c.y)));
    const double hs = 0.5 * (std::abs(u.x()) + std::abs(u.y()));
    slack = std::max(slack, u.dot(q) - hp - hs);
  }
  return slack;
}

Vec3 at_depth(const cam::CameraModel& c, const Vec2& q, double z) {
  return c.camera_to_world * (c.ray_camera(q) * z);
}

struct Check {
  int inside = 0, outside = 0;
  double worst_excess_px = 0.0;  // distorted: largest slack of a sample the cone still contains
};

// Samples sensor points around the silhouette and compares cone membership with the oracle at
// three depths. exact: both directions (no distortion); otherwise containment, and nothing
// farther than tight_px from the footprints.
Check check_cone(const cam::CameraModel& c, std::span<const geo::Pixel> sil,
                 const geo::Polytope& cone, const ConeResult& r, bool exact, double tight_px,
                 std::uint32_t seed) {
  Check k;
  EXPECT_TRUE(r.ok());
  EXPECT_LE(r.corners, sil.size() + 4);
  EXPECT_EQ(cone.vertices().size(), 2u * r.corners);
  EXPECT_EQ(cone.planes().size(), r.corners + 2u);
  for (const Vec3& v : cone.vertices())
    EXPECT_TRUE(cone.contains(v, 1e-9));
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  for (const geo::Pixel& p : sil) {
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  }
  const double w = c.intrinsics.width, h = c.intrinsics.height;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(std::max(-0.5, x0 - 3.0), std::min(w - 0.5, x1 + 3.0));
  std::uniform_real_distribution<double> uy(std::max(-0.5, y0 - 3.0), std::min(h - 0.5, y1 + 3.0));
  std::vector<Vec2> qs;
  for (int i = 0; i < 1500; ++i)
    qs.emplace_back(ux(rng), uy(rng));
  for (const geo::Pixel& p : sil)  // the footprint corners themselves: on the boundary
    for (const Vec2& d : {Vec2(-0.5, -0.5), Vec2(0.5, -0.5), Vec2(0.5, 0.5), Vec2(-0.5, 0.5)})
      qs.push_back(Vec2(p.x, p.y) + d);
  const double zs[] = {r.z_near, 0.5 * (r.z_near + r.z_far), r.z_far};
  for (const Vec2& q : qs) {
    const double slack = footprint_slack(sil, q);
    if (slack > -1e-6 && slack < 1e-6 && !(slack <= 0.0)) continue;  // ambiguous by rounding
    for (const double z : zs) {
      const bool in = cone.contains(at_depth(c, q, z), 1e-9);
      if (slack <= 0.0) {
        EXPECT_TRUE(in) << "q " << q.transpose() << " z " << z << " slack " << slack;
        ++k.inside;
      } else if (exact || slack > tight_px) {
        EXPECT_FALSE(in) << "q " << q.transpose() << " z " << z << " slack " << slack;
        ++k.outside;
      } else if (in) {
        k.worst_excess_px = std::max(k.worst_excess_px, slack);
      }
    }
  }
  // Near and far planes bound it along the optical axis.
  const Vec2 q(x0, y0);
  EXPECT_FALSE(cone.contains(at_depth(c, q, r.z_near * (1 - 1e-6)), 1e-9));
  EXPECT_FALSE(cone.contains(at_depth(c, q, r.z_far * (1 + 1e-6)), 1e-9));
  return k;
}

struct Shape {
  std::string name;
  std::vector<geo::Pixel> pixels;
};

std::vector<Shape> shapes(int w, int h) {
  std::vector<Shape> s;
  s.push_back({"centre pixel", {{w / 2, h / 2}}});
  s.push_back({"corner pixel", {{0, 0}}});
  s.push_back({"last pixel", {{w - 1, h - 1}}});
  Shape row{"row", {}}, col{"column", {}}, diag{"diagonal", {}}, anti{"anti-diagonal", {}};
  for (int x = 20; x <= 60; ++x)
    row.pixels.push_back({x, 30});
  for (int y = 5; y < h - 5; ++y)
    col.pixels.push_back({100, y});
  for (int i = 0; i < 50; ++i) {
    diag.pixels.push_back({10 + i, 10 + i});
    anti.pixels.push_back({120 - i, 20 + i});
  }
  s.push_back(row);
  s.push_back(col);
  s.push_back(diag);
  s.push_back(anti);
  s.push_back({"two diagonal pixels", {{0, 0}, {1, 1}}});
  Shape disc{"disc", {}}, border{"disc on the left border", {}}, ring{"ring", {}}, ell{"L", {}};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double d = std::hypot(x - 40.0, y - 80.0);
      if (d <= 12.0) disc.pixels.push_back({x, y});
      if (std::hypot(x - 2.0, y - 60.0) <= 8.0) border.pixels.push_back({x, y});
      if (std::abs(std::hypot(x - 110.0, y - 70.0) - 20.0) < 1.5) ring.pixels.push_back({x, y});
      if ((x == 130 && y >= 10 && y <= 40) || (y == 40 && x >= 130 && x <= 150))
        ell.pixels.push_back({x, y});
    }
  }
  s.push_back(disc);
  s.push_back(border);
  s.push_back(ring);
  s.push_back(ell);
  return s;
}

// Labels the shape's pixels (one component).
const Component& label_shape(Labeller& lab, std::vector<std::uint8_t>& mask, int w, int h,
                             const Shape& s) {
  std::fill(mask.begin(), mask.end(), kBackground);
  for (const geo::Pixel& p : s.pixels)
    mask[static_cast<std::size_t>(p.y) * w + p.x] = kForeground;
  const LabellingResult& r = lab.label({w, h, mask});
  EXPECT_EQ(r.components.size(), 1u) << s.name;
  return r.components[0];
}

void expect_same(const geo::Polytope& a, const geo::Polytope& b, double tol,
                 const std::string& what) {
  ASSERT_EQ(a.vertices().size(), b.vertices().size()) << what;
  ASSERT_EQ(a.planes().size(), b.planes().size()) << what;
  for (std::size_t i = 0; i < a.vertices().size(); ++i)
    EXPECT_LE((a.vertices()[i] - b.vertices()[i]).norm(), tol) << what << " vertex " << i;
  for (std::size_t i = 0; i < a.planes().size(); ++i) {
    EXPECT_LE((a.planes()[i].normal - b.planes()[i].normal).norm(), tol) << what << " plane " << i;
    EXPECT_NEAR(a.planes()[i].offset, b.planes()[i].offset, tol) << what << " plane " << i;
  }
}

TEST(ConeHull, MatchesTheFootprintOracleExactlyWithoutDistortion) {
  for (const cam::CameraModel& c : {pmd(), colour()}) {
    const int w = c.intrinsics.width, h = c.intrinsics.height;
    ConeHullBuilder builder(c, kBox, kMaxCorners);
    EXPECT_FALSE(builder.distorted());
    Labeller lab({w, h, 4, w * h, kMaxCorners});
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h);
    Cone cone;
    std::uint32_t seed = 1;
    for (const Shape& s : shapes(w, h)) {
      SCOPED_TRACE(s.name);
      const Component& k = label_shape(lab, mask, w, h, s);
      const ConeResult r = builder.build(k.silhouette, 0.0, cone);
      EXPECT_EQ(r.status, ConeStatus::kOk);
      EXPECT_DOUBLE_EQ(r.z_near, c.near_m);
      const Check chk = check_cone(c, k.silhouette, cone, r, true, 0.0, seed++);
      EXPECT_GT(chk.inside, 0);
      EXPECT_GT(chk.outside, 0);
    }
  }
}

// A silhouette as hull2d returns it takes the O(n) footprint sum (edge merge with the pixel
// square); the same corners in another order, or the silhouette's pixels themselves, take the
// hull of every footprint corner. Both must give the identical polytope, with and without
// distortion and on a random set of convex polygons as well as the shapes.
TEST(ConeHull, FootprintSumEqualsTheHullOfEveryFootprintCorner) {
  for (const cam::CameraModel& c : {pmd(), colour(), distorted()}) {
    const int w = c.intrinsics.width, h = c.intrinsics.height;
    ConeHullBuilder builder(c, kBox, kMaxCorners);
    Labeller lab({w, h, 4, w * h, kMaxCorners});
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h);
    std::vector<std::vector<geo::Pixel>> silhouettes;
    for (const Shape& s : shapes(w, h)) {
      const std::span<const geo::Pixel> sil = label_shape(lab, mask, w, h, s).silhouette;
      silhouettes.emplace_back(sil.begin(), sil.end());
    }
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), count(1, 40);
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<geo::Pixel> pts(static_cast<std::size_t>(count(rng)));
      for (geo::Pixel& p : pts)
        p = {px(rng), py(rng)};
      std::vector<geo::Pixel> hull(pts.size() + 1);
      hull.resize(geo::hull2d(pts, hull));
      silhouettes.push_back(hull);
    }
    int fast = 0;
    for (const std::vector<geo::Pixel>& sil : silhouettes) {
      std::vector<geo::Pixel> other = sil;
      std::reverse(other.begin(), other.end());  // clockwise: not a hull2d polygon
      if (other.size() >= 3) ++fast;
      Cone a, b;
      const ConeResult ra = builder.build(sil, 1.0, a);
      const ConeResult rb = builder.build(other, 1.0, b);
      ASSERT_EQ(ra.status, ConeStatus::kOk);
      ASSERT_EQ(rb.status, ConeStatus::kOk);
      EXPECT_EQ(ra.corners, rb.corners);
      expect_same(a, b, 0.0, "corners " + std::to_string(sil.size()));
    }
    EXPECT_GT(fast, 150);  // not vacuous: most inputs take the O(n) path
  }
}

TEST(ConeHull, ContainsEveryFootprintWithDistortionAndStaysWithinAPixel) {
  const cam::CameraModel c = distorted();
  const int w = c.intrinsics.width, h = c.intrinsics.height;
  ConeHullBuilder builder(c, kBox, kMaxCorners);
  EXPECT_TRUE(builder.distorted());
  Labeller lab({w, h, 4, w * h, kMaxCorners});
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h);
  Cone cone;
  double worst = 0.0;
  std::uint32_t seed = 100;
  for (const Shape& s : shapes(w, h)) {
    SCOPED_TRACE(s.name);
    const Component& k = label_shape(lab, mask, w, h, s);
    const ConeResult r = builder.build(k.silhouette, 0.0, cone);
    const Check chk = check_cone(c, k.silhouette, cone, r, false, 1.0, seed++);
    worst = std::max(worst, chk.worst_excess_px);
    // Dense sub-pixel rays of every pixel's footprint, its boundary included.
    for (const geo::Pixel& p : s.pixels)
      for (int i = 0; i <= 4; ++i)
        for (int j = 0; j <= 4; ++j) {
          const Vec2 q(p.x - 0.5 + 0.25 * i, p.y - 0.5 + 0.25 * j);
          EXPECT_TRUE(cone.contains(at_depth(c, q, 0.5 * (r.z_near + r.z_far)), 1e-9))
              << p.x << "," << p.y;
        }
  }
  std::printf("distorted camera: the cone reaches at most %.3f px beyond the footprints\n", worst);
  // The whole image is one cone too, also with distortion.
  const std::vector<geo::Pixel> image{{0, 0}, {w - 1, 0}, {w - 1, h - 1}, {0, h - 1}};
  const ConeResult r = builder.build(image, 0.0, cone);
  check_cone(c, image, cone, r, false, 1.0, 7);
  expect_same(cone, builder.image_cone(), 1e-12, "image cone");
}

TEST(ConeHull, NearPlaneCoversTheMeasuredSurfaceMinusTheMargin) {
  for (const cam::CameraModel& c : {pmd(), distorted()}) {
    ConeHullBuilder builder(c, kBox, kMaxCorners);
    Cone cone;
    const std::vector<geo::Pixel> sil{{5, 5}, {150, 20}, {140, 110}, {30, 100}};
    const double start = cone_start_range(2.5f, 0.05);
    EXPECT_DOUBLE_EQ(start, static_cast<double>(2.5f) - 0.05);
    const ConeResult r = builder.build(sil, start, cone);
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r.z_near, c.near_m);
    // Every ray of the footprints, from range `start` on, up to the far plane, is inside.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int tested = 0;
    for (int i = 0; i < 4000; ++i) {
      const Vec2 q(-0.5 + 160.0 * u(rng), -0.5 + 120.0 * u(rng));
      if (footprint_slack(sil, q) > 0.0) continue;
      const Vec3 d = c.camera_to_world.linear() * c.ray_camera(q).normalized();
      const Vec3 p = c.focal_point() + (start + 1e-9) * d;
      EXPECT_TRUE(cone.contains(p, 1e-9)) << q.transpose();
      ++tested;
    }
    EXPECT_GT(tested, 1000);
    // ... and the near plane is tight: at the most oblique corner ray, range `start` is on it.
    double best = 0.0;
    for (const Vec3& v : cone.vertices().first(r.corners))
      best = std::max(best, (v - c.focal_point()).norm());
    EXPECT_NEAR(best, start, 1e-9);
  }
  EXPECT_EQ(cone_start_range(0.03f, 0.05), 0.0);
  EXPECT_EQ(cone_start_range(std::numeric_limits<float>::infinity(), 0.05), 0.0);
  EXPECT_EQ(cone_start_range(std::numeric_limits<float>::quiet_NaN(), 0.05), 0.0);
  EXPECT_EQ(cone_start_range(2.0f, std::numeric_limits<double>::quiet_NaN()), 0.0);
}

TEST(ConeHull, FarPlaneIsTheFarthestCornerOfTheMonitoredVolume) {
  for (const cam::CameraModel& c : {pmd(), colour()}) {
    ConeHullBuilder builder(c, kBox, kMaxCorners);
    const geo::Pose inv = c.camera_to_world.inverse();
    double zmax = 0.0;
    for (int i = 0; i < 8; ++i) {
      const Vec3 corner(i & 1 ? 2 : -2, i & 2 ? 2 : -2, i & 4 ? 3 : 0);
      const double z = (inv * corner).z();
      EXPECT_LE(z, builder.z_far() + 1e-9);
      zmax = std::max(zmax, z);
    }
    EXPECT_NEAR(builder.z_far(), std::min(zmax, c.far_m), 1e-9);
  }
  // An object whose cone starts beyond the volume is flat there (nothing in the volume).
  ConeHullBuilder builder(pmd(), kBox, kMaxCorners);
  Cone cone;
  const std::vector<geo::Pixel> one{{80, 60}};
  const ConeResult r = builder.build(one, 20.0, cone);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.z_near, r.z_far);
}

TEST(ConeHull, TooManyCornersGiveTheBoundingBoxStillConservative) {
  const cam::CameraModel c = pmd();
  const int w = 160, h = 120;
  // build() with more corners than the capacity.
  ConeHullBuilder builder(c, kBox, 8);
  geo::FixedPolytope<cone_vertex_capacity(8), cone_plane_capacity(8)> cone;
  std::vector<geo::Pixel> circle;
  for (int i = 0; i < 40; ++i)
    circle.push_back({80 + static_cast<int>(std::lround(30 * std::cos(0.157 * i))),
                      60 + static_cast<int>(std::lround(30 * std::sin(0.157 * i)))});
  const ConeResult r = builder.build(circle, 0.0, cone);
  EXPECT_EQ(r.status, ConeStatus::kBoxSilhouette);
  EXPECT_EQ(r.corners, 4u);
  for (const geo::Pixel& p : circle)
    for (const Vec2& d : {Vec2(-0.5, -0.5), Vec2(0.5, 0.5), Vec2(0, 0)})
      EXPECT_TRUE(cone.contains(at_depth(c, Vec2(p.x, p.y) + d, 3.0), 1e-9));

  // A.b with the same capacity falls back to the box too; the camera and the gateway agree.
  Labeller lab({w, h, 2, w * h, 8});
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h);
  Shape disc{"disc", {}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot(x - 80.0, y - 60.0) <= 25.0) disc.pixels.push_back({x, y});
  const Component& k = label_shape(lab, mask, w, h, disc);
  ASSERT_TRUE(k.silhouette_is_box);
  EXPECT_TRUE(summarize(k, {}).flags & wire::object_flag::kMerged);
  const ConeResult rc = builder.build(k.silhouette, 0.0, cone);
  EXPECT_EQ(rc.status, ConeStatus::kOk);  // A.b already gave the box (flagged there)
  std::vector<wire::PixelSample> px(disc.pixels.size());
  const PixelListResult pl = object_pixel_samples(k, summarize(k, {}), {}, px);
  ASSERT_FALSE(pl.reduced);
  decltype(cone) gw;
  const ConeResult rg = builder.build_from_pixels(std::span(px).first(pl.count), false, 0.05, gw);
  EXPECT_EQ(rg.status, ConeStatus::kBoxSilhouette);
  expect_same(cone, gw, 1e-12, "box silhouette");
}

// The gateway's paths give the camera's polytope: from level-2 pixels (identical arithmetic) and
// from level-3 points (to float rounding), for depth and colour, with and without distortion,
// and for pixel lists reduced to their silhouette.
TEST(ConeHull, GatewayPathsGiveTheCamerasPolytope) {
  for (const cam::CameraModel& c : {pmd(), distorted(), colour()}) {
    const bool depth = c.type == cam::SensorType::kPmd;
    const int w = c.intrinsics.width, h = c.intrinsics.height;
    ConeHullBuilder camera_side(c, kBox, kMaxCorners);
    ConeHullBuilder gateway(c, kBox, kMaxCorners);
    const RayTable rays(c, kBox);
    // Ranges: a tilted plane with ripples, 1.5 .. 4 m.
    std::vector<float> range(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        range[static_cast<std::size_t>(y) * w + x] =
            static_cast<float>(1.5 + 2.0 * x / w + 0.3 * y / h + 0.05 * std::sin(0.7 * x * y));
    const ImageView<const float> rv =
        depth ? ImageView<const float>(w, h, range) : ImageView<const float>();
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h);
    for (const int max_pixels : {w * h, 40}) {
      Labeller lab({w, h, 4, max_pixels, kMaxCorners});
      for (const Shape& s : shapes(w, h)) {
        const std::string what = s.name + (max_pixels == 40 ? " (reduced)" : "") +
                                 (c.intrinsics.k1 != 0 ? " distorted" : "");
        const Component& k = label_shape(lab, mask, w, h, s);
        const ObjectSummary sum = summarize(k, rv);
        EXPECT_EQ(sum.pixel_count, s.pixels.size());
        const double start = depth ? cone_start_range(sum.min_range_m, 0.05) : 0.0;
        Cone cam_cone, gw2, gw3;
        ASSERT_TRUE(camera_side.build(k.silhouette, start, cam_cone).ok());

        std::vector<wire::PixelSample> px(static_cast<std::size_t>(max_pixels));
        const PixelListResult pl = object_pixel_samples(k, sum, rv, px);
        EXPECT_EQ(pl.reduced, s.pixels.size() > static_cast<std::size_t>(max_pixels)) << what;
        EXPECT_EQ(pl.reduced, k.pixels_truncated) << what;
        EXPECT_EQ(pl.reduced, (sum.flags & wire::object_flag::kMerged) != 0) << what;
        const std::span<const wire::PixelSample> list = std::span(px).first(pl.count);
        EXPECT_EQ(list.size(), pl.reduced ? k.silhouette.size() : s.pixels.size()) << what;
        ASSERT_TRUE(gateway.build_from_pixels(list, depth, 0.05, gw2).ok()) << what;
        expect_same(cam_cone, gw2, 1e-12, what + ", level 2");

        std::vector<wire::Point3f> pts(2 * list.size());
        const LiftStats ls = lift_object(rays, wire::ObjectKind::kDetected, list, pts);
        ASSERT_TRUE(ls.ok) << what;
        ASSERT_TRUE(gateway.build_from_points(pts, depth, 0.05, gw3).ok()) << what;
        expect_same(cam_cone, gw3, 2e-5, what + ", level 3");
      }
    }
  }
}

// The same with each pixel's amplitude (PROTOCOL.md 5.3): the camera's cone starts at the
// object's minimum of range - margin(amplitude) (ObjectSummary::min_start_m), and so do the
// gateway's from level-2 pixels and level-3 points with their amplitudes. A reduced list carries
// ObjectSummary::reduced_range_m on every corner: read as amplitude-1 pixels (the completer's
// fill) it starts where the camera does (to the float rounding down of that range), read with
// the corners' own amplitudes no later.
TEST(ConeHull, GatewayPathsWithAmplitudeGiveTheCamerasPolytope) {
  for (const cam::CameraModel& c : {pmd(), distorted()}) {
    const int w = c.intrinsics.width, h = c.intrinsics.height;
    ConeHullBuilder camera_side(c, kBox, kMaxCorners);
    ConeHullBuilder gateway(c, kBox, kMaxCorners);
    const RayTable rays(c, kBox);
    const SurfaceMargin margin;
    std::vector<float> range(static_cast<std::size_t>(w) * h), amplitude(range.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        range[i] =
            static_cast<float>(1.5 + 2.0 * x / w + 0.3 * y / h + 0.05 * std::sin(0.7 * x * y));
        // 0.02 .. 1: margins from the 5 cm floor to the 1 m cap.
        amplitude[i] = static_cast<float>(0.02 + 0.98 * (0.5 + 0.5 * std::sin(0.3 * x + 0.2 * y)));
      }
    const ImageView<const float> rv(w, h, range), av(w, h, amplitude);
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h);
    int later_than_old = 0;
    for (const int max_pixels : {w * h, 40}) {
      Labeller lab({w, h, 4, max_pixels, kMaxCorners});
      for (const Shape& s : shapes(w, h)) {
        const std::string what = s.name + (max_pixels == 40 ? " (reduced)" : "") +
                                 (c.intrinsics.k1 != 0 ? " distorted" : "");
        const Component& k = label_shape(lab, mask, w, h, s);
        const ObjectSummary sum = summarize(k, rv, av, margin);
        // Independent of the summary: the minimum over the shape's pixels, by hand.
        double expected = std::numeric_limits<double>::infinity();
        for (const geo::Pixel& p : s.pixels) {
          const std::size_t i = static_cast<std::size_t>(p.y) * w + p.x;
          const double sigma = 0.005 / std::min(1.0, static_cast<double>(amplitude[i]));
          expected = std::min(expected, range[i] - std::clamp(5.0 * sigma, 0.05, 1.0));
        }
        EXPECT_NEAR(sum.min_start_m, expected, 1e-6) << what;
        later_than_old += sum.min_start_m < static_cast<double>(sum.min_range_m) - 0.05 - 1e-3;
        const double start = cone_start_of(sum.min_start_m);
        Cone cam_cone, gw2, gw3;
        ASSERT_TRUE(camera_side.build(k.silhouette, start, cam_cone).ok());

        std::vector<wire::PixelSample> px(static_cast<std::size_t>(max_pixels));
        const PixelListResult pl = object_pixel_samples(k, sum, rv, px);
        const std::span<const wire::PixelSample> list = std::span(px).first(pl.count);
        // Each listed pixel's amplitude as the camera sends it (list_pixels()), and as the
        // completer fills a reduced object in (1).
        std::vector<float> own(list.size()), one(list.size(), 1.0f);
        for (std::size_t i = 0; i < list.size(); ++i)
          own[i] = amplitude[static_cast<std::size_t>(list[i].y) * w + list[i].x];
        const double tol2 = pl.reduced ? 1e-6 : 1e-12;
        const ConeResult r2 =
            gateway.build_from_pixels(list, pl.reduced ? one : own, true, margin, gw2);
        ASSERT_TRUE(r2.ok()) << what;
        expect_same(cam_cone, gw2, tol2, what + ", level 2");
        if (pl.reduced) {  // with the corners' own amplitudes: no later than the camera
          const ConeResult r2own = gateway.build_from_pixels(list, own, true, margin, gw3);
          ASSERT_TRUE(r2own.ok()) << what;
          EXPECT_LE(r2own.z_near, r2.z_near + 1e-12) << what;
        }

        std::vector<wire::Point3f> pts(2 * list.size());
        const LiftStats ls = lift_object(rays, wire::ObjectKind::kDetected, list, pts);
        ASSERT_TRUE(ls.ok) << what;
        ASSERT_TRUE(gateway.build_from_points(pts, pl.reduced ? one : own, true, margin, gw3).ok())
            << what;
        expect_same(cam_cone, gw3, 2e-5, what + ", level 3");
      }
    }
    // Not vacuous: most shapes start earlier than the old rule (minimum range - 5 cm).
    EXPECT_GT(later_than_old, 10);
  }
}

TEST(ConeHull, BadInputGivesTheWholeImageCone) {
  const cam::CameraModel c = pmd();
  ConeHullBuilder builder(c, kBox, kMaxCorners);
  Cone cone;
  const auto expect_safe = [&](const ConeResult& r, const char* what) {
    EXPECT_EQ(r.status, ConeStatus::kBadInput) << what;
    expect_same(cone, builder.image_cone(), 0.0, what);
  };
  expect_safe(builder.build({}, 0.0, cone), "no pixels");
  const std::vector<geo::Pixel> outside{{10, 10}, {160, 10}};
  expect_safe(builder.build(outside, 0.0, cone), "pixel outside");
  const std::vector<geo::Pixel> negative{{-1, 10}};
  expect_safe(builder.build(negative, 0.0, cone), "negative pixel");
  const std::vector<wire::PixelSample> px{{10, 10, 2.0f}, {10, 120, 2.0f}};
  expect_safe(builder.build_from_pixels(px, true, 0.05, cone), "sample outside");
  expect_safe(builder.build_from_pixels({}, true, 0.05, cone), "no samples");
  const RayTable rays(c, kBox);
  std::vector<wire::Point3f> pts(2);
  const std::vector<wire::PixelSample> one{{10, 10, 2.0f}};
  ASSERT_TRUE(lift_surface(rays, one, pts).ok);
  expect_safe(builder.build_from_points(std::span(pts).first(1), true, 0.05, cone), "odd count");
  pts[0].x = std::numeric_limits<float>::quiet_NaN();
  expect_safe(builder.build_from_points(pts, true, 0.05, cone), "NaN point");
  const Vec3 behind = c.focal_point() - c.camera_to_world.linear().col(2);
  pts[0] = pts[1] = {static_cast<float>(behind.x()), static_cast<float>(behind.y()),
                     static_cast<float>(behind.z())};
  expect_safe(builder.build_from_points(pts, true, 0.05, cone), "point behind the camera");
  // The safe state covers the whole image: every pixel's footprint.
  const std::vector<geo::Pixel> image{{0, 0}, {159, 0}, {159, 119}, {0, 119}};
  check_cone(c, image, builder.image_cone(), {ConeStatus::kOk, 4, c.near_m, builder.z_far()}, true,
             0.0, 9);
}

TEST(ConeHull, TooSmallOutputIsReported) {
  ConeHullBuilder builder(pmd(), kBox, kMaxCorners);
  std::vector<geo::Pixel> disc;
  for (int i = 0; i < 30; ++i)
    disc.push_back({80 + static_cast<int>(std::lround(40 * std::cos(0.2 * i))),
                    60 + static_cast<int>(std::lround(40 * std::sin(0.2 * i)))});
  geo::FixedPolytope<12, 8> small;
  EXPECT_EQ(builder.build(disc, 0.0, small).status, ConeStatus::kNoCapacity);
  expect_same(small, builder.image_cone(), 0.0, "safe state");
  geo::FixedPolytope<4, 4> tiny;
  tiny.push_vertex(Vec3::Zero());
  EXPECT_EQ(builder.build(disc, 0.0, tiny).status, ConeStatus::kNoCapacity);
  EXPECT_TRUE(tiny.empty());
}

TEST(ConeHull, RejectsInvalidSetups) {
  cam::CameraModel c = pmd();
  EXPECT_THROW(ConeHullBuilder(c, geo::Aabb{}, 64), std::invalid_argument);
  EXPECT_THROW(ConeHullBuilder(c, kBox, 3), std::invalid_argument);
  c.far_m = c.near_m;
  EXPECT_THROW(ConeHullBuilder(c, kBox, 64), std::invalid_argument);
}

TEST(ConeHull, LevelFourVerticesAreTheHullsVertices) {
  ConeHullBuilder builder(pmd(), kBox, kMaxCorners);
  Cone cone;
  const std::vector<geo::Pixel> sil{{10, 10}, {50, 12}, {30, 40}};
  ASSERT_TRUE(builder.build(sil, 1.0, cone).ok());
  std::vector<wire::Point3f> out(cone.vertices().size());
  ASSERT_EQ(write_vertices(cone, out), cone.vertices().size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].x, static_cast<float>(cone.vertices()[i].x()));
    EXPECT_EQ(out[i].z, static_cast<float>(cone.vertices()[i].z()));
  }
  EXPECT_EQ(write_vertices(cone, std::span(out).first(3)), 0u);
}

}  // namespace
}  // namespace vigil::pipeline
