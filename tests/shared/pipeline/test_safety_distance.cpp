// C.a safety zone and C.b minimum distance, on random scenes:
//  - the pruned minimum equals the brute-force minimum over all pairs, computed here with the
//    geometry's own GJK distance on independently grown shapes (capsule and sphere radius +
//    margin; box: distance - margin), also with more objects than one sort chunk and in any
//    object order; pruning does skip pairs;
//  - witness points: their distance is the distance, the object point lies in the object and the
//    robot point in the grown robot (closed-form membership);
//  - the empty list and robot-only lists give +inf and no object; overlap gives 0 with a common
//    point, also inside a box's rounding; the margin shifts the distance by exactly the margin;
//    the unseen flag names the kind of the closest object; bad input reports 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <vector>

#include "shared/pipeline/safety_distance.hpp"
#include "tests/shared/geometry/geometry_test_util.hpp"

namespace vigil::pipeline {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Hull = geo::FixedPolytope<24, 48>;
using wire::ObjectKind;

class Random : public geo::testutil::RandomGeometry {
 public:
  using RandomGeometry::RandomGeometry;

  robot::RobotGeometry robot(int count) {
    robot::RobotGeometry g;
    g.count = count;
    for (int k = 0; k < count; ++k) {
      robot::WorldPrimitive& w = g.primitives[static_cast<std::size_t>(k)];
      w.kind = static_cast<robot::PrimitiveKind>(k % 3);
      w.link = k;
      const geo::Vec3 c = point(0.8) + geo::Vec3(0, 0, 1);
      w.capsule = {c, c + rotation().col(0) * uniform(0.1, 0.6), uniform(0.03, 0.15)};
      w.sphere = {c, uniform(0.03, 0.2)};
      w.box.pose = pose(0.0);
      w.box.pose.translation() = c;
      w.box.half_extents = {uniform(0.02, 0.2), uniform(0.02, 0.2), uniform(0.02, 0.2)};
    }
    return g;
  }
  // A cloud of points (GJK sees their hull) of size ~size around centre.
  void object(Hull& h, const geo::Vec3& centre, double size) {
    h.clear();
    const int n = 4 + static_cast<int>(uniform(0, 16));
    const geo::Mat3 r = rotation();
    for (int i = 0; i < n; ++i)
      h.push_vertex(centre + r * geo::Vec3(uniform(-size, size), uniform(-0.5 * size, 0.5 * size),
                                           uniform(-size, size)));
  }
};

// The grown primitive, independently: closed-form membership within tol.
bool in_grown(const robot::WorldPrimitive& w, double margin, const geo::Vec3& p, double tol) {
  switch (w.kind) {
    case robot::PrimitiveKind::kCapsule:
      return geo::testutil::segment_distance(p, w.capsule.a, w.capsule.b) <=
             w.capsule.radius + margin + tol;
    case robot::PrimitiveKind::kSphere:
      return (p - w.sphere.center).norm() <= w.sphere.radius + margin + tol;
    case robot::PrimitiveKind::kBox: {
      const geo::Vec3 l = w.box.pose.inverse() * p;
      const geo::Vec3 out = (l.cwiseAbs() - w.box.half_extents).cwiseMax(0.0);
      return out.norm() <= margin + tol;
    }
  }
  return false;
}

struct Brute {
  double distance = kInf;
  int object = -1;
};

// Every pair, with shapes grown here (not the zone's).
Brute brute_force(const robot::RobotGeometry& g, double margin,
                  const std::vector<const geo::Polytope*>& objects,
                  const std::vector<ObjectKind>& kinds) {
  Brute b;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (kinds[i] == ObjectKind::kRobot || objects[i]->empty()) continue;
    for (int k = 0; k < g.count; ++k) {
      const robot::WorldPrimitive& w = g.primitives[static_cast<std::size_t>(k)];
      double d = kInf;
      switch (w.kind) {
        case robot::PrimitiveKind::kCapsule: {
          const geo::Capsule c{w.capsule.a, w.capsule.b, w.capsule.radius + margin};
          d = geo::distance(&c, objects[i]).distance;
          break;
        }
        case robot::PrimitiveKind::kSphere: {
          const geo::Sphere s{w.sphere.center, w.sphere.radius + margin};
          d = geo::distance(&s, objects[i]).distance;
          break;
        }
        case robot::PrimitiveKind::kBox:
          d = std::max(geo::distance(&w.box, objects[i]).distance - margin, 0.0);
          break;
      }
      if (d < b.distance) {
        b.distance = d;
        b.object = static_cast<int>(i);
      }
    }
  }
  return b;
}

struct Scene {
  robot::RobotGeometry robot;
  double margin = 0.0;
  std::vector<std::unique_ptr<Hull>> hulls;
  std::vector<const geo::Polytope*> objects;
  std::vector<ObjectKind> kinds;
};

Scene random_scene(Random& rng, int objects) {
  Scene s;
  s.robot = rng.robot(robot::kMaxPrimitives);
  s.margin = rng.uniform(0.0, 1.0) < 0.2 ? 0.0 : rng.uniform(0.0, 0.15);
  for (int i = 0; i < objects; ++i) {
    auto h = std::make_unique<Hull>();
    rng.object(*h, rng.point(2.5) + geo::Vec3(0, 0, 1), rng.uniform(0.05, 0.5));
    if (rng.uniform(0, 1) < 0.05) h->clear();  // an empty piece
    s.objects.push_back(h.get());
    s.hulls.push_back(std::move(h));
    const double u = rng.uniform(0, 1);
    s.kinds.push_back(u < 0.6 ? ObjectKind::kDetected
                              : (u < 0.9 ? ObjectKind::kUnseen : ObjectKind::kRobot));
  }
  return s;
}

void expect_witnesses(const Scene& s, const ZoneDistance& r) {
  ASSERT_GE(r.object, 0);
  ASSERT_GE(r.primitive, 0);
  EXPECT_NEAR((r.robot_point - r.object_point).norm(), r.distance, 1e-9);
  const geo::Sphere point{r.object_point, 0.0};
  EXPECT_LT(geo::distance(&point, s.objects[static_cast<std::size_t>(r.object)]).distance, 1e-9);
  EXPECT_TRUE(in_grown(s.robot.primitives[static_cast<std::size_t>(r.primitive)], s.margin,
                       r.robot_point, 1e-9));
  EXPECT_EQ(r.unseen, s.kinds[static_cast<std::size_t>(r.object)] == ObjectKind::kUnseen);
}

TEST(SafetyDistance, PrunedMinimumEqualsBruteForceOnRandomScenes) {
  Random rng(3);
  long evaluated = 0, pruned = 0, pairs = 0;
  int intersecting = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = trial % 50 == 0 ? 150 : 1 + static_cast<int>(rng.uniform(0, 20));
    Scene s = random_scene(rng, n);
    SafetyZone zone;
    ASSERT_TRUE(build_safety_zone(s.robot, s.margin, zone));
    const ZoneDistance r = minimum_distance(zone, s.objects, s.kinds);
    const Brute b = brute_force(s.robot, s.margin, s.objects, s.kinds);
    SCOPED_TRACE(trial);
    ASSERT_TRUE(r.valid);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.distance, b.distance);
    EXPECT_EQ(r.intersecting, b.distance == 0.0);
    if (b.distance > 0.0) {
      EXPECT_EQ(r.object, b.object);  // at 0 several may overlap
    }
    if (b.object >= 0) {
      expect_witnesses(s, r);
    } else {
      EXPECT_EQ(r.object, -1);
    }
    intersecting += b.distance == 0.0;
    evaluated += r.pairs_evaluated;
    pruned += r.pairs_pruned;
    pairs += static_cast<long>(r.objects) * zone.count;
    EXPECT_EQ(r.pairs_evaluated + r.pairs_pruned, r.objects * zone.count);

    // Any order of the objects gives the same minimum.
    std::vector<std::size_t> perm(s.objects.size());
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    std::reverse(perm.begin(), perm.end());
    std::vector<const geo::Polytope*> objects;
    std::vector<ObjectKind> kinds;
    for (const std::size_t i : perm) {
      objects.push_back(s.objects[i]);
      kinds.push_back(s.kinds[i]);
    }
    EXPECT_EQ(minimum_distance(zone, objects, kinds).distance, b.distance);
  }
  std::printf("pairs %ld: evaluated %ld (%.1f %%), pruned %ld; %d scenes intersecting\n", pairs,
              evaluated, 100.0 * static_cast<double>(evaluated) / static_cast<double>(pairs),
              pruned, intersecting);
  EXPECT_LT(evaluated, pairs / 3) << "pruning skips most pairs";
  EXPECT_GT(intersecting, 5);
  EXPECT_LT(intersecting, 250);
}

// zone_lower_bound: never above the distance to what lies in the box, on random scenes; exact
// for a sphere (its bounding sphere is itself) against a box, a closed form.
TEST(SafetyDistance, ZoneLowerBoundBoundsAndIsExactForASphere) {
  Random rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const robot::RobotGeometry g = rng.robot(1 + trial % 6);
    SafetyZone zone;
    ASSERT_TRUE(build_safety_zone(g, 0.05, zone));
    Hull h;
    rng.object(h, rng.point(1.5) + geo::Vec3(0, 0, 1), 0.3);
    const geo::Polytope* one[] = {&h};
    const ZoneDistance d = minimum_distance(zone, one);
    ASSERT_TRUE(d.valid);
    EXPECT_LE(zone_lower_bound(zone, h.bounds()), d.distance + 1e-9) << trial;
  }
  robot::RobotGeometry g;
  g.count = 1;
  g.primitives[0].kind = robot::PrimitiveKind::kSphere;
  g.primitives[0].sphere = {geo::Vec3(0, 0, 1), 0.2};
  SafetyZone zone;
  ASSERT_TRUE(build_safety_zone(g, 0.0, zone));
  const geo::Aabb box{{0.5, 0.3, 0.0}, {1.0, 1.0, 0.6}};  // nearest corner (0.5, 0.3, 0.6)
  EXPECT_NEAR(zone_lower_bound(zone, box), std::sqrt(0.25 + 0.09 + 0.16) - 0.2, 1e-12);
}

TEST(SafetyDistance, EmptyListAndRobotOnlyListsGiveNoObject) {
  Random rng(5);
  SafetyZone zone;
  ASSERT_TRUE(build_safety_zone(rng.robot(4), 0.05, zone));
  ZoneDistance r = minimum_distance(zone, {});
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.distance, kInf);
  EXPECT_EQ(r.object, -1);
  EXPECT_EQ(r.objects, 0);
  EXPECT_FALSE(r.intersecting);

  Hull h, empty;
  rng.object(h, geo::Vec3(0, 0, 1), 0.3);  // overlapping the robot, but the robot's own
  const std::vector<const geo::Polytope*> objects{&h, &empty};
  const std::vector<ObjectKind> kinds{ObjectKind::kRobot, ObjectKind::kDetected};
  r = minimum_distance(zone, objects, kinds);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.distance, kInf);
  EXPECT_EQ(r.object, -1);
  EXPECT_EQ(r.objects, 0);
}

TEST(SafetyDistance, OverlapGivesZeroWithACommonPoint) {
  robot::RobotGeometry g;
  g.count = 2;
  g.primitives[0].kind = robot::PrimitiveKind::kCapsule;
  g.primitives[0].capsule = {{0, 0, 0}, {1, 0, 0}, 0.1};
  g.primitives[1].kind = robot::PrimitiveKind::kBox;
  g.primitives[1].box.pose.translation() = geo::Vec3(0, 2, 0);
  g.primitives[1].box.half_extents = {0.2, 0.2, 0.2};
  const double margin = 0.05;
  SafetyZone zone;
  ASSERT_TRUE(build_safety_zone(g, margin, zone));

  // A tetrahedron through the capsule.
  Hull a;
  for (const geo::Vec3& v : {geo::Vec3(0.5, 0, -0.3), geo::Vec3(0.6, 0.3, 0.3),
                             geo::Vec3(0.4, -0.3, 0.3), geo::Vec3(0.5, 0, 0.6)})
    a.push_vertex(v);
  // A cube 3 cm off the box's face: inside the rounding (5 cm), not touching the box.
  Hull b;
  b.set_aabb({geo::Vec3(0.23, 1.9, -0.1), geo::Vec3(0.5, 2.1, 0.1)});
  for (const geo::Polytope* p :
       {static_cast<const geo::Polytope*>(&a), static_cast<const geo::Polytope*>(&b)}) {
    const geo::Polytope* const list[] = {p};
    const ZoneDistance r = minimum_distance(zone, list);
    EXPECT_EQ(r.distance, 0.0);
    EXPECT_TRUE(r.intersecting);
    EXPECT_EQ(r.robot_point, r.object_point);
    EXPECT_TRUE(p->contains(r.object_point, 1e-9) || p == &a);  // a has no planes
    const geo::Sphere pt{r.object_point, 0.0};
    EXPECT_LT(geo::distance(&pt, p).distance, 1e-9);
    EXPECT_TRUE(
        in_grown(g.primitives[static_cast<std::size_t>(r.primitive)], margin, r.robot_point, 1e-9));
  }
  // Without the margin the cube is 3 cm from the box.
  SafetyZone bare;
  ASSERT_TRUE(build_safety_zone(g, 0.0, bare));
  const geo::Polytope* const list[] = {&b};
  EXPECT_NEAR(minimum_distance(bare, list).distance, 0.03, 1e-9);
}

TEST(SafetyDistance, MarginShiftsTheDistanceByExactlyTheMargin) {
  Random rng(9);
  for (int trial = 0; trial < 100; ++trial) {
    const robot::RobotGeometry g = rng.robot(6);
    Hull h;
    rng.object(h, geo::Vec3(3.5, 0, 1), 0.3);  // well clear of the robot
    const geo::Polytope* const list[] = {&h};
    SafetyZone bare, grown;
    const double margin = rng.uniform(0.01, 0.3);
    ASSERT_TRUE(build_safety_zone(g, 0.0, bare));
    ASSERT_TRUE(build_safety_zone(g, margin, grown));
    const ZoneDistance d0 = minimum_distance(bare, list);
    const ZoneDistance d1 = minimum_distance(grown, list);
    ASSERT_GT(d0.distance, margin);
    EXPECT_NEAR(d1.distance, d0.distance - margin, 1e-12);
    EXPECT_EQ(d1.primitive, d0.primitive);  // the same closest primitive
    EXPECT_NEAR((d1.object_point - d0.object_point).norm(), 0.0, 1e-6);
    // The robot point moves toward the object by the margin.
    EXPECT_NEAR((d1.robot_point - d0.robot_point).norm(), margin, 1e-6);
  }
}

TEST(SafetyDistance, UnseenFlagNamesTheClosestKind) {
  robot::RobotGeometry g;
  g.count = 1;
  g.primitives[0].kind = robot::PrimitiveKind::kSphere;
  g.primitives[0].sphere = {{0, 0, 0}, 0.2};
  SafetyZone zone;
  ASSERT_TRUE(build_safety_zone(g, 0.0, zone));
  Hull near, far;
  near.set_aabb({geo::Vec3(1.0, -0.1, -0.1), geo::Vec3(1.2, 0.1, 0.1)});
  far.set_aabb({geo::Vec3(2.0, -0.1, -0.1), geo::Vec3(2.2, 0.1, 0.1)});
  const std::vector<const geo::Polytope*> objects{&far, &near};
  ZoneDistance r =
      minimum_distance(zone, objects, std::vector{ObjectKind::kDetected, ObjectKind::kUnseen});
  EXPECT_TRUE(r.unseen);
  EXPECT_EQ(r.object, 1);
  EXPECT_NEAR(r.distance, 0.8, 1e-12);
  EXPECT_EQ(r.objects, 2);
  r = minimum_distance(zone, objects, std::vector{ObjectKind::kUnseen, ObjectKind::kDetected});
  EXPECT_FALSE(r.unseen);
  EXPECT_EQ(r.object, 1);
  r = minimum_distance(zone, objects);  // no kinds: all detected
  EXPECT_FALSE(r.unseen);
}

TEST(SafetyDistance, BadInputReportsZero) {
  Random rng(21);
  const robot::RobotGeometry g = rng.robot(5);
  SafetyZone zone;
  EXPECT_FALSE(build_safety_zone(g, -0.01, zone));
  EXPECT_FALSE(zone.valid);
  EXPECT_FALSE(build_safety_zone(g, std::numeric_limits<double>::quiet_NaN(), zone));
  robot::RobotGeometry bad = g;
  bad.count = 0;
  EXPECT_FALSE(build_safety_zone(bad, 0.0, zone));
  bad.count = robot::kMaxPrimitives + 1;
  EXPECT_FALSE(build_safety_zone(bad, 0.0, zone));
  for (const int which : {0, 1, 2}) {
    bad = g;
    robot::WorldPrimitive& p = bad.primitives[static_cast<std::size_t>(which)];
    p.capsule.b.z() = std::numeric_limits<double>::infinity();
    p.sphere.radius = -0.1;
    p.box.pose.linear() *= -1.0;  // a reflection, not a rotation
    EXPECT_FALSE(build_safety_zone(bad, 0.0, zone)) << which;
  }
  Hull h;
  rng.object(h, geo::Vec3(5, 5, 5), 0.2);  // far away: a valid query would say > 3 m
  const std::vector<const geo::Polytope*> one{&h};
  // The invalid zone from the last build.
  ZoneDistance r = minimum_distance(zone, one);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.distance, 0.0);

  ASSERT_TRUE(build_safety_zone(g, 0.0, zone));
  EXPECT_GT(minimum_distance(zone, one).distance, 3.0);
  r = minimum_distance(zone, one, std::vector{ObjectKind::kDetected, ObjectKind::kUnseen});
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.distance, 0.0);
  r = minimum_distance(zone, one, std::vector{static_cast<ObjectKind>(7)});
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.distance, 0.0);
  const std::vector<const geo::Polytope*> with_null{&h, nullptr};
  r = minimum_distance(zone, with_null);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_EQ(r.object, 1);
  // A NaN vertex: GJK's conservative answer (0), never pruned away.
  Hull nan = h;
  nan.push_vertex(geo::Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  const std::vector<const geo::Polytope*> with_nan{&h, &nan};
  r = minimum_distance(zone, with_nan);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_EQ(r.object, 1);
  EXPECT_FALSE(r.converged);
}

}  // namespace
}  // namespace vigil::pipeline
