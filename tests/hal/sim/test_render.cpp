// Renderers of the simulated workcell: RNG, ray casting, PMD depth frames, colour Bayer frames.
// Expected values come from closed-form geometry, exact signed-distance functions (sphere
// tracing) and std::erfc, not from the code under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/sim/raycast.hpp"
#include "hal/sim/render_colour.hpp"
#include "hal/sim/render_depth.hpp"
#include "hal/sim/rng.hpp"
#include "shared/camera/camera_model.hpp"
#include "tests/support/alloc_counter.hpp"

namespace vigil::sim {
namespace {

using geo::Pose;
using geo::Vec2;
using geo::Vec3;
constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Scene helpers

ScenePrimitive make_sphere(const Vec3& c, double r, std::uint16_t truth = kTruthFirstObject) {
  ScenePrimitive p;
  p.kind = ShapeKind::kSphere;
  p.sphere = {c, r};
  p.truth_id = truth;
  p.reflectivity = 0.8f;
  return p;
}

ScenePrimitive make_capsule(const Vec3& a, const Vec3& b, double r,
                            std::uint16_t truth = kTruthRobot) {
  ScenePrimitive p;
  p.kind = ShapeKind::kCapsule;
  p.capsule = {a, b, r};
  p.truth_id = truth;
  return p;
}

ScenePrimitive make_box(const Pose& pose, const Vec3& half,
                        std::uint16_t truth = kTruthBackground) {
  ScenePrimitive p;
  p.kind = ShapeKind::kBox;
  p.box = {pose, half};
  p.truth_id = truth;
  return p;
}

ScenePrimitive make_cylinder(const Pose& pose, double r, double hh,
                             std::uint16_t truth = kTruthFirstObject) {
  ScenePrimitive p;
  p.kind = ShapeKind::kCylinder;
  p.cylinder = {pose, r, hh};
  p.truth_id = truth;
  return p;
}

Pose translation(const Vec3& t) {
  Pose p = Pose::Identity();
  p.translation() = t;
  return p;
}

Pose rotation(double angle, const Vec3& axis, const Vec3& t) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

// A wall facing a camera that looks along +y: its front face is the plane y = y_front.
ScenePrimitive wall_at(double y_front, float reflectivity = 0.9f) {
  ScenePrimitive w = make_box(translation(Vec3(0, y_front + 0.05, 1)), Vec3(30, 0.05, 30));
  w.reflectivity = reflectivity;
  return w;
}

cam::CameraModel pmd_looking_along_y() {
  return cam::pmd_vision_19k(cam::look_at(Vec3(0, 0, 1), Vec3(0, 5, 1)));
}

// A small colour camera (keeps Debug and sanitizer runs fast); 90 degree aperture like the preset.
cam::CameraModel small_colour(const Pose& pose, int w = 64, int h = 48) {
  cam::CameraModel m = cam::colour_firewire(pose);
  m.intrinsics.width = w;
  m.intrinsics.height = h;
  m.intrinsics.fx = m.intrinsics.fy = 0.5 * w;  // tan(45 deg) = 1
  m.intrinsics.cx = 0.5 * (w - 1);
  m.intrinsics.cy = 0.5 * (h - 1);
  return m;
}

struct DepthBuffers {
  explicit DepthBuffers(int w, int h)
      : width(w), height(h), range(w * h), amp(w * h), valid(w * h), truth(w * h) {}
  DepthFrameView view() { return {width, height, range, amp, valid, truth}; }
  std::size_t at(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
  int width, height;
  std::vector<float> range, amp;
  std::vector<std::uint8_t> valid;
  std::vector<std::uint16_t> truth;
};

struct BayerBuffers {
  explicit BayerBuffers(int w, int h) : width(w), height(h), raw(w * h), truth(w * h) {}
  BayerFrameView view() { return {width, height, raw, truth}; }
  std::size_t at(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
  int width, height;
  std::vector<std::uint8_t> raw;
  std::vector<std::uint16_t> truth;
};

// Ray-sphere entry from the closed form (the test's own derivation).
double sphere_range(const Vec3& o, const Vec3& d_in, const Vec3& c, double r) {
  const Vec3 d = d_in.normalized();
  const double b = d.dot(c - o);
  const double h = b * b - ((c - o).squaredNorm() - r * r);
  return h < 0 ? kInf : b - std::sqrt(h);
}

// ---------------------------------------------------------------------------------------------
// RNG

TEST(Rng, MatchesReferenceSplitmixAndXoshiro) {
  std::uint64_t s = 0;
  EXPECT_EQ(splitmix64(s), 0xE220A8397B1DCDAFull);  // published first output for seed 0
  EXPECT_EQ(splitmix64(s), 0x6E789E6AA1B965F4ull);
  // xoshiro256** reference algorithm (Blackman & Vigna), state from splitmix64 of the seed,
  // computed with an independent Python transcription.
  Rng a(0);
  EXPECT_EQ(a.next_u64(), 0x99EC5F36CB75F2B4ull);
  EXPECT_EQ(a.next_u64(), 0xBF6E1F784956452Aull);
  EXPECT_EQ(a.next_u64(), 0x1A5F849D4933E6E0ull);
  Rng b(12345);
  EXPECT_EQ(b.next_u64(), 0xBE6A36374160D49Bull);
  EXPECT_EQ(b.next_u64(), 0x214AAA0637A688C6ull);
  EXPECT_EQ(b.next_u64(), 0xF69D16DE9954D388ull);
}

TEST(Rng, UniformInRangeWithCorrectMean) {
  Rng r(7);
  double sum = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / kN, 0.5, 0.005);
}

TEST(Rng, GaussianMatchesNormalDistribution) {
  Rng r(42);
  constexpr int kN = 400000;
  const std::vector<double> edges{-3.6, -3.0, -2.0, -1.0, -0.5, 0.0, 0.3, 1.0, 2.0, 3.0, 3.6};
  std::vector<int> below(edges.size(), 0);
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < kN; ++i) {
    const double g = r.gaussian();
    sum += g;
    sum2 += g * g;
    sum4 += g * g * g * g;
    for (std::size_t k = 0; k < edges.size(); ++k)
      below[k] += g < edges[k];
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.01);
  EXPECT_NEAR(sum2 / kN, 1.0, 0.01);
  EXPECT_NEAR(sum4 / kN, 3.0, 0.06);  // kurtosis: checks the tails and wedges
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const double p = 0.5 * std::erfc(-edges[k] / std::sqrt(2.0));
    const double se = std::sqrt(p * (1 - p) / kN);
    EXPECT_NEAR(static_cast<double>(below[k]) / kN, p, 5 * se + 1e-5) << "at " << edges[k];
  }
}

TEST(Rng, FrameSeedsAreDistinctAndStable) {
  EXPECT_EQ(frame_seed(1, 2, 3), frame_seed(1, 2, 3));
  EXPECT_NE(frame_seed(1, 2, 3), frame_seed(1, 2, 4));
  EXPECT_NE(frame_seed(1, 2, 3), frame_seed(1, 3, 3));
  EXPECT_NE(frame_seed(1, 2, 3), frame_seed(2, 2, 3));
  EXPECT_NE(frame_seed(0, 0, 1), frame_seed(0, 1, 0));  // camera and frame do not commute
  Rng a(frame_seed(9, 0, 0)), b(frame_seed(9, 0, 0));
  for (int i = 0; i < 100; ++i)
    ASSERT_EQ(a.gaussian(), b.gaussian());
}

// ---------------------------------------------------------------------------------------------
// Ray casting: closed-form cases

void expect_hit(const ScenePrimitive& p, const Vec3& o, const Vec3& d, double t,
                const Vec3& normal) {
  const auto hit = raycast(p, o, d);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, t, 1e-12);
  EXPECT_TRUE(hit->normal.isApprox(normal, 1e-9)) << hit->normal.transpose();
}

TEST(Raycast, Sphere) {
  const ScenePrimitive s = make_sphere(Vec3(5, 0, 0), 1.0);
  expect_hit(s, Vec3::Zero(), Vec3::UnitX(), 4.0, -Vec3::UnitX());
  const double x = 5 - std::sqrt(1 - 0.25);
  expect_hit(s, Vec3(0, 0.5, 0), Vec3(3, 0, 0), x, Vec3(x - 5, 0.5, 0));  // non-unit direction
  EXPECT_FALSE(raycast(s, Vec3(0, 1.01, 0), Vec3::UnitX()));
  EXPECT_FALSE(raycast(s, Vec3::Zero(), -Vec3::UnitX()));              // behind the origin
  expect_hit(s, Vec3(5, 0.2, 0), Vec3::UnitY(), 0.0, -Vec3::UnitY());  // starts inside
}

TEST(Raycast, Capsule) {
  const ScenePrimitive c = make_capsule(Vec3(0, -1, 5), Vec3(0, 1, 5), 0.5);
  expect_hit(c, Vec3::Zero(), Vec3::UnitZ(), 4.5, -Vec3::UnitZ());          // lateral
  expect_hit(c, Vec3(0, -5, 5), Vec3::UnitY(), 3.5, -Vec3::UnitY());        // cap tip
  expect_hit(c, Vec3(0.3, -5, 5), Vec3::UnitY(), 3.6, Vec3(0.6, -0.8, 0));  // cap off-axis
  expect_hit(c, Vec3(0, 5, 5), -Vec3::UnitY(), 3.5, Vec3::UnitY());         // other cap
  EXPECT_FALSE(raycast(c, Vec3(0.51, -5, 5), Vec3::UnitY()));  // parallel to the axis, outside
  EXPECT_FALSE(raycast(c, Vec3(0, 1.6, 0), Vec3::UnitZ()));    // passes beyond the cap
  expect_hit(c, Vec3(0.1, 0.9, 5), Vec3::UnitX(), 0.0, -Vec3::UnitX());  // starts inside
  // Degenerate segment: a sphere.
  const ScenePrimitive d = make_capsule(Vec3(0, 0, 5), Vec3(0, 0, 5), 0.5);
  expect_hit(d, Vec3::Zero(), Vec3::UnitZ(), 4.5, -Vec3::UnitZ());
}

TEST(Raycast, OrientedBox) {
  // Rotated 90 degrees about z: the local y half extent (2) lies along world x.
  const ScenePrimitive b = make_box(rotation(kPi / 2, Vec3::UnitZ(), Vec3(5, 0, 0)), Vec3(1, 2, 3));
  expect_hit(b, Vec3::Zero(), Vec3::UnitX(), 3.0, -Vec3::UnitX());
  expect_hit(b, Vec3(5, 0, -10), Vec3::UnitZ(), 7.0, -Vec3::UnitZ());
  expect_hit(b, Vec3(5, 10, 0), -Vec3::UnitY(), 9.0, Vec3::UnitY());
  EXPECT_FALSE(raycast(b, Vec3(0, 1.01, 0), Vec3::UnitX()));
  EXPECT_TRUE(raycast(b, Vec3(0, 0.99, 0), Vec3::UnitX()));
  EXPECT_FALSE(raycast(b, Vec3::Zero(), -Vec3::UnitX()));
  expect_hit(b, Vec3(6, 0.5, 1), Vec3::UnitY(), 0.0, -Vec3::UnitY());  // starts inside
  // Tilted 45 degrees about y: a ray along -z onto the top meets the face z' = 1 of the box.
  const ScenePrimitive t = make_box(rotation(kPi / 4, Vec3::UnitY(), Vec3::Zero()), Vec3(1, 1, 1));
  expect_hit(t, Vec3(0.5, 0, 10), -Vec3::UnitZ(), 10 - (std::sqrt(2.0) - 0.5),
             Vec3(1, 0, 1).normalized());
}

TEST(Raycast, CappedCylinder) {
  // Axis along world x (local z rotated by 90 degrees about y).
  const ScenePrimitive c = make_cylinder(rotation(kPi / 2, Vec3::UnitY(), Vec3(0, 0, 5)), 0.5, 1.0);
  expect_hit(c, Vec3::Zero(), Vec3::UnitZ(), 4.5, -Vec3::UnitZ());    // lateral
  expect_hit(c, Vec3(-5, 0, 5), Vec3::UnitX(), 4.0, -Vec3::UnitX());  // cap
  expect_hit(c, Vec3(5, 0.3, 5), -Vec3::UnitX(), 4.0, Vec3::UnitX());
  EXPECT_FALSE(raycast(c, Vec3(1.01, 0, 0), Vec3::UnitZ()));  // beyond the cap plane
  EXPECT_FALSE(raycast(c, Vec3(-5, 0.51, 5), Vec3::UnitX()));
  expect_hit(c, Vec3(0.9, 0, 5), Vec3::UnitY(), 0.0, -Vec3::UnitY());  // starts inside
}

TEST(Raycast, RejectsInvalidInput) {
  EXPECT_THROW(raycast(make_sphere(Vec3(1, 0, 0), 1), Vec3::Zero(), Vec3::Zero()),
               std::invalid_argument);
  EXPECT_THROW(raycast(make_sphere(Vec3(1, 0, 0), -1), Vec3::Zero(), Vec3::UnitX()),
               std::invalid_argument);
  EXPECT_THROW(raycast(make_sphere(Vec3(kInf, 0, 0), 1), Vec3::Zero(), Vec3::UnitX()),
               std::invalid_argument);
  Pose sheared = Pose::Identity();
  sheared.linear()(0, 1) = 0.5;
  EXPECT_THROW(raycast(make_box(sheared, Vec3(1, 1, 1)), Vec3(5, 0, 0), -Vec3::UnitX()),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Ray casting against an independent oracle: sphere tracing of exact signed distance functions.

double sdf(const ScenePrimitive& p, const Vec3& w) {
  switch (p.kind) {
    case ShapeKind::kSphere:
      return (w - p.sphere.center).norm() - p.sphere.radius;
    case ShapeKind::kCapsule: {
      const Vec3 ab = p.capsule.b - p.capsule.a;
      const double s = std::clamp((w - p.capsule.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      return (w - (p.capsule.a + s * ab)).norm() - p.capsule.radius;
    }
    case ShapeKind::kBox: {
      const Vec3 q = p.box.pose.inverse() * w;
      const Vec3 d = q.cwiseAbs() - p.box.half_extents;
      return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
    }
    case ShapeKind::kCylinder: {
      const Vec3 q = p.cylinder.pose.inverse() * w;
      const Vec2 d(std::hypot(q.x(), q.y()) - p.cylinder.radius,
                   std::abs(q.z()) - p.cylinder.half_height);
      return std::min(d.maxCoeff(), 0.0) + d.cwiseMax(0.0).norm();
    }
  }
  return kInf;
}

// First t with sdf <= eps, or +inf (the ray leaves the region or stalls grazing a surface).
double sphere_trace(const ScenePrimitive& p, const Vec3& o, const Vec3& d, bool& stalled) {
  stalled = false;
  double t = 0;
  for (int i = 0; i < 20000; ++i) {
    const double s = sdf(p, o + t * d);
    if (s <= 1e-10) return t;
    t += s;
    if (t > 50) return kInf;
  }
  stalled = true;
  return kInf;
}

TEST(Raycast, AgreesWithSphereTracingOnRandomRays) {
  Rng rng(2024);
  auto uvec = [&rng]() { return Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)); };
  std::vector<ScenePrimitive> shapes{
      make_sphere(Vec3(0.2, -0.1, 0.3), 0.7),
      make_capsule(Vec3(-0.5, 0.2, -0.3), Vec3(0.6, -0.4, 0.5), 0.35),
      make_box(rotation(0.7, Vec3(1, 2, 3), Vec3(0.1, 0.2, -0.1)), Vec3(0.8, 0.3, 0.5)),
      make_cylinder(rotation(1.1, Vec3(-2, 1, 0.5), Vec3(-0.1, 0, 0.2)), 0.4, 0.7)};
  int hits = 0, misses = 0;
  for (const ScenePrimitive& p : shapes) {
    for (int i = 0; i < 1500; ++i) {
      const Vec3 o = 4.0 * uvec().normalized();
      const Vec3 d = (1.2 * uvec() - o).normalized();
      bool stalled = false;
      const double expected = sphere_trace(p, o, d, stalled);
      if (stalled) continue;  // grazing: no verdict from the oracle
      const auto hit = raycast(p, o, d);
      if (!std::isfinite(expected)) {
        EXPECT_FALSE(hit.has_value()) << "kind " << static_cast<int>(p.kind) << " ray " << i;
        ++misses;
        continue;
      }
      ASSERT_TRUE(hit.has_value()) << "kind " << static_cast<int>(p.kind) << " ray " << i;
      ++hits;
      EXPECT_NEAR(hit->t, expected, 1e-7);
      // Normal: gradient of the SDF (central differences), where it is well defined.
      const Vec3 w = o + hit->t * d;
      constexpr double h = 1e-6;
      Vec3 g;
      for (int k = 0; k < 3; ++k) {
        Vec3 e = Vec3::Zero();
        e[k] = h;
        g[k] = (sdf(p, w + e) - sdf(p, w - e)) / (2 * h);
      }
      if (std::abs(g.norm() - 1.0) < 1e-4) {
        EXPECT_LT((hit->normal - g).norm(), 1e-3);
      }
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
}

// ---------------------------------------------------------------------------------------------
// Depth renderer

TEST(DepthRenderer, SphereAtAnalyticRangeWithinNoise) {
  const cam::CameraModel cam = pmd_looking_along_y();
  Scene statics;
  statics.static_primitives.push_back(wall_at(5.0));
  const PmdNoise noise;
  const DepthRenderer r(cam, statics, noise);
  Scene scene;
  const Vec3 centre(0, 3, 1);
  scene.dynamic_primitives.push_back(make_sphere(centre, 0.5));

  const int px = 80, py = 60;
  const Vec3 d = cam.ray_world(Vec2(px, py));
  const double expected = sphere_range(cam.focal_point(), d, centre, 0.5);
  ASSERT_NEAR(expected, 2.5, 1e-3);
  // Documented noise model: sigma = range_sigma / (rho cos(theta) (r_ref / r)^2), cos ~ 1 here.
  const double amplitude = 0.8 * std::pow(noise.reference_range_m / expected, 2);
  const double sigma = noise.range_sigma_m / amplitude;

  DepthBuffers out(160, 120);
  constexpr int kFrames = 64;
  double sum = 0, sum2 = 0;
  for (int f = 0; f < kFrames; ++f) {
    r.render(scene, frame_seed(1, 0, f), out.view());
    const std::size_t i = out.at(px, py);
    ASSERT_EQ(out.valid[i], 1);
    ASSERT_EQ(out.truth[i], kTruthFirstObject);
    EXPECT_NEAR(out.range[i], expected, 5 * sigma);
    EXPECT_NEAR(out.amp[i], amplitude, 1e-3);
    sum += out.range[i] - expected;
    sum2 += (out.range[i] - expected) * (out.range[i] - expected);
  }
  const double mean = sum / kFrames;
  const double sd = std::sqrt(sum2 / kFrames - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(kFrames));
  EXPECT_GT(sd, 0.6 * sigma);
  EXPECT_LT(sd, 1.5 * sigma);
}

TEST(DepthRenderer, TruthIds) {
  const cam::CameraModel cam = pmd_looking_along_y();
  const DepthRenderer no_background(cam, Scene{}, PmdNoise{});
  Scene scene;
  scene.dynamic_primitives.push_back(make_sphere(Vec3(0, 3, 1), 0.5, kTruthFirstObject + 2));
  scene.dynamic_primitives.push_back(
      make_capsule(Vec3(-1, 4, 0), Vec3(-1, 4, 2), 0.2));  // left of the image centre
  DepthBuffers out(160, 120);
  no_background.render(scene, 5, out.view());
  EXPECT_EQ(out.truth[out.at(80, 60)], kTruthFirstObject + 2);
  EXPECT_EQ(out.truth[out.at(0, 0)], kTruthNone);
  EXPECT_EQ(out.valid[out.at(0, 0)], 0);
  EXPECT_EQ(out.range[out.at(0, 0)], 0.0f);
  // The capsule at x = -1, y = 4 projects to u = fx * (-1 / 4) + cx.
  const double u = cam.intrinsics.fx * (-1.0 / 4.0) + cam.intrinsics.cx;
  EXPECT_EQ(out.truth[out.at(static_cast<int>(std::lround(u)), 60)], kTruthRobot);

  Scene statics;
  statics.static_primitives.push_back(wall_at(5.0));
  const DepthRenderer with_wall(cam, statics, PmdNoise{});
  with_wall.render(scene, 5, out.view());
  EXPECT_EQ(out.truth[out.at(80, 60)], kTruthFirstObject + 2);
  EXPECT_EQ(out.truth[out.at(0, 0)], kTruthBackground);
}

TEST(DepthRenderer, InvalidBeyondUnambiguousRange) {
  const cam::CameraModel cam = pmd_looking_along_y();
  PmdNoise noise;
  noise.min_amplitude = 1e-4;  // isolate the range rule
  DepthBuffers out(160, 120);
  for (const double wall : {7.0, 8.0}) {
    Scene statics;
    statics.static_primitives.push_back(wall_at(wall, 1.0f));
    const DepthRenderer r(cam, statics, noise);
    r.render(Scene{}, 11, out.view());
    int valid = 0, checked = 0;
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 160; ++x) {
        const std::size_t i = out.at(x, y);
        EXPECT_EQ(out.truth[i], kTruthBackground);  // truth is before invalidity
        const Vec3 d = cam.ray_world(Vec2(x, y)).normalized();
        const double range = wall / d.y();  // plane y = wall, camera at y = 0
        if (std::abs(range - 7.5) < 0.01) continue;
        ++checked;
        EXPECT_EQ(out.valid[i], range < 7.5 ? 1 : 0) << x << "," << y << " range " << range;
        if (out.valid[i] == 0) {
          EXPECT_EQ(out.range[i], 0.0f);
        }
        valid += out.valid[i];
      }
    }
    EXPECT_GT(checked, 15000);
    if (wall == 8.0) {
      EXPECT_EQ(valid, 0);
    }
    if (wall == 7.0) {
      EXPECT_GT(valid, 3000);
    }
  }
}

TEST(DepthRenderer, InvalidAtGrazingIncidence) {
  const cam::CameraModel cam = pmd_looking_along_y();
  PmdNoise noise;
  noise.min_amplitude = 1e-4;  // isolate the incidence rule
  // A plane through (0, 1.5, 1) whose normal is 80 degrees from the optical axis.
  const double alpha = 80.0 * kPi / 180.0;
  ScenePrimitive plane =
      make_box(rotation(alpha, Vec3::UnitX(), Vec3(0, 1.5, 1)), Vec3(3, 0.001, 3), 7);
  plane.reflectivity = 1.0f;
  const Vec3 n = -(plane.box.pose.linear() * Vec3::UnitY());  // face towards the camera
  Scene scene;
  scene.dynamic_primitives.push_back(plane);
  const DepthRenderer r(cam, Scene{}, noise);
  DepthBuffers out(160, 120);
  r.render(scene, 3, out.view());
  int below = 0, above = 0;
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      const std::size_t i = out.at(x, y);
      if (out.truth[i] != 7) continue;
      const Vec3 d = cam.ray_world(Vec2(x, y)).normalized();
      // Only rays onto the big face, away from its rim (whose side faces differ).
      const Vec3 o = cam.focal_point();
      const double t = n.dot(plane.box.pose.translation() - o) / n.dot(d);
      const Vec3 local = plane.box.pose.inverse() * (o + t * d);
      if (std::abs(local.x()) > 2.9 || std::abs(local.z()) > 2.9) continue;
      const double incidence = std::acos(std::clamp(-n.dot(d), -1.0, 1.0)) * 180.0 / kPi;
      if (std::abs(incidence - 80.0) < 0.3) continue;
      EXPECT_EQ(out.valid[i], incidence < 80.0 ? 1 : 0) << x << "," << y << " " << incidence;
      (incidence < 80.0 ? below : above)++;
    }
  }
  EXPECT_GT(below, 1000);
  EXPECT_GT(above, 1000);
}

TEST(DepthRenderer, InvalidAtLowAmplitude) {
  const cam::CameraModel cam = pmd_looking_along_y();
  DepthBuffers out(160, 120);
  for (const float rho : {0.05f, 0.9f}) {
    Scene statics;
    statics.static_primitives.push_back(wall_at(4.0, rho));
    const DepthRenderer r(cam, statics, PmdNoise{});
    r.render(Scene{}, 1, out.view());
    // Amplitude at the centre: rho (2 / 4)^2 = rho / 4; threshold 0.03.
    EXPECT_EQ(out.valid[out.at(80, 60)], rho / 4 >= 0.03 ? 1 : 0);
    EXPECT_NEAR(out.amp[out.at(80, 60)], rho / 4.0, 1e-3);
  }
}

TEST(DepthRenderer, NoiseGrowsWithRange) {
  const cam::CameraModel cam = pmd_looking_along_y();
  PmdNoise quiet;
  quiet.range_sigma_m = 0;
  DepthBuffers ideal(160, 120), noisy(160, 120);
  std::vector<double> sd;
  for (const double wall : {2.0, 4.0}) {
    Scene statics;
    statics.static_primitives.push_back(wall_at(wall, 0.9f));
    DepthRenderer(cam, statics, quiet).render(Scene{}, 1, ideal.view());
    DepthRenderer(cam, statics, PmdNoise{}).render(Scene{}, 1, noisy.view());
    double s2 = 0;
    int n = 0;
    for (int y = 40; y < 80; ++y) {
      for (int x = 60; x < 100; ++x) {
        const double e = noisy.range[noisy.at(x, y)] - ideal.range[ideal.at(x, y)];
        s2 += e * e;
        ++n;
      }
    }
    sd.push_back(std::sqrt(s2 / n));
  }
  EXPECT_NEAR(sd[1] / sd[0], 4.0, 0.6);  // sigma ~ r^2 at equal reflectivity and incidence
}

TEST(DepthRenderer, FlyingPixelsOnlyAtDepthEdges) {
  // A box whose front face (plane y = 2) faces the camera, 1 m in front of a wall (y = 3).
  const cam::CameraModel cam = pmd_looking_along_y();
  Scene statics;
  statics.static_primitives.push_back(wall_at(3.0));
  Scene scene;
  scene.dynamic_primitives.push_back(
      make_box(translation(Vec3(0, 2.2, 1)), Vec3(0.4, 0.2, 0.3), kTruthFirstObject));
  PmdNoise ideal_noise;
  ideal_noise.range_sigma_m = 0;
  ideal_noise.flying_pixel_probability = 0;
  PmdNoise flying = ideal_noise;
  flying.flying_pixel_probability = 1;
  DepthBuffers ideal(160, 120), out(160, 120);
  DepthRenderer(cam, statics, ideal_noise).render(scene, 9, ideal.view());

  // Without flying pixels every range is the exact centre-ray range (closed form).
  int box_pixels = 0;
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      const std::size_t i = ideal.at(x, y);
      const Vec3 d = cam.ray_world(Vec2(x, y)).normalized();
      const bool on_box = ideal.truth[i] == kTruthFirstObject;
      box_pixels += on_box;
      ASSERT_EQ(ideal.valid[i], 1);
      EXPECT_NEAR(ideal.range[i], (on_box ? 2.0 : 3.0) / d.y(), 1e-5) << x << "," << y;
    }
  }
  EXPECT_GT(box_pixels, 2000);

  const DepthRenderer renderer(cam, statics, flying);
  int flying_count = 0, between = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    renderer.render(scene, seed, out.view());
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 160; ++x) {
        const std::size_t i = out.at(x, y);
        ASSERT_EQ(out.truth[i], ideal.truth[i]);
        if (out.range[i] == ideal.range[i] && out.amp[i] == ideal.amp[i]) continue;
        ++flying_count;
        bool at_edge = false;  // a neighbour sees the other surface
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xn = std::clamp(x + dx, 0, 159), yn = std::clamp(y + dy, 0, 119);
            at_edge = at_edge || ideal.truth[ideal.at(xn, yn)] != ideal.truth[i];
          }
        }
        EXPECT_TRUE(at_edge) << "flying pixel away from an edge at " << x << "," << y;
        if (out.valid[i]) {
          EXPECT_GT(out.range[i], 2.0 - 1e-4);  // between foreground...
          EXPECT_LT(out.range[i], 3.1);         // ...and background
          between += out.range[i] > 2.15 && out.range[i] < 2.85;
        }
      }
    }
  }
  EXPECT_GT(flying_count, 40);
  EXPECT_GT(between, 20);
}

TEST(DepthRenderer, DeterministicPerSeed) {
  const cam::CameraModel cam = pmd_looking_along_y();
  Scene statics;
  statics.static_primitives.push_back(wall_at(4.0));
  Scene scene;
  scene.dynamic_primitives.push_back(make_sphere(Vec3(0.3, 2.5, 1.1), 0.4));
  const DepthRenderer r(cam, statics, PmdNoise{});
  DepthBuffers a(160, 120), b(160, 120), c(160, 120);
  r.render(scene, 77, a.view());
  r.render(scene, 77, b.view());
  r.render(scene, 78, c.view());
  EXPECT_EQ(std::memcmp(a.range.data(), b.range.data(), a.range.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(a.amp.data(), b.amp.data(), a.amp.size() * sizeof(float)), 0);
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.truth, b.truth);
  int valid = 0, differ = 0;
  for (std::size_t i = 0; i < a.range.size(); ++i) {
    if (!a.valid[i] || !c.valid[i]) continue;
    ++valid;
    differ += a.range[i] != c.range[i];
  }
  EXPECT_GT(valid, 15000);
  EXPECT_GT(differ, valid * 9 / 10);
}

// Brute force: every primitive at every pixel (no screen rectangles, no background cache).
std::vector<std::uint16_t> brute_force_truth(const cam::CameraModel& cam, const Scene& scene) {
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  std::vector<PreparedPrimitive> all;
  for (const auto* list : {&scene.static_primitives, &scene.dynamic_primitives})
    for (const ScenePrimitive& p : *list)
      all.push_back(prepare(p, cam.focal_point()));
  std::vector<std::uint16_t> truth(static_cast<std::size_t>(w) * h, kTruthNone);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vec3 d = cam.ray_world(Vec2(x, y)).normalized();
      double best = kInf;
      for (const PreparedPrimitive& p : all) {
        const double t = hit_distance(p, d);
        if (t < best) {
          best = t;
          truth[static_cast<std::size_t>(y) * w + x] = p.truth_id;
        }
      }
    }
  }
  return truth;
}

Scene cluttered_scene(std::uint64_t seed) {
  Scene s;
  s.static_primitives.push_back(make_box(translation(Vec3(0, 0, -0.05)), Vec3(3, 3, 0.05)));
  s.static_primitives.push_back(make_box(translation(Vec3(0, 3.05, 1.5)), Vec3(3, 0.05, 1.5)));
  Rng rng(seed);
  auto pos = [&rng]() {
    return Vec3(rng.uniform(-2.5, 2.5), rng.uniform(-1.5, 2.5), rng.uniform(0, 2.5));
  };
  for (int i = 0; i < 24; ++i) {
    const auto id = static_cast<std::uint16_t>(kTruthFirstObject + i);
    switch (i % 4) {
      case 0:
        s.dynamic_primitives.push_back(make_sphere(pos(), rng.uniform(0.05, 0.4), id));
        break;
      case 1: {
        const Vec3 a = pos();
        s.dynamic_primitives.push_back(
            make_capsule(a, a + 0.8 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 1),
                         rng.uniform(0.05, 0.2), id));
        break;
      }
      case 2:
        s.dynamic_primitives.push_back(make_box(
            rotation(rng.uniform(0, 3), Vec3(1, rng.uniform(-1, 1), 2), pos()),
            Vec3(rng.uniform(0.05, 0.4), rng.uniform(0.05, 0.4), rng.uniform(0.05, 0.4)), id));
        break;
      default:
        s.dynamic_primitives.push_back(
            make_cylinder(rotation(rng.uniform(0, 3), Vec3(rng.uniform(-1, 1), 1, 0.3), pos()),
                          rng.uniform(0.1, 0.3), rng.uniform(0.2, 0.9), id));
    }
  }
  // Straddles the camera plane (from behind the camera at y = -2 to in front of it).
  s.dynamic_primitives.push_back(make_capsule(Vec3(0.6, -3.5, 1.4), Vec3(0.6, 1.0, 1.2), 0.1, 60));
  // Wholly behind the camera.
  s.dynamic_primitives.push_back(make_sphere(Vec3(0, -3.5, 1.5), 0.5, 61));
  return s;
}

TEST(DepthRenderer, ScreenRectanglesLoseNoPixel) {
  cam::CameraModel plain = cam::pmd_vision_19k(cam::look_at(Vec3(0, -2, 1.5), Vec3(0, 1, 1)));
  cam::CameraModel distorted = plain;
  distorted.intrinsics.k1 = -0.25;
  distorted.intrinsics.k2 = 0.08;
  distorted.intrinsics.p1 = 0.002;
  distorted.intrinsics.p2 = -0.001;
  for (const cam::CameraModel& cam : {plain, distorted}) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      const Scene scene = cluttered_scene(seed);
      const DepthRenderer r(cam, scene, PmdNoise{});
      DepthBuffers out(160, 120);
      r.render(scene, seed, out.view());
      const std::vector<std::uint16_t> expected = brute_force_truth(cam, scene);
      int mismatches = 0, robot_pixels = 0;
      for (std::size_t i = 0; i < expected.size(); ++i) {
        mismatches += out.truth[i] != expected[i];
        robot_pixels += expected[i] == 60;
      }
      EXPECT_EQ(mismatches, 0) << "seed " << seed << " k1 " << cam.intrinsics.k1;
      EXPECT_GT(robot_pixels, 50);  // the straddling capsule is seen
    }
  }
}

TEST(DepthRenderer, CameraInsideAPrimitiveSeesItBlocked) {
  const cam::CameraModel cam = pmd_looking_along_y();
  Scene statics;
  statics.static_primitives.push_back(wall_at(3.0));
  Scene scene;
  scene.dynamic_primitives.push_back(make_sphere(Vec3(0.1, 0.1, 1), 0.5, 9));  // holds the lens
  const DepthRenderer r(cam, statics, PmdNoise{});
  DepthBuffers out(160, 120);
  r.render(scene, 1, out.view());
  for (std::size_t i = 0; i < out.truth.size(); ++i) {
    ASSERT_EQ(out.truth[i], 9);
    ASSERT_EQ(out.valid[i], 0);  // too near: saturated
    ASSERT_EQ(out.range[i], 0.0f);
  }
}

TEST(DepthRenderer, RejectsMismatchedFrames) {
  const DepthRenderer r(pmd_looking_along_y(), Scene{}, PmdNoise{});
  DepthBuffers ok(160, 120);
  DepthFrameView v = ok.view();
  v.width = 80;
  EXPECT_THROW(r.render(Scene{}, 1, v), std::invalid_argument);
  std::vector<float> short_range(100);
  v = ok.view();
  v.range_m = short_range;
  try {
    r.render(Scene{}, 1, v);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("range_m"), std::string::npos) << e.what();
  }
  v = ok.view();
  v.truth = std::span<std::uint16_t>(ok.truth.data(), ok.truth.size() - 1);
  EXPECT_THROW(r.render(Scene{}, 1, v), std::invalid_argument);
  Scene bad;
  bad.dynamic_primitives.push_back(make_sphere(Vec3(0, 2, 1), -1.0));
  EXPECT_THROW(r.render(bad, 1, ok.view()), std::invalid_argument);
  PmdNoise noise;
  noise.flying_pixel_probability = 2;
  EXPECT_THROW(DepthRenderer(pmd_looking_along_y(), Scene{}, noise), std::invalid_argument);
}

TEST(DepthRenderer, RenderAllocatesNothing) {
  const Scene scene = cluttered_scene(4);
  const cam::CameraModel cam = cam::pmd_vision_19k(cam::look_at(Vec3(0, -2, 1.5), Vec3(0, 1, 1)));
  const DepthRenderer r(cam, scene, PmdNoise{});
  DepthBuffers out(160, 120);
  r.render(scene, 1, out.view());
  test::AllocationScope scope;
  for (int f = 0; f < 3; ++f)
    r.render(scene, 2 + f, out.view());
  EXPECT_EQ(scope.count(), 0);
}

// ---------------------------------------------------------------------------------------------
// Colour renderer

ColourNoise noiseless() {
  ColourNoise n;
  n.read_noise_dn = 0;
  n.shot_noise_dn2_per_dn = 0;
  n.drift_amplitude = 0;
  n.flicker_sigma = 0;
  return n;
}

struct SiteMeans {
  double r = 0, g = 0, b = 0;
};

// Means of the R, G and B sites of an RGGB mosaic over a window.
SiteMeans site_means(const BayerBuffers& f, int x0, int y0, int x1, int y1) {
  double sum[3] = {0, 0, 0};
  int n[3] = {0, 0, 0};
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const int c = (y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2);
      sum[c] += f.raw[f.at(x, y)];
      ++n[c];
    }
  }
  return {sum[0] / n[0], sum[1] / n[1], sum[2] / n[2]};
}

TEST(ColourRenderer, BayerSitesFollowRggb) {
  const cam::CameraModel cam = small_colour(cam::look_at(Vec3(0, 0, 1), Vec3(0, 5, 1)));
  const ColourRenderer r(cam, Scene{}, ColourNoise{});
  BayerBuffers out(64, 48);
  const std::array<std::array<std::uint8_t, 3>, 3> colours{{{255, 0, 0}, {0, 255, 0}, {0, 0, 255}}};
  for (int c = 0; c < 3; ++c) {
    Scene scene;
    scene.dynamic_primitives.push_back(make_sphere(Vec3(0, 2, 1), 0.8));
    scene.dynamic_primitives[0].albedo = colours[c];
    r.render(scene, 3, 0.0, out.view());
    const SiteMeans m = site_means(out, 24, 16, 40, 32);
    const double lit[3] = {m.r, m.g, m.b};
    for (int k = 0; k < 3; ++k) {
      if (k == c) {
        EXPECT_GT(lit[k], 50.0) << "colour " << c << " site " << k;
      } else {
        EXPECT_LT(lit[k], 4.0) << "colour " << c << " site " << k;
      }
    }
    EXPECT_EQ(out.truth[out.at(32, 24)], kTruthFirstObject);
    EXPECT_EQ(out.truth[out.at(0, 0)], kTruthNone);
  }
}

TEST(ColourRenderer, LambertPlusAmbientShading) {
  // Looking straight down at an untextured floor: normal +z, documented lighting model.
  const cam::CameraModel cam = small_colour(cam::look_at(Vec3(0, 0, 2), Vec3(0, 0, 0)));
  Scene statics;
  ScenePrimitive floor = make_box(translation(Vec3(0, 0, -0.05)), Vec3(5, 5, 0.05));
  floor.albedo = {200, 100, 50};
  statics.static_primitives.push_back(floor);
  const ColourLighting light;
  const ColourRenderer r(cam, statics, noiseless(), light);
  BayerBuffers out(64, 48);
  r.render(Scene{}, 1, 0.0, out.view());
  const double lz = light.toward_light.normalized().z();
  for (int c = 0; c < 3; ++c) {
    const double expected = light.exposure * floor.albedo[c] * (light.ambient + light.diffuse * lz);
    const int x = (c == 2) ? 11 : (c == 1 ? 11 : 10);
    const int y = (c == 0) ? 10 : (c == 1 ? 10 : 11);
    EXPECT_NEAR(out.raw[out.at(x, y)], expected, 0.51) << "channel " << c;
  }
  EXPECT_EQ(out.truth[out.at(5, 5)], kTruthBackground);
}

TEST(ColourRenderer, TexturedBackgroundShowsChecker) {
  const cam::CameraModel cam = small_colour(cam::look_at(Vec3(0, 0, 3), Vec3(0, 0, 0)));
  BayerBuffers out(64, 48);
  for (const bool textured : {false, true}) {
    Scene statics;
    ScenePrimitive floor = make_box(translation(Vec3(0, 0, -0.05)), Vec3(5, 5, 0.05));
    floor.albedo = {200, 200, 200};
    floor.textured = textured;
    statics.static_primitives.push_back(floor);
    const ColourRenderer r(cam, statics, noiseless());
    r.render(Scene{}, 1, 0.0, out.view());
    int lo = 255, hi = 0;
    for (int y = 0; y < 48; y += 2)
      for (int x = 0; x < 64; x += 2) {  // R sites
        lo = std::min<int>(lo, out.raw[out.at(x, y)]);
        hi = std::max<int>(hi, out.raw[out.at(x, y)]);
      }
    if (textured) {
      EXPECT_LT(lo, 0.7 * hi);  // dark squares at 0.55 (+-10 % grain)
    } else {
      EXPECT_LE(hi - lo, 1);
    }
  }
}

TEST(ColourRenderer, IlluminationGainChangesBrightnessSlightly) {
  const cam::CameraModel cam = small_colour(cam::look_at(Vec3(0, 0, 2), Vec3(0, 0, 0)));
  Scene statics;
  ScenePrimitive floor = make_box(translation(Vec3(0, 0, -0.05)), Vec3(5, 5, 0.05));
  floor.albedo = {200, 200, 200};
  statics.static_primitives.push_back(floor);
  ColourNoise n = noiseless();
  n.drift_amplitude = 0.04;
  n.drift_period_s = 4.0;
  const ColourRenderer r(cam, statics, n);
  BayerBuffers a(64, 48), b(64, 48);
  r.render(Scene{}, 1, 0.0, a.view());  // sin(0) = 0: gain 1
  r.render(Scene{}, 1, 1.0, b.view());  // quarter period: gain 1.04
  double sa = 0, sb = 0;
  for (std::size_t i = 0; i < a.raw.size(); ++i) {
    sa += a.raw[i];
    sb += b.raw[i];
  }
  EXPECT_NEAR(sb / sa, 1.04, 0.006);

  const ColourRenderer defaults(cam, statics, ColourNoise{});
  double lo = 2, hi = 0;
  for (int f = 0; f < 2000; ++f) {
    const double g = defaults.illumination_gain(frame_seed(1, 0, f), f / 30.0);
    lo = std::min(lo, g);
    hi = std::max(hi, g);
  }
  EXPECT_GT(lo, 0.95);
  EXPECT_LT(hi, 1.05);
  EXPECT_GT(hi - lo, 0.03);  // it does change
}

TEST(ColourRenderer, DeterministicPerSeed) {
  const cam::CameraModel cam = small_colour(cam::look_at(Vec3(0, -2, 1.5), Vec3(0, 1, 1)));
  const Scene scene = cluttered_scene(5);
  const ColourRenderer r(cam, scene, ColourNoise{});
  BayerBuffers a(64, 48), b(64, 48), c(64, 48);
  r.render(scene, 10, 0.5, a.view());
  r.render(scene, 10, 0.5, b.view());
  r.render(scene, 11, 0.5, c.view());
  EXPECT_EQ(a.raw, b.raw);
  EXPECT_EQ(a.truth, b.truth);
  EXPECT_EQ(a.truth, c.truth);
  int differ = 0;
  for (std::size_t i = 0; i < a.raw.size(); ++i)
    differ += a.raw[i] != c.raw[i];
  EXPECT_GT(differ, static_cast<int>(a.raw.size()) / 2);
}

TEST(ColourRenderer, ScreenRectanglesLoseNoPixel) {
  const cam::CameraModel cam = small_colour(cam::look_at(Vec3(0, -2, 1.5), Vec3(0, 1, 1)), 96, 72);
  const Scene scene = cluttered_scene(6);
  const ColourRenderer r(cam, scene, ColourNoise{});
  BayerBuffers out(96, 72);
  r.render(scene, 1, 0.0, out.view());
  EXPECT_EQ(out.truth, brute_force_truth(cam, scene));
}

TEST(ColourRenderer, RejectsMismatchedFramesAndAllocatesNothing) {
  const cam::CameraModel cam =
      small_colour(cam::look_at(Vec3(0, -2, 1.5), Vec3(0, 1, 1)), 160, 120);
  const Scene scene = cluttered_scene(7);
  const ColourRenderer r(cam, scene, ColourNoise{});
  BayerBuffers out(160, 120);
  BayerFrameView v = out.view();
  v.raw = std::span<std::uint8_t>(out.raw.data(), 160 * 119);
  try {
    r.render(scene, 1, 0.0, v);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("raw"), std::string::npos) << e.what();
  }
  v = out.view();
  v.height = 119;
  EXPECT_THROW(r.render(scene, 1, 0.0, v), std::invalid_argument);

  r.render(scene, 1, 0.0, out.view());
  test::AllocationScope scope;
  r.render(scene, 2, 0.1, out.view());
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace vigil::sim
