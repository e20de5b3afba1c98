// B.a robot rendering and classification, on synthetic geometry:
//  - the ray-sphere / ray-capsule / ray-box intersections against hal/sim's raycast (the
//    simulator's independent implementation) on many random rays, inside origins included;
//  - the rendered image against a brute-force cast of every pixel through every primitive with
//    hal/sim's raycast (so the screen rectangles never lose a pixel), also with lens distortion,
//    primitives behind / straddling the camera plane and the camera inside a primitive;
//  - the footprint cover: every pixel whose footprint (5x5 sub-rays) touches the robot is
//    rendered, no farther than the nearest sub-ray hit, and the growth stays within its bound;
//  - classification rules and bad input; the rendered-span classification and its counts
//    against the rule applied to every pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "hal/sim/raycast.hpp"
#include "shared/pipeline/robot_render.hpp"
#include "tests/shared/geometry/geometry_test_util.hpp"

namespace vigil::pipeline {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();

// hal/sim's ray cast as the oracle: +inf on a miss.
double oracle(const sim::ScenePrimitive& p, const geo::Vec3& o, const geo::Vec3& d) {
  const auto hit = sim::raycast(p, o, d);
  return hit ? hit->t : kInf;
}

sim::ScenePrimitive scene_of(const robot::WorldPrimitive& w) {
  sim::ScenePrimitive p;
  switch (w.kind) {
    case robot::PrimitiveKind::kCapsule:
      p.kind = sim::ShapeKind::kCapsule;
      p.capsule = w.capsule;
      break;
    case robot::PrimitiveKind::kSphere:
      p.kind = sim::ShapeKind::kSphere;
      p.sphere = w.sphere;
      break;
    case robot::PrimitiveKind::kBox:
      p.kind = sim::ShapeKind::kBox;
      p.box = w.box;
      break;
  }
  return p;
}

double ours(const robot::WorldPrimitive& w, const geo::Vec3& o, const geo::Vec3& d) {
  switch (w.kind) {
    case robot::PrimitiveKind::kCapsule:
      return ray_capsule(o, d, w.capsule);
    case robot::PrimitiveKind::kSphere:
      return ray_sphere(o, d, w.sphere);
    case robot::PrimitiveKind::kBox:
      return ray_box(o, d, w.box);
  }
  return kInf;
}

class Random : public geo::testutil::RandomGeometry {
 public:
  using RandomGeometry::RandomGeometry;

  // A primitive of the given kind within about `spread` of `centre`.
  robot::WorldPrimitive primitive(robot::PrimitiveKind kind, const geo::Vec3& centre, double spread,
                                  double size) {
    robot::WorldPrimitive w;
    w.kind = kind;
    switch (kind) {
      case robot::PrimitiveKind::kCapsule: {
        const geo::Vec3 a = centre + point(spread);
        // One in eight degenerate (a == b: a sphere).
        const geo::Vec3 b =
            uniform(0, 1) < 0.125 ? a : geo::Vec3(a + rotation().col(0) * uniform(0.05, size));
        w.capsule = {a, b, uniform(0.02, 0.3 * size)};
        break;
      }
      case robot::PrimitiveKind::kSphere:
        w.sphere = {centre + point(spread), uniform(0.01, 0.4 * size)};
        break;
      case robot::PrimitiveKind::kBox:
        w.box.pose = pose(spread);
        w.box.pose.translation() += centre;
        // One in eight flat.
        w.box.half_extents = {uniform(0.01, 0.5 * size),
                              uniform(0, 1) < 0.125 ? 0.0 : uniform(0.01, 0.5 * size),
                              uniform(0.01, 0.5 * size)};
        break;
    }
    return w;
  }
  geo::Vec3 unit() {
    geo::Vec3 v;
    do {
      v = point(1.0);
    } while (v.norm() < 1e-3 || v.norm() > 1.0);
    return v.normalized();
  }
};

TEST(RayIntersection, MatchesSimRaycastOnRandomRays) {
  Random rng(7);
  for (const robot::PrimitiveKind kind :
       {robot::PrimitiveKind::kSphere, robot::PrimitiveKind::kCapsule,
        robot::PrimitiveKind::kBox}) {
    int hits = 0, inside = 0, mismatches = 0;
    double worst = 0.0;
    constexpr int kRays = 20000;
    for (int i = 0; i < kRays; ++i) {
      const robot::WorldPrimitive w = rng.primitive(kind, geo::Vec3::Zero(), 0.3, 1.0);
      const sim::ScenePrimitive s = scene_of(w);
      const geo::Vec3 o = rng.point(i % 10 == 0 ? 0.4 : 3.0);  // some origins inside
      geo::Vec3 d;
      switch (i % 4) {
        case 0:
          d = rng.unit();
          break;
        case 1:  // along the capsule's axis / a box axis: the degenerate branches
          d = kind == robot::PrimitiveKind::kCapsule && w.capsule.a != w.capsule.b
                  ? geo::Vec3((w.capsule.b - w.capsule.a).normalized())
                  : geo::Vec3(w.box.pose.linear().col(i % 3));
          if (rng.uniform(0, 1) < 0.5) d = -d;
          break;
        default:  // toward a point near the shape: about half hit
          d = (rng.point(0.35) - o).normalized();
      }
      const double t_ref = oracle(s, o, d);
      const double t = ours(w, o, d);
      hits += std::isfinite(t_ref);
      inside += t_ref == 0.0;
      if (std::isfinite(t) != std::isfinite(t_ref)) {
        ++mismatches;
        continue;
      }
      if (std::isfinite(t)) worst = std::max(worst, std::abs(t - t_ref));
    }
    SCOPED_TRACE(static_cast<int>(kind));
    EXPECT_EQ(mismatches, 0);
    EXPECT_LT(worst, 1e-9);
    EXPECT_GT(hits, kRays / 8);  // not vacuous
    EXPECT_GT(inside, kRays / 200);
  }
}

// A camera 3 m from the origin looking at it; distortion optional. Colour: the colour preset's
// field of view at a quarter of its pixels (the brute force stays quick); half: half the pixels
// (and pitch) in each direction.
cam::CameraModel test_camera(bool distorted, bool colour = false, bool half = false) {
  const geo::Pose pose = cam::look_at(geo::Vec3(2.0, -1.5, 2.0), geo::Vec3(0, 0, 0.3));
  cam::CameraModel m = colour ? cam::colour_firewire(pose) : cam::pmd_vision_19k(pose);
  if (colour) {
    m.intrinsics.width = 160;
    m.intrinsics.height = 120;
    m.intrinsics.fx = m.intrinsics.fy = 80.0;
    m.intrinsics.cx = 79.5;
    m.intrinsics.cy = 59.5;
  }
  if (half) {
    cam::Intrinsics& k = m.intrinsics;
    k.width /= 2;
    k.height /= 2;
    k.fx /= 2;
    k.fy /= 2;
    k.cx = (k.width - 1) / 2.0;
    k.cy = (k.height - 1) / 2.0;
  }
  if (distorted) {
    m.intrinsics.k1 = -0.25;
    m.intrinsics.k2 = 0.08;
    m.intrinsics.p1 = 0.002;
    m.intrinsics.p2 = -0.001;
  }
  return m;
}

robot::RobotGeometry random_robot(Random& rng, int count) {
  robot::RobotGeometry g;
  g.count = count;
  for (int k = 0; k < count; ++k)
    g.primitives[static_cast<std::size_t>(k)] =
        rng.primitive(static_cast<robot::PrimitiveKind>(k % 3), geo::Vec3(0, 0, 0.3), 0.5, 0.6);
  return g;
}

struct Images {
  std::vector<float> range;
  std::vector<std::uint16_t> prim;
  Images(int w, int h)
      : range(static_cast<std::size_t>(w) * h), prim(static_cast<std::size_t>(w) * h) {}
};

// The simulator's primitives prepared for rays from the camera (its fast path, same code).
std::vector<sim::PreparedPrimitive> prepared(const robot::RobotGeometry& g, const geo::Vec3& o) {
  std::vector<sim::PreparedPrimitive> out;
  for (int k = 0; k < g.count; ++k)
    out.push_back(sim::prepare(scene_of(g.primitives[static_cast<std::size_t>(k)]), o));
  return out;
}

// Brute force: every pixel's centre ray through every primitive with the simulator's cast.
void brute_force(const cam::CameraModel& m, const robot::RobotGeometry& g, Images& out) {
  const int w = m.intrinsics.width, h = m.intrinsics.height;
  const std::vector<sim::PreparedPrimitive> prims = prepared(g, m.focal_point());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const geo::Vec3 d = m.ray_world(geo::Vec2(x, y)).normalized();
      double best = kInf;
      std::uint16_t id = kNoRobotPrimitive;
      for (int k = 0; k < g.count; ++k) {
        const double t = sim::hit_distance(prims[static_cast<std::size_t>(k)], d);
        if (t < best) {
          best = t;
          id = static_cast<std::uint16_t>(k);
        }
      }
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      out.range[i] = static_cast<float>(best);
      out.prim[i] = id;
    }
  }
}

void expect_same(const Images& a, const Images& b, const char* what) {
  int differ = 0, robot = 0;
  for (std::size_t i = 0; i < a.range.size(); ++i) {
    robot += std::isfinite(b.range[i]);
    const bool same =
        (a.range[i] == b.range[i]) || (std::isfinite(a.range[i]) && std::isfinite(b.range[i]) &&
                                       std::abs(a.range[i] - b.range[i]) <= 1e-5f);
    differ += !same || a.prim[i] != b.prim[i];
  }
  EXPECT_EQ(differ, 0) << what;
  EXPECT_GT(robot, 100) << what;  // not vacuous
}

TEST(RobotRender, CentreRaysMatchBruteForceWithAndWithoutDistortion) {
  Random rng(11);
  for (const bool distorted : {false, true}) {
    for (const bool colour : {false, true}) {
      const cam::CameraModel m = test_camera(distorted, colour);
      const RobotRenderer r(m, 0.0);
      const int w = m.intrinsics.width, h = m.intrinsics.height;
      for (int trial = 0; trial < 2; ++trial) {
        const robot::RobotGeometry g = random_robot(rng, robot::kMaxPrimitives);
        Images got(w, h), want(w, h);
        const RobotRenderStats st = r.render(g, 0.0f, {w, h, got.range}, {w, h, got.prim});
        EXPECT_TRUE(st.ok);
        EXPECT_EQ(st.primitives, g.count);
        EXPECT_LT(st.pixels_tested, static_cast<std::uint64_t>(g.count) * w * h / 2)
            << "the rectangles prune";
        brute_force(m, g, want);
        expect_same(got, want, distorted ? "distorted" : "pinhole");
      }
    }
  }
}

TEST(RobotRender, PrimitivesBehindAndAroundTheCamera) {
  const cam::CameraModel m = test_camera(false);
  const geo::Vec3 o = m.focal_point();
  const geo::Vec3 forward = m.camera_to_world.linear().col(2);
  const geo::Vec3 right = m.camera_to_world.linear().col(0);
  const RobotRenderer r(m, 0.0);
  const int w = m.intrinsics.width, h = m.intrinsics.height;
  robot::RobotGeometry g;
  g.count = 3;
  // Wholly behind: invisible. Straddling the camera plane beside the camera: partly visible.
  g.primitives[0].kind = robot::PrimitiveKind::kSphere;
  g.primitives[0].sphere = {o - 1.0 * forward, 0.3};
  g.primitives[1].kind = robot::PrimitiveKind::kCapsule;
  g.primitives[1].capsule = {o - 0.5 * forward + 0.4 * right, o + 1.5 * forward + 0.4 * right, 0.1};
  g.primitives[2].kind = robot::PrimitiveKind::kBox;
  g.primitives[2].box.pose.translation() = o + 0.2 * forward - 0.3 * right;
  g.primitives[2].box.half_extents = {0.1, 0.1, 0.25};
  Images got(w, h), want(w, h);
  const RobotRenderStats st = r.render(g, 0.0f, {w, h, got.range}, {w, h, got.prim});
  EXPECT_TRUE(st.ok);
  EXPECT_GE(st.full_image_primitives, 2);
  brute_force(m, g, want);
  expect_same(got, want, "around the camera");

  // The camera inside a primitive: every ray is blocked at range 0.
  g.count = 1;
  g.primitives[0].sphere = {o + 0.05 * right, 0.2};
  r.render(g, 0.0f, {w, h, got.range});
  for (const float v : got.range)
    ASSERT_EQ(v, 0.0f);
}

TEST(RobotRender, CoverRendersEveryPixelWhoseFootprintTouchesTheRobot) {
  Random rng(13);
  for (const bool distorted : {false, true}) {
    const cam::CameraModel m = test_camera(distorted, false, true);
    const int w = m.intrinsics.width, h = m.intrinsics.height;
    const RobotRenderer r(m);  // default cover: half the pixel diagonal
    const RobotRenderer centre(m, 0.0);
    EXPECT_NEAR(r.cover_rad(), r.pixel_pitch_rad() * kPixelHalfDiagonal, 1e-12);
    for (const float inflate : {0.0f, 0.04f}) {
      const robot::RobotGeometry g = random_robot(rng, 8);
      // What the inflated robot is, independently: capsule and sphere radii grown (the box's
      // rendering is the grown box, a superset of the rounded one: the same growth here).
      robot::RobotGeometry grown = g;
      for (int k = 0; k < g.count; ++k) {
        robot::WorldPrimitive& p = grown.primitives[static_cast<std::size_t>(k)];
        p.capsule.radius += inflate;
        p.sphere.radius += inflate;
        p.box.half_extents += geo::Vec3::Constant(inflate);
      }
      const std::vector<sim::PreparedPrimitive> prims = prepared(grown, m.focal_point());
      Images got(w, h), centre_only(w, h);
      ASSERT_TRUE(r.render(g, inflate, {w, h, got.range}).ok);
      ASSERT_TRUE(centre.render(g, 0.0f, {w, h, centre_only.range}).ok);
      int touched = 0, beyond_centre = 0, missed = 0, farther = 0;
      std::vector<std::uint8_t> near(static_cast<std::size_t>(w) * h, 0);  // touched, dilated
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          double nearest = kInf;
          for (int sy = 0; sy < 5; ++sy)
            for (int sx = 0; sx < 5; ++sx) {
              const geo::Vec3 d =
                  m.ray_world(geo::Vec2(x - 0.5 + 0.25 * sx, y - 0.5 + 0.25 * sy)).normalized();
              for (const sim::PreparedPrimitive& p : prims)
                nearest = std::min(nearest, sim::hit_distance(p, d));
            }
          if (!std::isfinite(nearest)) continue;
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          ++touched;
          beyond_centre += !std::isfinite(centre_only.range[i]);
          missed += !std::isfinite(got.range[i]);
          farther += got.range[i] > nearest + 1e-6;
          for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx >= 0 && xx < w && yy >= 0 && yy < h)
                near[static_cast<std::size_t>(yy) * w + xx] = 1;
            }
        }
      }
      EXPECT_EQ(missed, 0);
      EXPECT_EQ(farther, 0);
      EXPECT_GT(beyond_centre, 20) << "footprint pixels beyond the centre-ray silhouette exist";
      EXPECT_GT(touched, 500);
      // The growth is bounded: every rendered pixel lies within 2 px (Chebyshev) of a pixel
      // whose footprint touches the inflated robot (the grown box's corners reach farthest).
      int stray = 0;
      for (std::size_t i = 0; i < near.size(); ++i)
        stray += std::isfinite(got.range[i]) && near[i] == 0;
      EXPECT_EQ(stray, 0);
    }
  }
}

TEST(RobotRender, BadInputIsRejectedConservatively) {
  const cam::CameraModel m = test_camera(false);
  const int w = m.intrinsics.width, h = m.intrinsics.height;
  EXPECT_THROW(RobotRenderer(m, -0.1), std::invalid_argument);
  EXPECT_THROW(RobotRenderer(m, 9.0), std::invalid_argument);
  cam::CameraModel bad = m;
  bad.intrinsics.fx = 0.0;
  EXPECT_THROW(RobotRenderer{bad}, std::invalid_argument);
  bad = m;
  bad.camera_to_world.linear() *= 2.0;
  EXPECT_THROW(RobotRenderer{bad}, std::invalid_argument);

  const RobotRenderer r(m);
  Random rng(17);
  robot::RobotGeometry g = random_robot(rng, 6);
  Images img(w, h);
  std::vector<float> small(10);
  EXPECT_FALSE(r.render(g, 0.0f, {w - 1, h, img.range}).ok);
  EXPECT_FALSE(r.render(g, 0.0f, {2, 5, small}).ok);
  EXPECT_FALSE(r.render(g, 0.0f, {w, h, img.range}, {w, h - 1, img.prim}).ok);

  auto all_inf = [&] {
    for (const float v : img.range)
      if (v != kInfF) return false;
    return true;
  };
  for (const float inflate : {-0.01f, std::numeric_limits<float>::quiet_NaN(), kInfF}) {
    EXPECT_FALSE(r.render(g, inflate, {w, h, img.range}).ok);
    EXPECT_TRUE(all_inf());
  }
  robot::RobotGeometry too_many = g;
  too_many.count = robot::kMaxPrimitives + 1;
  EXPECT_FALSE(r.render(too_many, 0.0f, {w, h, img.range}).ok);
  EXPECT_TRUE(all_inf());

  // One bad primitive: skipped and counted, the others rendered.
  const RobotRenderStats good = r.render(g, 0.0f, {w, h, img.range});
  ASSERT_TRUE(good.ok);
  for (const int which : {0, 1, 2}) {
    robot::RobotGeometry b = g;
    robot::WorldPrimitive& p = b.primitives[static_cast<std::size_t>(which)];
    p.capsule.a.x() = std::numeric_limits<double>::quiet_NaN();
    p.sphere.radius = -1.0;
    p.box.pose.linear() *= 1.5;
    const RobotRenderStats st = r.render(b, 0.0f, {w, h, img.range});
    EXPECT_FALSE(st.ok);
    EXPECT_EQ(st.invalid_primitives, 1);
    EXPECT_EQ(st.primitives, g.count - 1);
  }
  // An empty geometry renders nothing and is fine.
  robot::RobotGeometry none;
  const RobotRenderStats st = r.render(none, 0.0f, {w, h, img.range});
  EXPECT_TRUE(st.ok);
  EXPECT_TRUE(all_inf());
}

TEST(RobotClassify, DepthRules) {
  // One row: pixel kinds as named below; robot rendered at 2 m except the last two pixels.
  const int w = 9, h = 1;
  std::vector<std::uint8_t> classes{kForeground, kForeground, kForeground, kForeground, kInvalid,
                                    kBackground, kForeground, kForeground, kInvalid};
  const std::vector<float> range{
      2.0f, 1.99f, 1.5f, 5.0f, 0.0f, 2.01f, std::numeric_limits<float>::quiet_NaN(), 1.0f, 0.0f};
  const std::vector<float> robot{2.0f, 2.0f, 2.0f, 2.0f, 2.0f, 2.0f, 2.0f, kInfF, kInfF};
  RobotClassifyParams p;  // tolerance max(0.03, 4 * 0.005 / A)
  std::vector<std::uint8_t> c = classes;
  RobotClassifyStats st = classify_robot_depth({w, h, c}, {w, h, range}, {}, {w, h, robot}, p);
  ASSERT_TRUE(st.ok);
  const std::vector<std::uint8_t> want{kRobot,      kRobot,      kForeground, kRobot,  kRobot,
                                       kBackground, kForeground, kForeground, kInvalid};
  EXPECT_EQ(c, want);
  EXPECT_EQ(st.robot, 4u);
  EXPECT_EQ(st.robot_foreground, 3u);
  EXPECT_EQ(st.robot_invalid, 1u);
  EXPECT_EQ(st.unknown, 3u);
  EXPECT_EQ(st.in_front_of_robot, 2u);  // 1.5 m, and the NaN range
  EXPECT_EQ(st.invalid, 1u);

  // With amplitude: the noise and so the tolerance grows as the amplitude falls.
  const std::vector<float> near_range(w, 1.9f);  // 10 cm in front of the robot
  std::vector<float> amplitude(w, 0.5f);         // 4 sigma = 4 cm: unknown
  c.assign(w, kForeground);
  st = classify_robot_depth({w, h, c}, {w, h, near_range}, {w, h, amplitude}, {w, h, robot}, p);
  EXPECT_EQ(st.robot, 0u);
  amplitude.assign(w, 0.1f);  // 4 sigma = 20 cm: within the noise, robot
  c.assign(w, kForeground);
  st = classify_robot_depth({w, h, c}, {w, h, near_range}, {w, h, amplitude}, {w, h, robot}, p);
  EXPECT_EQ(st.robot, 7u);
  amplitude.assign(w, 0.0f);  // no amplitude: the cap (1 m)
  c.assign(w, kForeground);
  st = classify_robot_depth({w, h, c}, {w, h, near_range}, {w, h, amplitude}, {w, h, robot}, p);
  EXPECT_EQ(st.robot, 7u);
  // Idempotent.
  const std::vector<std::uint8_t> once = c;
  st = classify_robot_depth({w, h, c}, {w, h, near_range}, {w, h, amplitude}, {w, h, robot}, p);
  EXPECT_EQ(c, once);
  EXPECT_EQ(st.robot, 7u);

  // Bad input: nothing changes.
  c = classes;
  EXPECT_FALSE(classify_robot_depth({w, h, c}, {w - 1, h, range}, {}, {w, h, robot}, p).ok);
  EXPECT_FALSE(
      classify_robot_depth({w, h, c}, {w, h, range}, {w, 2, amplitude}, {w, h, robot}, p).ok);
  RobotClassifyParams bad = p;
  bad.k_sigma = -1.0f;
  EXPECT_FALSE(classify_robot_depth({w, h, c}, {w, h, range}, {}, {w, h, robot}, bad).ok);
  bad = p;
  bad.min_tolerance_m = 2.0f;  // above the cap
  EXPECT_FALSE(classify_robot_depth({w, h, c}, {w, h, range}, {}, {w, h, robot}, bad).ok);
  EXPECT_EQ(c, classes);
}

TEST(RobotClassify, ColourRules) {
  const int w = 4, h = 1;
  std::vector<std::uint8_t> c{kForeground, kBackground, kInvalid, kForeground};
  const std::vector<float> robot{3.0f, 3.0f, 3.0f, kInfF};
  const RobotClassifyStats st = classify_robot_colour({w, h, c}, {w, h, robot});
  ASSERT_TRUE(st.ok);
  const std::vector<std::uint8_t> want{kRobot, kBackground, kRobot, kForeground};
  EXPECT_EQ(c, want);
  EXPECT_EQ(st.robot, 2u);
  EXPECT_EQ(st.unknown, 1u);
  EXPECT_FALSE(classify_robot_colour({w, h, c}, {w, 2, robot}).ok);
}

// The classification visits only each row's rendered span and counts the rest 8 pixels at a
// time: on random images (odd widths, robot blobs with +inf / NaN around them, every class, a
// stray byte value) classes, counts and the robot mask equal the rule applied to every pixel.
TEST(RobotClassify, RenderedSpansAndCountsMatchThePerPixelRule) {
  std::mt19937 rng(17);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  RobotClassifyParams p;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 1 + trial % 37, h = 1 + (trial * 7) % 23;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    std::uniform_int_distribution<int> cls(0, 3), coin(0, 9);
    std::uniform_real_distribution<float> r01(0.0f, 1.0f);
    std::vector<std::uint8_t> classes(n);
    std::vector<float> range(n), amplitude(n), robot(n, kInfF);
    std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1);
    const int cx = px(rng), cy = py(rng);
    const float radius = r01(rng) * static_cast<float>(std::max(w, h));
    for (std::size_t i = 0; i < n; ++i) {
      const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
      classes[i] = static_cast<std::uint8_t>(cls(rng));
      if (trial % 50 == 7 && coin(rng) == 0) classes[i] = 7;  // not a class: left alone
      range[i] = coin(rng) == 0 ? nan : 1.0f + 2.0f * r01(rng);
      amplitude[i] = coin(rng) == 0 ? (coin(rng) < 5 ? 0.0f : nan) : r01(rng);
      if (std::hypot(x - cx, y - cy) <= radius) robot[i] = coin(rng) == 0 ? kInfF : 2.0f;
      if (coin(rng) == 0) robot[i] = coin(rng) < 5 ? nan : 0.5f + 2.0f * r01(rng);
    }
    for (const bool amp : {false, true}) {
      for (const bool colour : {false, true}) {
        std::vector<std::uint8_t> want = classes, got = classes;
        std::uint32_t robot_fg = 0, robot_inv = 0, in_front = 0;
        for (std::size_t i = 0; i < n; ++i) {
          if (!(robot[i] < kInfF)) continue;
          if (want[i] == kForeground) {
            float tol = std::clamp(p.k_sigma * p.sigma_at_unit_amplitude_m, p.min_tolerance_m,
                                   p.max_tolerance_m);
            if (amp) {
              tol = amplitude[i] > 0.0f ? std::clamp(p.k_sigma * p.sigma_at_unit_amplitude_m /
                                                         std::min(amplitude[i], 1.0f),
                                                     p.min_tolerance_m, p.max_tolerance_m)
                                        : p.max_tolerance_m;
            }
            if (colour || range[i] >= robot[i] - tol) {
              want[i] = kRobot;
              ++robot_fg;
            } else {
              ++in_front;
            }
          } else if (want[i] == kInvalid) {
            want[i] = kRobot;
            ++robot_inv;
          }
        }
        std::vector<std::uint8_t> mask(n, 9);
        const RobotClassifyStats st =
            colour ? classify_robot_colour({w, h, got}, {w, h, robot}, {w, h, mask})
                   : classify_robot_depth(
                         {w, h, got}, {w, h, range},
                         amp ? ImageView<const float>(w, h, amplitude) : ImageView<const float>{},
                         {w, h, robot}, p, {w, h, mask});
        ASSERT_TRUE(st.ok);
        ASSERT_EQ(got, want) << "trial " << trial;
        EXPECT_EQ(st.robot_foreground, robot_fg) << "trial " << trial;
        EXPECT_EQ(st.robot_invalid, robot_inv) << "trial " << trial;
        if (!colour) {
          EXPECT_EQ(st.in_front_of_robot, in_front) << "trial " << trial;
        }
        EXPECT_EQ(st.robot,
                  static_cast<std::uint32_t>(std::count(want.begin(), want.end(), kRobot)))
            << "trial " << trial;
        EXPECT_EQ(st.unknown,
                  static_cast<std::uint32_t>(std::count(want.begin(), want.end(), kForeground)))
            << "trial " << trial;
        EXPECT_EQ(st.invalid,
                  static_cast<std::uint32_t>(std::count(want.begin(), want.end(), kInvalid)))
            << "trial " << trial;
        for (std::size_t i = 0; i < n; ++i)
          ASSERT_EQ(mask[i], robot[i] < kInfF ? 1 : 0) << "trial " << trial << " pixel " << i;
      }
    }
  }
}

}  // namespace
}  // namespace vigil::pipeline
