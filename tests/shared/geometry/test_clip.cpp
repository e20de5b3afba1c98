// Unit tests of polytope clipping (intersect_polytopes, polytope_from_planes, volume). Expected
// values are worked out by hand or by brute force below, never from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "shared/geometry/clip.hpp"
#include "tests/support/alloc_counter.hpp"  // the counter is defined in test_distance.cpp

namespace vigil::geo {
namespace {

using Poly = FixedPolytope<64, 64>;
const double kSqrt2 = std::sqrt(2.0);

// Face planes of the convex hull of `vs` (points in convex position), by brute force over
// triples: a plane through three points with every point on one side is a face plane.
std::vector<Plane> brute_force_planes(const std::vector<Vec3>& vs) {
  std::vector<Plane> out;
  for (std::size_t i = 0; i < vs.size(); ++i) {
    for (std::size_t j = i + 1; j < vs.size(); ++j) {
      for (std::size_t k = j + 1; k < vs.size(); ++k) {
        Vec3 n = (vs[j] - vs[i]).cross(vs[k] - vs[i]);
        if (n.norm() < 1e-9) continue;
        n.normalize();
        double lo = 0.0, hi = 0.0;
        for (const Vec3& v : vs) {
          lo = std::min(lo, n.dot(v - vs[i]));
          hi = std::max(hi, n.dot(v - vs[i]));
        }
        if (lo < -1e-9 && hi > 1e-9) continue;
        if (hi > 1e-9) n = -n;
        const Plane p{n, n.dot(vs[i])};
        bool seen = false;
        for (const Plane& q : out) {
          seen =
              seen || (q.normal.dot(p.normal) > 1 - 1e-12 && std::abs(q.offset - p.offset) < 1e-9);
        }
        if (!seen) out.push_back(p);
      }
    }
  }
  return out;
}

Poly make(const std::vector<Vec3>& vs, const std::vector<Plane>& ps) {
  Poly p;
  for (const Vec3& v : vs)
    EXPECT_TRUE(p.push_vertex(v));
  for (const Plane& q : ps)
    EXPECT_TRUE(p.push_plane(q));
  return p;
}

Poly make(const std::vector<Vec3>& vs) {
  return make(vs, brute_force_planes(vs));
}

Poly box(const Vec3& lo, const Vec3& hi) {
  Poly p;
  Aabb b;
  b.min = lo;
  b.max = hi;
  EXPECT_TRUE(p.set_aabb(b));
  return p;
}

// Cube of half size h centred at c, rotated by r.
Poly cube(const Vec3& c, double h, const Mat3& r = Mat3::Identity()) {
  std::vector<Vec3> vs;
  std::vector<Plane> ps;
  for (int i = 0; i < 8; ++i) {
    vs.push_back(c + r * Vec3((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h));
  }
  for (int axis = 0; axis < 3; ++axis) {
    for (double s : {-1.0, 1.0}) {
      const Vec3 n = r * (s * Vec3::Unit(axis));
      ps.push_back({n, n.dot(c) + h});
    }
  }
  return make(vs, ps);
}

Mat3 rot_z(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
}

// Every expected vertex is found once in got, and nothing else is there.
void expect_same_vertices(std::span<const Vec3> got, const std::vector<Vec3>& want,
                          double eps = 1e-12) {
  ASSERT_EQ(got.size(), want.size());
  for (const Vec3& w : want) {
    int hits = 0;
    for (const Vec3& g : got)
      hits += (g - w).norm() <= eps;
    EXPECT_EQ(hits, 1) << "vertex " << w.transpose();
  }
}

void expect_same_planes(std::span<const Plane> got, const std::vector<Plane>& want,
                        double eps = 1e-12) {
  ASSERT_EQ(got.size(), want.size());
  for (const Plane& w : want) {
    int hits = 0;
    for (const Plane& g : got) {
      hits += (g.normal - w.normal).norm() <= eps && std::abs(g.offset - w.offset) <= eps;
    }
    EXPECT_EQ(hits, 1) << "plane " << w.normal.transpose() << " " << w.offset;
  }
}

std::vector<Vec3> box_corners(const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> vs;
  for (int i = 0; i < 8; ++i) {
    vs.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                    (i & 4) ? hi.z() : lo.z());
  }
  return vs;
}

std::vector<Plane> box_planes(const Vec3& lo, const Vec3& hi) {
  std::vector<Plane> ps;
  for (int axis = 0; axis < 3; ++axis) {
    ps.push_back({Vec3::Unit(axis), hi[axis]});
    ps.push_back({-Vec3::Unit(axis), -lo[axis]});
  }
  return ps;
}

class ClipTest : public ::testing::Test {
 protected:
  ClipScratch scratch{256, 128};
  Poly out;
};

// Box in box (closed), as the guarded-volume and monitored-volume tests use it.
TEST(Aabb, ContainsABoxIncludingItsBoundary) {
  const Aabb outer{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(outer.contains(Aabb{{0.2, 0.2, 0.2}, {0.8, 0.8, 0.8}}));
  EXPECT_TRUE(outer.contains(outer));
  EXPECT_FALSE(outer.contains(Aabb{{0.2, 0.2, 0.2}, {1.2, 0.8, 0.8}}));
  EXPECT_FALSE(outer.contains(Aabb{{-0.1, 0.2, 0.2}, {0.5, 0.8, 0.8}}));
}

TEST_F(ClipTest, OverlappingCubesGiveTheBoxOfTheOverlap) {
  const Poly a = box({0, 0, 0}, {2, 2, 2});
  const Poly b = box({1, 0.5, -1}, {3, 2.5, 1});
  ASSERT_EQ(intersect_polytopes(a, b, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_NEAR(volume(out), 1.0 * 1.5 * 1.0, 1e-12);
  expect_same_vertices(out.vertices(), box_corners({1, 0.5, 0}, {2, 2, 1}));
  expect_same_planes(out.planes(), box_planes({1, 0.5, 0}, {2, 2, 1}));
}

TEST_F(ClipTest, DisjointBoxesAreEmpty) {
  out = box({0, 0, 0}, {1, 1, 1});  // must be cleared
  EXPECT_EQ(intersect_polytopes(box({0, 0, 0}, {1, 1, 1}), box({2, 0, 0}, {3, 1, 1}), scratch, out),
            ClipStatus::kEmpty);
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(out.planes().empty());
}

TEST_F(ClipTest, DisjointWithOverlappingBoundsIsEmpty) {
  // A square rotated by 45 degrees next to the corner (1, 1) of the unit cube: the bounding boxes
  // overlap (the pre-check cannot decide), the polytopes are 0.35 m apart.
  const Poly a = box({0, 0, 0}, {1, 1, 1});
  const Poly b = cube({1.6, 1.6, 0.5}, 0.5, rot_z(M_PI / 4));
  ASSERT_TRUE(a.bounds().intersects(b.bounds()));
  EXPECT_EQ(intersect_polytopes(a, b, scratch, out), ClipStatus::kEmpty);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(intersect_polytopes(b, a, scratch, out), ClipStatus::kEmpty);
}

// Touching contact has zero volume: not an object (see clip.hpp), so kEmpty.
TEST_F(ClipTest, TouchingInAFaceAnEdgeOrAVertexIsEmpty) {
  const Poly a = box({0, 0, 0}, {1, 1, 1});
  EXPECT_EQ(intersect_polytopes(a, box({1, 0, 0}, {2, 1, 1}), scratch, out), ClipStatus::kEmpty);
  EXPECT_EQ(intersect_polytopes(a, box({1, 1, 0}, {2, 2, 1}), scratch, out), ClipStatus::kEmpty);
  EXPECT_EQ(intersect_polytopes(a, box({1, 1, 1}, {2, 2, 2}), scratch, out), ClipStatus::kEmpty);
  EXPECT_TRUE(out.empty());
}

TEST_F(ClipTest, TouchingInATiltedFaceIsEmpty) {
  // Two tetrahedra sharing the face x + y + z = 1; their bounding boxes coincide.
  const Poly a = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  const Poly b = make({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {2.0 / 3, 2.0 / 3, 2.0 / 3}});
  EXPECT_EQ(intersect_polytopes(a, b, scratch, out), ClipStatus::kEmpty);
  EXPECT_EQ(intersect_polytopes(b, a, scratch, out), ClipStatus::kEmpty);
  // Pushed 1 mm into each other they do intersect.
  Poly c = b;
  for (Vec3& v : c.mutable_vertices())
    v -= Vec3::Constant(1e-3 / std::sqrt(3.0));
  const Poly d = make({c.vertices().begin(), c.vertices().end()});
  EXPECT_EQ(intersect_polytopes(a, d, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_GT(volume(out), 0.0);
}

TEST_F(ClipTest, ContainedPolytopeIsTheResult) {
  const Poly outer = box({0, 0, 0}, {4, 4, 4});
  const Poly inner = cube({2, 2, 2}, 0.5, rot_z(0.3));
  for (int order = 0; order < 2; ++order) {
    ASSERT_EQ(order == 0 ? intersect_polytopes(outer, inner, scratch, out)
                         : intersect_polytopes(inner, outer, scratch, out),
              ClipStatus::kNonEmpty);
    EXPECT_NEAR(volume(out), 1.0, 1e-12);
    expect_same_vertices(out.vertices(), {inner.vertices().begin(), inner.vertices().end()}, 1e-12);
    expect_same_planes(out.planes(), {inner.planes().begin(), inner.planes().end()}, 1e-12);
  }
}

TEST_F(ClipTest, IdenticalPolytopesGiveThemselves) {
  const Poly a = cube({0.3, -0.2, 5.0}, 1.0,
                      Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix());
  ASSERT_EQ(intersect_polytopes(a, a, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_NEAR(volume(out), 8.0, 1e-11);
  expect_same_vertices(out.vertices(), {a.vertices().begin(), a.vertices().end()}, 1e-12);
  expect_same_planes(out.planes(), {a.planes().begin(), a.planes().end()}, 1e-12);
}

TEST_F(ClipTest, RotatedCubeGivesOctagonPrism) {
  const Poly a = cube({0, 0, 0}, 1.0);
  const Poly b = cube({0, 0, 0}, 1.0, rot_z(M_PI / 4));
  ASSERT_EQ(intersect_polytopes(a, b, scratch, out), ClipStatus::kNonEmpty);
  // Regular octagon of inradius 1 (area 8 (sqrt 2 - 1)), height 2.
  EXPECT_NEAR(volume(out), 16.0 * (kSqrt2 - 1.0), 1e-12);
  std::vector<Vec3> want;
  const double s = kSqrt2 - 1.0;
  for (double z : {-1.0, 1.0}) {
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        want.emplace_back(sx, sy * s, z);
        want.emplace_back(sx * s, sy, z);
      }
    }
  }
  expect_same_vertices(out.vertices(), want, 1e-12);
  std::vector<Plane> planes;
  for (const Plane& p : a.planes())
    planes.push_back(p);
  for (int k = 0; k < 4; ++k) {  // the side planes of b; its top and bottom are a's
    const Vec3 n = rot_z(M_PI / 4 + k * M_PI / 2) * Vec3::UnitX();
    planes.push_back({n, 1.0});
  }
  expect_same_planes(out.planes(), planes, 1e-12);
}

TEST_F(ClipTest, OutMayAliasAnOperand) {
  Poly a = box({0, 0, 0}, {2, 2, 2});
  const Poly b = box({1, 1, 1}, {3, 3, 3});
  ASSERT_EQ(intersect_polytopes(a, b, scratch, a), ClipStatus::kNonEmpty);
  expect_same_vertices(a.vertices(), box_corners({1, 1, 1}, {2, 2, 2}));
}

TEST_F(ClipTest, FromPlanesCube) {
  const std::vector<Plane> planes = box_planes({-1, -2, -3}, {1, 2, 3});
  Aabb bound;
  bound.min = Vec3::Constant(-10);
  bound.max = Vec3::Constant(10);
  ASSERT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_NEAR(volume(out), 2.0 * 4.0 * 6.0, 1e-12);
  expect_same_vertices(out.vertices(), box_corners({-1, -2, -3}, {1, 2, 3}));
  expect_same_planes(out.planes(), planes);
}

TEST_F(ClipTest, FromPlanesTetrahedronWithUnnormalisedNormals) {
  const std::vector<Plane> planes = {
      {Vec3(-2, 0, 0), 0}, {Vec3(0, -0.5, 0), 0}, {Vec3(0, 0, -1), 0}, {Vec3(3, 3, 3), 3}};
  Aabb bound;
  bound.min = Vec3::Constant(-5);
  bound.max = Vec3::Constant(5);
  ASSERT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_NEAR(volume(out), 1.0 / 6.0, 1e-12);
  expect_same_vertices(out.vertices(), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, 1e-12);
  expect_same_planes(out.planes(),
                     {{-Vec3::UnitX(), 0},
                      {-Vec3::UnitY(), 0},
                      {-Vec3::UnitZ(), 0},
                      {Vec3(1, 1, 1).normalized(), 1 / std::sqrt(3.0)}},
                     1e-12);
}

TEST_F(ClipTest, FromPlanesEmptySet) {
  const std::vector<Plane> planes = {{Vec3::UnitX(), 0.0}, {-Vec3::UnitX(), -1.0}};  // x<=0, x>=1
  Aabb bound;
  bound.min = Vec3::Constant(-5);
  bound.max = Vec3::Constant(5);
  EXPECT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kEmpty);
  EXPECT_TRUE(out.empty());
  // A slab thinner than tol is empty too; one of 1 um is not.
  const std::vector<Plane> slab = {{Vec3::UnitX(), 1e-10}, {-Vec3::UnitX(), 0.0}};
  EXPECT_EQ(polytope_from_planes(slab, bound, scratch, out), ClipStatus::kEmpty);
  const std::vector<Plane> thick = {{Vec3::UnitX(), 1e-6}, {-Vec3::UnitX(), 0.0}};
  ASSERT_EQ(polytope_from_planes(thick, bound, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_NEAR(volume(out), 1e-6 * 100, 1e-12);
  EXPECT_EQ(polytope_from_planes({}, Aabb{}, scratch, out), ClipStatus::kEmpty);
}

TEST_F(ClipTest, FromPlanesUnboundedSetIsCutByTheBound) {
  // x + y + z <= 1 inside [-1, 1]^3: the plane passes through three corners and cuts off the
  // corner tetrahedron of volume 4/3 (the cap is made of existing vertices only).
  const std::vector<Plane> planes = {{Vec3(1, 1, 1).normalized(), 1 / std::sqrt(3.0)}};
  Aabb bound;
  bound.min = Vec3::Constant(-1);
  bound.max = Vec3::Constant(1);
  ASSERT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_NEAR(volume(out), 8.0 - 4.0 / 3.0, 1e-12);
  std::vector<Vec3> want = box_corners({-1, -1, -1}, {1, 1, 1});
  want.pop_back();  // (1, 1, 1)
  expect_same_vertices(out.vertices(), want);
  std::vector<Plane> want_planes = box_planes({-1, -1, -1}, {1, 1, 1});
  want_planes.push_back(planes[0]);
  expect_same_planes(out.planes(), want_planes);
}

TEST_F(ClipTest, CapSmallerThanTolIsWeldedAway) {
  // A pyramid with a sharp apex (edges 20 degrees apart) whose tip is cut 1.5 nm below the apex:
  // the cut points lie < tol apart, so they weld into one vertex and the cutting plane, which no
  // longer bounds a face, is not in the result.
  const double h = std::tan(10.0 * M_PI / 180.0);
  const std::vector<Vec3> pyramid = {{0, 0, 1}, {h, h, 0}, {-h, h, 0}, {-h, -h, 0}, {h, -h, 0}};
  std::vector<Plane> planes = brute_force_planes(pyramid);
  ASSERT_EQ(planes.size(), 5u);
  const std::vector<Plane> want_planes = planes;
  planes.push_back({Vec3::UnitZ(), 1.0 - 1.5e-9});
  Aabb bound;
  bound.min = Vec3::Constant(-2);
  bound.max = Vec3::Constant(2);
  ASSERT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kNonEmpty);
  expect_same_vertices(out.vertices(), pyramid, 3e-9);
  expect_same_planes(out.planes(), want_planes, 1e-12);
  EXPECT_NEAR(volume(out), 4.0 * h * h / 3.0, 1e-9);
  // Cut 1 um below the apex, the cap is a real face: 8 vertices, 6 planes.
  planes.back().offset = 1.0 - 1e-6;
  ASSERT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kNonEmpty);
  EXPECT_EQ(out.vertices().size(), 8u);
  EXPECT_EQ(out.planes().size(), 6u);
}

TEST_F(ClipTest, InvalidInputIsReportedAndClearsOut) {
  const Poly a = box({0, 0, 0}, {1, 1, 1});
  Poly bad = box({0, 0, 0}, {1, 1, 1});
  bad.mutable_vertices()[3].x() = std::numeric_limits<double>::quiet_NaN();
  out = a;
  EXPECT_EQ(intersect_polytopes(a, bad, scratch, out), ClipStatus::kInvalidInput);
  EXPECT_TRUE(out.empty());
  Poly bad_plane = make(box_corners({0, 0, 0}, {1, 1, 1}), {{Vec3::Zero(), 1.0}});
  EXPECT_EQ(intersect_polytopes(bad_plane, a, scratch, out), ClipStatus::kInvalidInput);
  EXPECT_EQ(intersect_polytopes(a, a, scratch, out, -1.0), ClipStatus::kInvalidInput);
  EXPECT_EQ(intersect_polytopes(a, a, scratch, out, std::nan("")), ClipStatus::kInvalidInput);

  Aabb bound;
  bound.min = Vec3::Constant(-1);
  bound.max = Vec3::Constant(std::numeric_limits<double>::infinity());
  EXPECT_EQ(polytope_from_planes({}, bound, scratch, out), ClipStatus::kInvalidInput);
  bound.max = Vec3::Constant(1);
  const std::vector<Plane> inf_plane = {{Vec3::UnitX(), std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(polytope_from_planes(inf_plane, bound, scratch, out), ClipStatus::kInvalidInput);
  EXPECT_TRUE(out.empty());
}

TEST_F(ClipTest, FlatOperandsAreEmptyNotACrash) {
  // Hull of coplanar points: a square in z = 0 with planes {z <= 0, -z <= 0} and its sides.
  const std::vector<Vec3> sq = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<Plane> ps = {{Vec3::UnitZ(), 0}, {-Vec3::UnitZ(), 0}};
  for (int axis = 0; axis < 2; ++axis) {
    ps.push_back({Vec3::Unit(axis), 1});
    ps.push_back({-Vec3::Unit(axis), 0});
  }
  const Poly flat = make(sq, ps);
  const Poly a = box({-1, -1, -1}, {2, 2, 2});
  EXPECT_EQ(intersect_polytopes(flat, a, scratch, out), ClipStatus::kEmpty);
  EXPECT_EQ(intersect_polytopes(a, flat, scratch, out), ClipStatus::kEmpty);
  EXPECT_EQ(intersect_polytopes(flat, flat, scratch, out), ClipStatus::kEmpty);
  // Flat, tilted (its bounding box is not flat): only the planes {n, -n} make it flat.
  const Mat3 r = Eigen::AngleAxisd(0.5, Vec3(1, 1, 0).normalized()).toRotationMatrix();
  std::vector<Vec3> tsq;
  for (const Vec3& v : sq)
    tsq.push_back(r * v);
  std::vector<Plane> tps;
  for (const Plane& p : ps)
    tps.push_back({r * p.normal, p.offset});
  const Poly tilted = make(tsq, tps);
  EXPECT_EQ(intersect_polytopes(tilted, a, scratch, out), ClipStatus::kEmpty);
  EXPECT_EQ(intersect_polytopes(a, tilted, scratch, out), ClipStatus::kEmpty);
  EXPECT_DOUBLE_EQ(volume(tilted), 0.0);
  // A single point, and an empty polytope.
  const Poly point = make({{0.5, 0.5, 0.5}}, {});
  EXPECT_EQ(intersect_polytopes(point, a, scratch, out), ClipStatus::kEmpty);
  EXPECT_EQ(intersect_polytopes(Poly{}, a, scratch, out), ClipStatus::kEmpty);
}

TEST(ClipVolume, KnownSolids) {
  EXPECT_NEAR(volume(box({0, 0, 0}, {1, 1, 1})), 1.0, 1e-15);
  EXPECT_NEAR(volume(box({1000, -2000, 3000}, {1001, -1998, 3003})), 6.0, 1e-9);
  EXPECT_NEAR(volume(make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}})), 1.0 / 6.0, 1e-15);
  const Poly octahedron =
      make({{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}});
  ASSERT_EQ(octahedron.planes().size(), 8u);
  EXPECT_NEAR(volume(octahedron), 4.0 / 3.0, 1e-15);
  EXPECT_EQ(volume(Poly{}), 0.0);
}

TEST(ClipVolume, DuplicatePlanesAndNonExtremePointsDoNoHarm) {
  std::vector<Vec3> vs = box_corners({0, 0, 0}, {1, 1, 1});
  std::vector<Plane> ps = box_planes({0, 0, 0}, {1, 1, 1});
  ps.push_back(ps[0]);                                     // the same plane twice
  ps.push_back({2.0 * ps[1].normal, 2.0 * ps[1].offset});  // again, not normalised
  ps.push_back({Vec3(1, 1, 0).normalized(), kSqrt2});      // touches an edge only
  vs.emplace_back(0.5, 0.5, 1.0);                          // centre of the top face
  vs.emplace_back(0.5, 0.0, 0.0);                          // middle of an edge
  vs.push_back(vs[0]);                                     // duplicate vertex
  EXPECT_NEAR(volume(make(vs, ps)), 1.0, 1e-15);
}

TEST(ClipVolume, LargeFacesUseTheUnbufferedPath) {
  // Prism over a regular 300-gon (more corners per face than volume() buffers).
  const int n = 300;
  const double r = 2.0, h = 0.5;
  std::vector<Vec3> vs;
  std::vector<Plane> ps = {{Vec3::UnitZ(), h}, {-Vec3::UnitZ(), 0.0}};
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    vs.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
    vs.emplace_back(r * std::cos(a), r * std::sin(a), h);
    const double m = a + M_PI / n;
    ps.push_back({Vec3(std::cos(m), std::sin(m), 0.0), r * std::cos(M_PI / n)});
  }
  FixedPolytope<600, 302> prism;
  for (const Vec3& v : vs)
    prism.push_vertex(v);
  for (const Plane& p : ps)
    prism.push_plane(p);
  EXPECT_NEAR(volume(prism), 0.5 * n * r * r * std::sin(2 * M_PI / n) * h, 1e-12);
}

TEST(ClipVolume, NonFiniteIsInfinite) {
  Poly p = box({0, 0, 0}, {1, 1, 1});
  p.mutable_vertices()[0].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(volume(p), std::numeric_limits<double>::infinity());
}

TEST_F(ClipTest, OutTooSmallGivesABoxSuperset) {
  const Poly a = cube({0, 0, 0}, 1.0);
  const Poly b = cube({0, 0, 0}, 1.0, rot_z(M_PI / 4));
  FixedPolytope<8, 6> small;
  ASSERT_EQ(intersect_polytopes(a, b, scratch, small), ClipStatus::kOverflow);
  ASSERT_EQ(small.vertices().size(), 8u);
  ASSERT_EQ(small.planes().size(), 6u);
  // The octagon prism's corners (the true result) all lie in the box; the box is tight.
  for (double z : {-1.0, 1.0}) {
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        EXPECT_TRUE(small.contains({sx, sy * (kSqrt2 - 1), z}, 1e-12));
        EXPECT_TRUE(small.contains({sx * (kSqrt2 - 1), sy, z}, 1e-12));
      }
    }
  }
  EXPECT_NEAR(volume(small), 8.0, 1e-12);
  // Not even a box fits: cleared, and the status says so.
  FixedPolytope<4, 4> tiny;
  EXPECT_EQ(intersect_polytopes(a, b, scratch, tiny), ClipStatus::kOverflow);
  EXPECT_TRUE(tiny.empty());
}

TEST_F(ClipTest, ScratchTooSmallGivesABoxSuperset) {
  const Poly a = cube({0, 0, 0}, 1.0);
  const Poly b = cube({0.2, 0, 0}, 1.0, rot_z(M_PI / 4));
  ClipScratch small(10, 8);  // the octagon prism needs 16 vertices, 10 faces
  ASSERT_EQ(intersect_polytopes(a, b, small, out), ClipStatus::kOverflow);
  ASSERT_EQ(out.vertices().size(), 8u);
  // Superset of the true intersection: every grid point inside both operands is inside out.
  int inside = 0;
  for (double x = -1.0; x <= 1.0; x += 0.05) {
    for (double y = -1.0; y <= 1.0; y += 0.05) {
      for (double z : {-1.0, 0.0, 1.0}) {
        const Vec3 p(x, y, z);
        if (!a.contains(p) || !b.contains(p)) continue;
        ++inside;
        EXPECT_TRUE(out.contains(p, 1e-12)) << p.transpose();
      }
    }
  }
  EXPECT_GT(inside, 1000);
  // A scratch too small for the starting box.
  ClipScratch none(4, 4);
  EXPECT_EQ(intersect_polytopes(a, b, none, out), ClipStatus::kOverflow);
  EXPECT_NEAR(volume(out), 8.0, 1e-12);  // bounds(a) ∩ bounds(b) = [-1, 1]^3
}

TEST_F(ClipTest, RandomGridBoxesMatchTheExactBoxIntersection) {
  // Integer boxes: many coincident planes, touching faces, edges and corners.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coord(0, 4);
  int nonempty = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Vec3 lo[2], hi[2];
    for (int k = 0; k < 2; ++k) {
      for (int axis = 0; axis < 3; ++axis) {
        int p = coord(rng), q = coord(rng);
        if (p == q) ++q;
        lo[k][axis] = std::min(p, q);
        hi[k][axis] = std::max(p, q);
      }
    }
    const Vec3 ilo = lo[0].cwiseMax(lo[1]);
    const Vec3 ihi = hi[0].cwiseMin(hi[1]);
    const ClipStatus st = intersect_polytopes(box(lo[0], hi[0]), box(lo[1], hi[1]), scratch, out);
    if (((ihi - ilo).array() <= 0).any()) {
      EXPECT_EQ(st, ClipStatus::kEmpty) << trial;
      continue;
    }
    ++nonempty;
    ASSERT_EQ(st, ClipStatus::kNonEmpty) << trial;
    EXPECT_NEAR(volume(out), (ihi - ilo).prod(), 1e-12);
    expect_same_vertices(out.vertices(), box_corners(ilo, ihi));
    expect_same_planes(out.planes(), box_planes(ilo, ihi));
  }
  EXPECT_GT(nonempty, 300);
}

TEST_F(ClipTest, RandomRotatedCubesAreConsistent) {
  // Properties that hold for any pair: the result lies in both operands, is no larger than
  // either, does not depend on the order, and a ∩ a = a. Clipping a rotated cube out of its
  // bounding box recomputes its corners: they agree with the given ones to ~1e-12 m.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_cube = [&] {
    const Mat3 r = Eigen::AngleAxisd(M_PI * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized())
                       .toRotationMatrix();
    return cube(Vec3(u(rng), u(rng), u(rng)), 0.3 + 0.5 * (u(rng) + 1), r);
  };
  Poly ab, ba;
  int nonempty = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Poly a = random_cube();
    const Poly b = random_cube();
    const ClipStatus s1 = intersect_polytopes(a, b, scratch, ab);
    const ClipStatus s2 = intersect_polytopes(b, a, scratch, ba);
    ASSERT_EQ(s1, s2) << trial;
    ASSERT_TRUE(s1 == ClipStatus::kNonEmpty || s1 == ClipStatus::kEmpty) << trial;
    if (s1 == ClipStatus::kEmpty) continue;
    ++nonempty;
    const double v = volume(ab);
    EXPECT_NEAR(volume(ba), v, 1e-10 * v) << trial;
    EXPECT_LE(v, volume(a) + 1e-12);
    EXPECT_LE(v, volume(b) + 1e-12);
    for (const Vec3& p : ab.vertices()) {
      EXPECT_TRUE(a.contains(p, 1e-9) && b.contains(p, 1e-9)) << trial;
    }
    ASSERT_EQ(intersect_polytopes(a, a, scratch, ab), ClipStatus::kNonEmpty);
    EXPECT_NEAR(volume(ab), volume(a), 1e-10 * volume(a));
    expect_same_vertices(ab.vertices(), {a.vertices().begin(), a.vertices().end()}, 1e-9);
    EXPECT_EQ(ab.planes().size(), 6u);
  }
  EXPECT_GT(nonempty, 250);
}

TEST_F(ClipTest, NearlyConcurrentPlanesStayConservative) {
  // Up to 44 planes that all pass within 1..10 nm (a few tol) of a point c, c on their inner
  // side: the worst case for the topology (cap polygons of a few tol). Whatever the status, the
  // answer must be conservative: c stays in a non-empty result, a kNonEmpty result satisfies
  // every plane, and a plane left out (kNumericalFailure) only makes the result larger.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int failures = 0, nonempty = 0;
  const int trials = 3000;
  for (int trial = 0; trial < trials; ++trial) {
    const Vec3 c(gauss(rng), gauss(rng), gauss(rng));
    const double spread = trial % 2 == 0 ? 3e-9 : 1e-8;
    std::vector<Plane> planes;
    const int n = 4 + static_cast<int>(unit(rng) * 40);
    for (int i = 0; i < n; ++i) {
      const Vec3 normal = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      planes.push_back({normal, normal.dot(c) + spread * unit(rng)});
    }
    Aabb bound;
    bound.min = c - Vec3::Constant(1.0);
    bound.max = c + Vec3::Constant(1.0);
    const ClipStatus st = polytope_from_planes(planes, bound, scratch, out);
    ASSERT_TRUE(st == ClipStatus::kNonEmpty || st == ClipStatus::kEmpty ||
                st == ClipStatus::kNumericalFailure)
        << trial;
    if (st == ClipStatus::kEmpty) continue;
    EXPECT_TRUE(out.contains(c, 1e-9)) << trial;
    if (st == ClipStatus::kNonEmpty) {
      ++nonempty;
      double outside = -1.0;
      for (const Vec3& v : out.vertices()) {
        for (const Plane& p : planes)
          outside = std::max(outside, p.signed_distance(v));
      }
      EXPECT_LE(outside, 2e-9) << trial;
      continue;
    }
    ++failures;
    std::vector<Plane> allowed = planes;
    for (const Plane& p : box_planes(bound.min, bound.max))
      allowed.push_back(p);
    for (const Plane& p : out.planes()) {
      bool given = false;
      for (const Plane& q : allowed)
        given = given ||
                ((p.normal - q.normal).norm() < 1e-14 && std::abs(p.offset - q.offset) < 1e-14);
      EXPECT_TRUE(given) << trial << ": a plane that was not given";
    }
    for (const Vec3& v : out.vertices())
      EXPECT_TRUE(out.contains(v, 1e-9)) << trial;
  }
  EXPECT_GT(nonempty, trials / 4);
  EXPECT_LT(failures, trials / 20);
  std::printf("%d of %d non-empty, %d with a plane left out\n", nonempty + failures, trials,
              failures);
}

TEST_F(ClipTest, ClippingAllocatesNothing) {
  {  // The counter must be live in this executable, or a zero below proves nothing.
    test::AllocationScope probe;
    static void* volatile sink = nullptr;
    sink = ::operator new(16);
    ::operator delete(sink);
    ASSERT_GE(probe.count(), 1) << "allocation counter not installed in this test executable";
  }
  const Poly a = cube({0, 0, 0}, 1.0);
  const Poly b = cube({0.3, 0.1, 0.2}, 1.0, rot_z(0.4));
  const std::vector<Plane> planes = box_planes({-1, -1, -1}, {1, 1, 1});
  Aabb bound;
  bound.min = Vec3::Constant(-3);
  bound.max = Vec3::Constant(3);
  FixedPolytope<8, 6> small;
  test::AllocationScope scope;
  double sum = 0.0;
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(intersect_polytopes(a, b, scratch, out), ClipStatus::kNonEmpty);
    sum += volume(out);
    EXPECT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kNonEmpty);
    EXPECT_EQ(intersect_polytopes(a, b, scratch, small), ClipStatus::kOverflow);
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace vigil::geo
