// Camera model: projection, back-projection, undistortion, view volume, presets, look_at.
// Pure unit tests (no OpenCV; the OpenCV comparison is oracle_camera_opencv.cpp).
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in camera_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "shared/camera/camera_model.hpp"
#include "shared/camera/distortion.hpp"

namespace vigil::cam {
namespace {

using geo::Pose;
using geo::Vec2;
using geo::Vec3;

constexpr double kDeg = std::numbers::pi / 180.0;

CameraModel simple_camera(double fx, double fy, double cx, double cy, int w, int h) {
  CameraModel m;
  m.intrinsics.width = w;
  m.intrinsics.height = h;
  m.intrinsics.fx = fx;
  m.intrinsics.fy = fy;
  m.intrinsics.cx = cx;
  m.intrinsics.cy = cy;
  m.near_m = 0.1;
  m.far_m = 10.0;
  return m;
}

Pose some_pose() {
  return look_at(Vec3(2.0, -1.5, 3.0), Vec3(0.1, 0.2, 0.8));
}

// Distortion sets of real-lens magnitude (barrel, pincushion, with tangential terms).
void set_distortion(Intrinsics& k, double k1, double k2, double p1, double p2, double k3) {
  k.k1 = k1;
  k.k2 = k2;
  k.p1 = p1;
  k.p2 = p2;
  k.k3 = k3;
}

TEST(CameraProjection, PinholeHandComputed) {
  const CameraModel m = simple_camera(500, 400, 320, 240, 640, 480);
  // Camera at the world origin looking along +z: (0.4, -0.3, 2) -> (500 * 0.2 + 320,
  // 400 * -0.15 + 240) = (420, 180).
  const auto px = m.project(Vec3(0.4, -0.3, 2.0));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 420.0, 1e-12);
  EXPECT_NEAR(px->y(), 180.0, 1e-12);
  EXPECT_FALSE(m.project(Vec3(0.4, -0.3, -2.0)).has_value());  // behind
  EXPECT_FALSE(m.project(Vec3(0.4, -0.3, 0.0)).has_value());   // in the focal plane
  EXPECT_FALSE(m.project(Vec3(0.0, 0.0, std::nan(""))).has_value());
}

TEST(CameraProjection, DistortionHandComputed) {
  CameraModel m = simple_camera(100, 100, 0, 0, 640, 480);
  set_distortion(m.intrinsics, 0.1, 0.01, 0.001, -0.002, 0.001);
  // n = (0.2, 0.1): r2 = 0.05, radial = 1 + 0.005 + 0.000025 + 0.000000125 = 1.005025125
  // xd = 0.2 * radial + 2 p1 x y + p2 (r2 + 2 x^2) = 0.201005025 + 0.00004 - 0.00026
  //    = 0.200785025
  // yd = 0.1 * radial + p1 (r2 + 2 y^2) + 2 p2 x y = 0.1005025125 + 0.00007 - 0.00008
  //    = 0.1004925125
  const auto px = m.project(Vec3(0.4, 0.2, 2.0));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 20.0785025, 1e-10);
  EXPECT_NEAR(px->y(), 10.04925125, 1e-10);
}

TEST(CameraProjection, PoseIsApplied) {
  CameraModel m = simple_camera(500, 500, 320, 240, 640, 480);
  // Camera at (1, 2, 3) looking along world -x: camera z = -X, x = -X cross Z = +Y, y = -Z.
  m.camera_to_world = look_at(Vec3(1, 2, 3), Vec3(-5, 2, 3));
  // World (0, 2.5, 2.5) relative (-1, 0.5, -0.5): camera (0.5, 0.5, 1) -> (570, 490).
  const auto px = m.project(Vec3(0.0, 2.5, 2.5));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 570.0, 1e-9);
  EXPECT_NEAR(px->y(), 490.0, 1e-9);
}

TEST(CameraProjection, RejectsPointsBeyondTheDistortionFold) {
  CameraModel m = pmd_vision_19k(Pose::Identity());
  m.intrinsics.k1 = -0.3;
  // d/dr [r (1 + k1 r^2)] = 1 - 0.9 r^2 vanishes at r = 1.054 (46.5 deg off axis).
  EXPECT_TRUE(radially_monotonic(m.intrinsics, 1.0));
  EXPECT_FALSE(radially_monotonic(m.intrinsics, 1.2));
  // n = (1.7, 0), 59.5 deg off axis, far outside the 40 deg field of view: the bare formula
  // gives x_d = 1.7 (1 - 0.3 * 2.89) = 0.2261, u = 219.8 * 0.2261 + 79.5 = 129.2, inside the
  // image. It must not be reported as seen.
  const double u_naive = m.intrinsics.fx * 1.7 * (1.0 - 0.3 * 1.7 * 1.7) + m.intrinsics.cx;
  EXPECT_GT(u_naive, 0.0);
  EXPECT_LT(u_naive, 159.0);
  EXPECT_FALSE(m.project(Vec3(1.7, 0.0, 1.0)).has_value());
  EXPECT_TRUE(m.project(Vec3(0.3, 0.0, 1.0)).has_value());
  // Positive coefficients never fold.
  Intrinsics k = m.intrinsics;
  set_distortion(k, 0.2, 0.05, 0, 0, 0.01);
  EXPECT_TRUE(radially_monotonic(k, 1e6));
  // k2 < 0 alone: g(t) = 1 - 0.5 t^2 vanishes at t = 1.4142.
  set_distortion(k, 0.0, -0.1, 0, 0, 0.0);
  EXPECT_TRUE(radially_monotonic(k, 1.4));
  EXPECT_FALSE(radially_monotonic(k, 1.42));
  // g(t) = 1 - 0.6 t + 0.7 t^3 has its minimum at t = 0.5345, g = 0.786 > 0: one-to-one.
  set_distortion(k, -0.2, 0.0, 0, 0, 0.1);
  EXPECT_TRUE(radially_monotonic(k, 100.0));
  // g(t) = 1 - 3 t + 0.7 t^3 dips below zero between its roots 0.35 and 1.87; beyond it rises
  // again, so a point at t = 4 passes the endpoint test but not the interior one.
  set_distortion(k, -1.0, 0.0, 0, 0, 0.1);
  EXPECT_FALSE(radially_monotonic(k, 4.0));
}

struct DistortionCase {
  double k1, k2, p1, p2, k3;
};
constexpr DistortionCase kDistortions[] = {
    {0, 0, 0, 0, 0},
    {-0.25, 0.08, 0.001, -0.0015, -0.01},  // barrel, like a wide-angle PMD lens
    {0.15, -0.02, -0.002, 0.001, 0.003},   // pincushion
    {-0.05, 0.01, 0.003, 0.002, 0.0},      // mild, strong tangential
};

TEST(CameraBackProjection, RoundTripsThroughProject) {
  std::mt19937_64 rng(7);
  for (const bool pmd : {true, false}) {
    for (const DistortionCase& dc : kDistortions) {
      CameraModel m = pmd ? pmd_vision_19k(some_pose()) : colour_firewire(some_pose());
      if (!pmd) {  // a 90 deg lens sees up to r = 1.25: keep the calibration physical there
        set_distortion(m.intrinsics, 0.3 * dc.k1, 0.1 * dc.k2, dc.p1, dc.p2, 0.1 * dc.k3);
      } else {
        set_distortion(m.intrinsics, dc.k1, dc.k2, dc.p1, dc.p2, dc.k3);
      }
      const Intrinsics& k = m.intrinsics;
      std::uniform_real_distribution<double> u(-0.5, k.width - 0.5), v(-0.5, k.height - 0.5),
          range(0.05, 12.0);
      for (int i = 0; i < 2000; ++i) {
        const Vec2 px(u(rng), v(rng));
        const double r = range(rng);
        const Vec3 p = m.back_project(px, r);
        EXPECT_NEAR((p - m.focal_point()).norm(), r, 1e-12 * (1 + r));
        const auto back = m.project(p);
        ASSERT_TRUE(back.has_value());
        ASSERT_LT((*back - px).norm(), 1e-9) << "pixel " << px.transpose() << " k1 " << k.k1;
        const Vec3 ray = m.ray_camera(px);
        EXPECT_EQ(ray.z(), 1.0);
        EXPECT_NEAR(m.ray_world(px).norm(), 1.0, 1e-14);
      }
    }
  }
}

TEST(CameraBackProjection, PrincipalPointIsTheOpticalAxis) {
  const Pose pose = some_pose();
  const CameraModel m = pmd_vision_19k(pose);
  const Vec3 ray = m.ray_world(Vec2(79.5, 59.5));
  EXPECT_LT((ray - pose.linear().col(2)).norm(), 1e-15);
  const Vec3 p = m.back_project(Vec2(79.5, 59.5), 3.0);
  EXPECT_LT((p - (pose.translation() + 3.0 * pose.linear().col(2))).norm(), 1e-14);
}

TEST(CameraUndistort, InvertsDistortToRoundOff) {
  // Also checks distort()'s Jacobian indirectly: Newton only converges quadratically, within
  // the iteration budget, with the right derivative.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> c(-1, 1);
  for (int i = 0; i < 200; ++i) {
    Intrinsics k;
    k.width = k.height = 100;
    k.fx = k.fy = 1;
    set_distortion(k, 0.3 * c(rng), 0.1 * c(rng), 0.003 * c(rng), 0.003 * c(rng), 0.02 * c(rng));
    for (int j = 0; j < 50; ++j) {
      const Vec2 n(0.5 * c(rng), 0.5 * c(rng));
      const Vec2 d = distort(k, n);
      const Vec2 back = undistort(k, d);
      ASSERT_LT((back - n).norm(), 1e-13) << "k1 " << k.k1 << " n " << n.transpose();
    }
  }
}

TEST(CameraPresets, PmdVision19k) {
  const CameraModel m = pmd_vision_19k(Pose::Identity());
  EXPECT_EQ(m.type, SensorType::kPmd);
  EXPECT_EQ(m.intrinsics.width, 160);
  EXPECT_EQ(m.intrinsics.height, 120);
  EXPECT_NEAR(m.intrinsics.fx, 80.0 / std::tan(20.0 * kDeg), 1e-12);  // = 219.7982
  EXPECT_NEAR(m.intrinsics.fx, 219.7982, 1e-4);
  EXPECT_EQ(m.intrinsics.fy, m.intrinsics.fx);
  EXPECT_EQ(m.intrinsics.cx, 79.5);
  EXPECT_EQ(m.intrinsics.cy, 59.5);
  EXPECT_EQ(m.intrinsics.k1, 0.0);
  EXPECT_EQ(m.fps, 10.0);
  EXPECT_EQ(m.near_m, 0.1);
  EXPECT_EQ(m.far_m, 7.5);
  EXPECT_EQ(m.max_range_m, 7.5);
  // The horizontal aperture between the outer edges of the sensor area is 40 degrees.
  const Vec3 left = m.ray_world(Vec2(-0.5, 59.5)), right = m.ray_world(Vec2(159.5, 59.5));
  EXPECT_NEAR(std::acos(left.dot(right)), 40.0 * kDeg, 1e-12);
}

TEST(CameraPresets, ColourFirewire) {
  const CameraModel m = colour_firewire(Pose::Identity());
  EXPECT_EQ(m.type, SensorType::kColour);
  EXPECT_EQ(m.intrinsics.width, 640);
  EXPECT_EQ(m.intrinsics.height, 480);
  EXPECT_NEAR(m.intrinsics.fx, 320.0, 1e-12);  // (640 / 2) / tan(45 deg)
  EXPECT_EQ(m.intrinsics.fy, m.intrinsics.fx);
  EXPECT_EQ(m.intrinsics.cx, 319.5);
  EXPECT_EQ(m.intrinsics.cy, 239.5);
  EXPECT_EQ(m.fps, 30.0);
  EXPECT_EQ(m.near_m, 0.1);
  EXPECT_EQ(m.far_m, 10.0);
  EXPECT_TRUE(std::isinf(m.max_range_m));
  const Vec3 left = m.ray_world(Vec2(-0.5, 239.5)), right = m.ray_world(Vec2(639.5, 239.5));
  EXPECT_NEAR(std::acos(left.dot(right)), 90.0 * kDeg, 1e-12);
  // Vertical aperture 2 atan(240 / 320) = 73.74 deg.
  const Vec3 top = m.ray_world(Vec2(319.5, -0.5)), bottom = m.ray_world(Vec2(319.5, 479.5));
  EXPECT_NEAR(std::acos(top.dot(bottom)), 2.0 * std::atan(0.75), 1e-12);
}

// ---- view volume ----------------------------------------------------------------------------

using Frustum = geo::FixedPolytope<8, 6>;

// Camera-frame point of a world point.
Vec3 to_camera(const CameraModel& m, const Vec3& w) {
  return m.camera_to_world.inverse() * w;
}

bool projects_into_pixel_rect(const CameraModel& m, const Vec3& w, double margin_px) {
  const auto px = m.project(w);
  if (!px) return false;
  const Intrinsics& k = m.intrinsics;
  return px->x() >= margin_px && px->x() <= k.width - 1 - margin_px && px->y() >= margin_px &&
         px->y() <= k.height - 1 - margin_px;
}

// Uniform samples in a box around the seen space (camera frame: 20% wider than the rays through
// the sensor area's corners and side midpoints), returned with their camera-frame coordinates.
class Sampler {
 public:
  explicit Sampler(const CameraModel& m) : to_world_(m.camera_to_world) {
    const double w = m.intrinsics.width - 0.5, h = m.intrinsics.height - 0.5;
    double tx = 0, ty = 0;
    for (const Vec2& px :
         {Vec2(-0.5, -0.5), Vec2(w, -0.5), Vec2(w, h), Vec2(-0.5, h), Vec2(-0.5, 0.5 * h),
          Vec2(w, 0.5 * h), Vec2(0.5 * w, -0.5), Vec2(0.5 * w, h)}) {
      const Vec3 r = m.ray_camera(px);
      tx = std::max(tx, std::abs(r.x()));
      ty = std::max(ty, std::abs(r.y()));
    }
    const double zmax = 1.1 * m.far_m;
    x_ = std::uniform_real_distribution<double>(-1.2 * tx * zmax, 1.2 * tx * zmax);
    y_ = std::uniform_real_distribution<double>(-1.2 * ty * zmax, 1.2 * ty * zmax);
    z_ = std::uniform_real_distribution<double>(-0.2, zmax);
  }
  // Returns the world point; `camera` receives it in the camera frame.
  Vec3 operator()(std::mt19937_64& rng, Vec3& camera) {
    camera = Vec3(x_(rng), y_(rng), z_(rng));
    return to_world_ * camera;
  }

 private:
  Pose to_world_;
  std::uniform_real_distribution<double> x_, y_, z_;
};

TEST(CameraViewVolume, PinholeFrustumIsExactlyTheSeenSpace) {
  const CameraModel m = colour_firewire(some_pose());  // no range limit: far face at far_m
  Frustum f;
  m.view_volume(f);
  ASSERT_EQ(f.vertices().size(), 8u);
  ASSERT_EQ(f.planes().size(), 6u);
  // Vertices: the rays through the four corner pixel centres at z = near and z = far.
  const Vec2 corners[4] = {{0, 0}, {639, 0}, {639, 479}, {0, 479}};
  for (int i = 0; i < 8; ++i) {
    const Vec3 c = to_camera(m, f.vertices()[i]);
    EXPECT_NEAR(c.z(), i < 4 ? 0.1 : 10.0, 1e-12);
    const auto px = m.project(f.vertices()[i]);
    ASSERT_TRUE(px.has_value());
    EXPECT_LT((*px - corners[i % 4]).norm(), 1e-9);
  }
  std::mt19937_64 rng(3);
  Sampler sample(m);
  int inside = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3 c;
    const Vec3 w = sample(rng, c);
    const bool seen = c.z() >= m.near_m && c.z() <= m.far_m && projects_into_pixel_rect(m, w, 0);
    // Skip the thin band where round-off decides.
    const bool clear =
        c.z() >= m.near_m + 1e-9 && c.z() <= m.far_m - 1e-9 &&
        (projects_into_pixel_rect(m, w, 1e-6) || !projects_into_pixel_rect(m, w, -1e-6));
    if (!clear) continue;
    EXPECT_EQ(f.contains(w, 1e-12), seen) << "camera point " << c.transpose();
    inside += seen;
  }
  EXPECT_GT(inside, 1000);  // the sampling exercised both outcomes
}

TEST(CameraViewVolume, PmdFarFaceStaysWithinTheUnambiguousRange) {
  const CameraModel m = pmd_vision_19k(some_pose());
  Frustum f;
  m.view_volume(f);
  ASSERT_EQ(f.vertices().size(), 8u);
  // Corner ray at pixel centre (0, 0): n = (79.5, 59.5) / 219.7982, |n|^2 = 0.2041; the far
  // corners lie at range 7.5 exactly, so z_far = 7.5 / sqrt(1 + |n|^2) = 6.8349 (not 7.5: that
  // would put the corners at range 8.23 m, beyond the unambiguous range).
  const double fx = 80.0 / std::tan(20.0 * kDeg);
  const double n2 = (79.5 * 79.5 + 59.5 * 59.5) / (fx * fx);
  const double z_far = 7.5 / std::sqrt(1.0 + n2);
  EXPECT_NEAR(z_far, 6.8349, 1e-4);
  for (int i = 4; i < 8; ++i) {
    EXPECT_NEAR((f.vertices()[i] - m.focal_point()).norm(), 7.5, 1e-9);
    EXPECT_NEAR(to_camera(m, f.vertices()[i]).z(), z_far, 1e-9);
  }
  std::mt19937_64 rng(5);
  Sampler sample(m);
  for (int i = 0; i < 10000; ++i) {
    Vec3 c;
    const Vec3 w = sample(rng, c);
    if (f.contains(w)) {
      EXPECT_LE((w - m.focal_point()).norm(), 7.5 + 1e-9);
    }
  }
}

// Every point of the polytope must be seen; almost all of the seen space must be in it.
void check_inside_and_tight(const CameraModel& m, double min_coverage) {
  Frustum f;
  m.view_volume(f);
  ASSERT_EQ(f.vertices().size(), 8u) << "k1 " << m.intrinsics.k1;
  ASSERT_EQ(f.planes().size(), 6u);
  std::mt19937_64 rng(9);
  // Points of the polytope: random convex combinations of its vertices, plus its vertices.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    Vec3 p = Vec3::Zero();
    double sum = 0;
    for (const Vec3& v : f.vertices()) {
      const double wgt = std::pow(unit(rng), 4.0);  // skewed weights reach faces and corners
      p += wgt * v;
      sum += wgt;
    }
    p /= sum;
    const auto px = m.project(p);
    ASSERT_TRUE(px.has_value());
    ASSERT_TRUE(m.in_image(*px)) << px->transpose();
    // The construction keeps it within 0.01 px (+ curvature between samples) of the pixel
    // centres' rectangle, well inside the sensor area.
    ASSERT_TRUE(projects_into_pixel_rect(m, p, -0.02)) << px->transpose();
  }
  for (const Vec3& v : f.vertices())
    ASSERT_TRUE(projects_into_pixel_rect(m, v, -0.02));
  int seen = 0, covered = 0;
  Sampler sample(m);
  for (int i = 0; i < 8000; ++i) {
    Vec3 c;
    const Vec3 w = sample(rng, c);
    if (f.contains(w)) {
      EXPECT_GE(c.z(), m.near_m - 1e-9);
      EXPECT_LE(c.z(), m.far_m + 1e-9);
      EXPECT_TRUE(projects_into_pixel_rect(m, w, -0.02));
    }
    if (c.z() >= m.near_m && c.z() <= m.far_m && projects_into_pixel_rect(m, w, 0.0)) {
      ++seen;
      covered += f.contains(w);
    }
  }
  ASSERT_GT(seen, 1000);
  EXPECT_GE(static_cast<double>(covered) / seen, min_coverage) << "k1 " << m.intrinsics.k1;
}

TEST(CameraViewVolume, DistortedFrustumLiesInsideTheSeenSpace) {
  for (const DistortionCase& dc : kDistortions) {
    CameraModel pmd = pmd_vision_19k(some_pose());
    pmd.max_range_m = std::numeric_limits<double>::infinity();  // compare with z bounds only
    set_distortion(pmd.intrinsics, dc.k1, dc.k2, dc.p1, dc.p2, dc.k3);
    check_inside_and_tight(pmd, 0.93);
    CameraModel colour = colour_firewire(some_pose());
    set_distortion(colour.intrinsics, 0.3 * dc.k1, 0.1 * dc.k2, dc.p1, dc.p2, 0.1 * dc.k3);
    check_inside_and_tight(colour, 0.93);
  }
}

TEST(CameraViewVolume, DegenerateInputGivesNothingSeen) {
  Frustum f;
  CameraModel m = pmd_vision_19k(some_pose());
  m.near_m = 0.0;
  m.view_volume(f);
  EXPECT_TRUE(f.empty());
  m = pmd_vision_19k(some_pose());
  m.far_m = 0.05;
  m.view_volume(f);
  EXPECT_TRUE(f.empty());
  m = pmd_vision_19k(some_pose());
  m.intrinsics.fx = 0.0;
  m.view_volume(f);
  EXPECT_TRUE(f.empty());
  EXPECT_FALSE(m.project(Vec3(0, 0, 1)).has_value());
  m = pmd_vision_19k(some_pose());
  geo::FixedPolytope<4, 6> small;
  m.view_volume(small);
  EXPECT_TRUE(small.empty());
  // A calibration whose image reaches beyond the fold of the model cannot be bounded by its
  // border rays; whatever comes out must still be seen space.
  m.intrinsics.k1 = -1.5;
  m.view_volume(f);
  for (const Vec3& v : f.vertices()) {
    const auto px = m.project(v);
    ASSERT_TRUE(px.has_value());
    EXPECT_TRUE(m.in_image(*px));
  }
}

// ---- look_at --------------------------------------------------------------------------------

void expect_rotation(const Pose& p) {
  const geo::Mat3 r = p.linear();
  ASSERT_TRUE(r.allFinite());
  EXPECT_LT((r.transpose() * r - geo::Mat3::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

TEST(CameraLookAt, OrthonormalAndUpright) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> c(-4, 4);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 pos(c(rng), c(rng), c(rng)), target(c(rng), c(rng), c(rng));
    const Pose p = look_at(pos, target);
    expect_rotation(p);
    EXPECT_LT((p.translation() - pos).norm(), 1e-15);
    const Vec3 x = p.linear().col(0), y = p.linear().col(1), z = p.linear().col(2);
    EXPECT_LT((z - (target - pos).normalized()).norm(), 1e-12);
    EXPECT_NEAR(x.z(), 0.0, 1e-12);  // image rows are horizontal: no roll
    EXPECT_LE(y.z(), 1e-12);         // image up (-y) points upward in the world
  }
}

TEST(CameraLookAt, TargetProjectsToCentreAndUpIsUp) {
  const Vec3 target(0.3, -0.2, 0.9);
  const CameraModel m = colour_firewire(look_at(Vec3(3.5, 3.5, 2.8), target));
  const auto c = m.project(target);
  ASSERT_TRUE(c.has_value());
  EXPECT_LT((*c - Vec2(319.5, 239.5)).norm(), 1e-9);
  const auto above = m.project(target + Vec3(0, 0, 0.2));
  ASSERT_TRUE(above.has_value());
  EXPECT_LT(above->y(), c->y() - 1.0);    // higher in the world = higher in the image
  EXPECT_NEAR(above->x(), c->x(), 1e-9);  // straight above stays in the same column
}

TEST(CameraLookAt, StraightDownAndUp) {
  const Pose down = look_at(Vec3(1, 2, 4), Vec3(1, 2, 0));
  expect_rotation(down);
  EXPECT_LT((down.linear().col(2) - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((down.linear().col(0) - Vec3(1, 0, 0)).norm(), 1e-15);   // documented choice
  EXPECT_LT((down.linear().col(1) - Vec3(0, -1, 0)).norm(), 1e-15);  // image up = world +y
  const Pose up = look_at(Vec3(1, 2, 0), Vec3(1, 2, 4));
  expect_rotation(up);
  EXPECT_LT((up.linear().col(2) - Vec3(0, 0, 1)).norm(), 1e-15);
  // Nearly straight down: still a clean rotation.
  const Pose nearly = look_at(Vec3(1, 2, 4), Vec3(1 + 1e-11, 2, 0));
  expect_rotation(nearly);
  EXPECT_LT((nearly.linear().col(2) - Vec3(0, 0, -1)).norm(), 1e-10);
}

TEST(CameraLookAt, CoincidentPointsAreRejected) {
  EXPECT_THROW(look_at(Vec3(1, 2, 3), Vec3(1, 2, 3)), std::invalid_argument);
  EXPECT_THROW(look_at(Vec3(1, 2, std::nan("")), Vec3(0, 0, 0)), std::invalid_argument);
}

// ---- allocation-free ------------------------------------------------------------------------

TEST(CameraModelAlloc, HotPathAllocatesNothing) {
  CameraModel m = pmd_vision_19k(some_pose());
  set_distortion(m.intrinsics, -0.25, 0.08, 0.001, -0.0015, -0.01);
  Frustum f;
  double sink = 0;
  test::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    const Vec2 px(1.3 * i, 0.9 * i);
    const Vec3 p = m.back_project(px, 2.0);
    if (const auto q = m.project(p)) sink += q->x();
    sink += m.ray_world(px).x();
  }
  m.view_volume(f);
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(f.vertices().size(), 8u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace vigil::cam
