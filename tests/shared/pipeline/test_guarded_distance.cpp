// The distance to occupied space outside the guarded volumes (guarded_distance.hpp), in closed
// forms with a sphere for the robot and boxes for pieces and guards. The gateway's fusion tests
// check it against a brute force over random boxes, the camera pipeline's against the
// simulator's truth.
#include "shared/pipeline/guarded_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tests/support/alloc_counter.hpp"

namespace vigil::pipeline {
namespace {

using Outcome = GuardedDistance::Outcome;

const geo::Aabb kVolume{{-3, -3, 0}, {3, 3, 3}};

SafetyZone sphere(const geo::Vec3& c, double r) {
  robot::RobotGeometry g;
  g.count = 1;
  g.primitives[0].kind = robot::PrimitiveKind::kSphere;
  g.primitives[0].sphere = {c, r};
  SafetyZone z;
  EXPECT_TRUE(build_safety_zone(g, 0.0, z));
  return z;
}

struct Piece {
  explicit Piece(const geo::Aabb& b) { poly.set_aabb(b); }
  geo::FixedPolytope<8, 6> poly;
};

ZoneDistance whole(const SafetyZone& zone, const geo::Polytope& p) {
  const geo::Polytope* one[] = {&p};
  return minimum_distance(zone, one);
}

bool inside_open(const geo::Vec3& p, const geo::Aabb& g, double tol = 1e-6) {
  return (p.array() > g.min.array() + tol).all() && (p.array() < g.max.array() - tol).all();
}

TEST(GuardedDistance, AFloorSlabCountsOnlyBeyondThePedestal) {
  const SafetyZone zone = sphere({0, 0, 1.2}, 0.3);
  const Piece slab(geo::Aabb{{-1, -1, 0}, {1, 1, 0.4}});
  const geo::Aabb pedestal{{-0.5, -0.5, 0}, {0.5, 0.5, 0.6}};
  GuardedDistance g(kVolume, std::span(&pedestal, 1), 6);
  const ZoneDistance w = whole(zone, slab.poly);
  EXPECT_NEAR(w.distance, 1.2 - 0.4 - 0.3, 1e-9);
  const GuardedDistance::Result& r = g.distance(zone, slab.poly, w);
  ASSERT_EQ(r.outcome, Outcome::kClipped);
  EXPECT_NEAR(r.zd.distance, std::sqrt(0.5 * 0.5 + 0.8 * 0.8) - 0.3, 1e-9);  // to (0.5, 0, 0.4)
  EXPECT_FALSE(inside_open(r.zd.object_point, pedestal));
  ASSERT_NE(r.part, nullptr);
  EXPECT_LE(geo::volume(*r.part), 0.5 * 2 * 0.4 + 1e-9);  // one slab beyond a face
  EXPECT_FALSE(r.degraded);
  EXPECT_GT(r.clips, 0u);
}

TEST(GuardedDistance, InsideTouchingAndApart) {
  const SafetyZone zone = sphere({0, 0, 1.2}, 0.3);
  const geo::Aabb pedestal{{-0.5, -0.5, 0}, {0.5, 0.5, 0.6}};
  GuardedDistance g(kVolume, std::span(&pedestal, 1), 6);
  const Piece in(geo::Aabb{{-0.4, -0.4, 0}, {0.4, 0.4, 0.3}});
  EXPECT_EQ(g.distance(zone, in.poly, whole(zone, in.poly)).outcome, Outcome::kInside);
  // On a face only: nothing of it is removed, the whole piece counts.
  const Piece touching(geo::Aabb{{0.5, -0.2, 0.2}, {0.9, 0.2, 0.3}});
  const ZoneDistance wt = whole(zone, touching.poly);
  const GuardedDistance::Result& rt = g.distance(zone, touching.poly, wt);
  EXPECT_NE(rt.outcome, Outcome::kInside);
  EXPECT_NEAR(rt.zd.distance, wt.distance, 1e-9);
  // Apart from the guard: untouched, no clip.
  const Piece apart(geo::Aabb{{1, 1, 0}, {2, 2, 1}});
  const GuardedDistance::Result& ra = g.distance(zone, apart.poly, whole(zone, apart.poly));
  EXPECT_EQ(ra.outcome, Outcome::kWhole);
  EXPECT_EQ(ra.clips, 0u);
}

// A camera's cone reaches below the floor (beyond the monitored volume); its part in the volume
// lies in the pedestal, which stands on the floor: nothing of it counts, as in the fusion, whose
// pieces are cut to the volume.
TEST(GuardedDistance, OnlyThePartInTheMonitoredVolumeCounts) {
  const SafetyZone zone = sphere({0, 0, 1.2}, 0.3);
  const geo::Aabb pedestal{{-0.5, -0.5, 0}, {0.5, 0.5, 0.6}};
  GuardedDistance g(kVolume, std::span(&pedestal, 1), 6);
  const Piece below(geo::Aabb{{-0.4, -0.4, -0.5}, {0.4, 0.4, 0.3}});
  EXPECT_EQ(g.distance(zone, below.poly, whole(zone, below.poly)).outcome, Outcome::kInside);
  // Wholly outside the volume: not claimed inside a guard (counted as given).
  const Piece away(geo::Aabb{{-0.4, -0.4, -0.5}, {0.4, 0.4, -0.1}});
  EXPECT_NE(g.distance(zone, away.poly, whole(zone, away.poly)).outcome, Outcome::kInside);
}

// Two guards covering a slab between them: the larger single-guard distance, in either order.
TEST(GuardedDistance, SeveralGuardsGiveTheLargestBoundInAnyOrder) {
  const SafetyZone zone = sphere({0, 0, 1.2}, 0.3);
  const Piece slab(geo::Aabb{{-2, -0.2, 0}, {2, 0.2, 0.4}});
  geo::Aabb guards[] = {geo::Aabb{{-0.5, -1, 0}, {2.5, 1, 0.5}},
                        geo::Aabb{{-2.5, -1, 0}, {-0.5, 1, 0.5}}};
  const double want = std::sqrt(0.5 * 0.5 + 0.8 * 0.8) - 0.3;
  for (int order = 0; order < 2; ++order) {
    GuardedDistance g(kVolume, guards, 6);
    const GuardedDistance::Result& r = g.distance(zone, slab.poly, whole(zone, slab.poly));
    EXPECT_EQ(r.outcome, Outcome::kClipped);
    EXPECT_NEAR(r.zd.distance, want, 1e-9) << order;
    std::swap(guards[0], guards[1]);
  }
}

// The robot reaches into the guard and the piece touches the robot outside it: the distance
// stays 0, and the closest point is one outside the guard, not the whole piece's.
TEST(GuardedDistance, AtContactTheClosestPointLiesOutsideTheGuard) {
  const SafetyZone zone = sphere({0, 0, 0.5}, 0.4);
  const geo::Aabb pedestal{{-0.5, -0.5, 0}, {0.5, 0.5, 0.3}};
  const Piece floor(geo::Aabb{{-1, -1, 0}, {1, 1, 0.5}});
  GuardedDistance g(kVolume, std::span(&pedestal, 1), 6);
  const ZoneDistance w = whole(zone, floor.poly);
  ASSERT_EQ(w.distance, 0.0);
  const GuardedDistance::Result& r = g.distance(zone, floor.poly, w);
  ASSERT_EQ(r.outcome, Outcome::kClipped);
  EXPECT_EQ(r.zd.distance, 0.0);
  EXPECT_FALSE(inside_open(r.zd.object_point, pedestal));
}

TEST(GuardedDistance, NoHeapPerQueryAndBadBoxesAreRejected) {
  const SafetyZone zone = sphere({0, 0, 1.2}, 0.3);
  const geo::Aabb guards[] = {geo::Aabb{{-0.5, -0.5, 0}, {0.5, 0.5, 0.6}},
                              geo::Aabb{{1, 1, 0}, {2, 2, 2}}};
  GuardedDistance g(kVolume, guards, 6);
  const Piece slab(geo::Aabb{{-1, -1, 0}, {1.5, 1.5, 0.4}});
  const ZoneDistance w = whole(zone, slab.poly);
  {
    const vigil::test::AllocationScope scope;
    for (int i = 0; i < 10; ++i)
      g.distance(zone, slab.poly, w);
    EXPECT_EQ(scope.count(), 0);
  }
  const geo::Aabb empty{{0, 0, 0}, {0, 1, 1}};
  const geo::Aabb outside{{4, 4, 0}, {5, 5, 1}};
  const geo::Aabb nan{{0, 0, std::nan("")}, {1, 1, 1}};
  for (const geo::Aabb& bad : {empty, outside, nan})
    EXPECT_THROW(GuardedDistance(kVolume, std::span(&bad, 1), 6), std::invalid_argument);
}

}  // namespace
}  // namespace vigil::pipeline
