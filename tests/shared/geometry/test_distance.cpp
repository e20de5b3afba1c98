// Unit tests of the GJK distance: analytic cases, witness-point optimality on random pairs (checked
// with the test's own closed-form membership and extent formulas, not with the code under test),
// degenerate and bad input, the iteration cap's lower bound, and zero heap allocations.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in geometry_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "shared/geometry/distance.hpp"
#include "tests/shared/geometry/geometry_test_util.hpp"

namespace vigil::geo {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = std::numbers::pi;

using Cube = FixedPolytope<64, 64>;

// ---- Independent closed-form geometry of each shape (membership and extent along a direction).

using testutil::contains;

// max over the shape of n.x, n a unit vector.
double extent(const Sphere& s, const Vec3& n) {
  return n.dot(s.center) + s.radius;
}
double extent(const Capsule& c, const Vec3& n) {
  return std::max(n.dot(c.a), n.dot(c.b)) + c.radius;
}
double extent(const Box& b, const Vec3& n) {
  const Vec3 l = b.pose.linear().transpose() * n;
  return n.dot(b.pose.translation()) + l.cwiseAbs().dot(b.half_extents);
}
double extent(const Cylinder& c, const Vec3& n) {
  const Vec3 l = c.pose.linear().transpose() * n;
  return n.dot(c.pose.translation()) + c.half_height * std::abs(l.z()) +
         c.radius * std::hypot(l.x(), l.y());
}
double extent(const Polytope& p, const Vec3& n) {
  double m = -kInf;
  for (const Vec3& v : p.vertices())
    m = std::max(m, n.dot(v));
  return m;
}

// A shape of any kind, owning its data.
struct AnyShape {
  int kind = 0;  // index in ShapeRef
  Sphere sphere;
  Capsule capsule;
  Box box;
  Cylinder cylinder;
  Cube poly;

  ShapeRef ref() const { return testutil::shape_ref(kind, sphere, capsule, box, cylinder, poly); }
  bool contains(const Vec3& p, double tol) const {
    return std::visit([&](auto* s) { return geo::contains(*s, p, tol); }, ref());
  }
  double extent(const Vec3& n) const {
    return std::visit([&](auto* s) { return geo::extent(*s, n); }, ref());
  }
  void translate(const Vec3& t) {
    sphere.center += t;
    capsule.a += t;
    capsule.b += t;
    box.pose.pretranslate(t);
    cylinder.pose.pretranslate(t);
    for (Vec3& v : poly.mutable_vertices())
      v += t;
    Cube moved;
    for (const Vec3& v : poly.vertices())
      moved.push_vertex(v);
    for (Plane pl : poly.planes()) {
      pl.offset += pl.normal.dot(t);
      moved.push_plane(pl);
    }
    poly = moved;
  }
};

// Box [c - h, c + h] as a polytope with its 8 vertices and 6 planes, made by hand.
void make_box_polytope(const Pose& pose, const Vec3& h, Polytope& p) {
  p.clear();
  for (int i = 0; i < 8; ++i) {
    p.push_vertex(
        pose * Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
  }
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 n = pose.linear().col(axis);
    const double c = n.dot(pose.translation());
    p.push_plane({n, c + h[axis]});
    p.push_plane({-n, -c + h[axis]});
  }
}

// Tetrahedron with its 4 face planes; false if too flat.
bool make_tetrahedron(const std::array<Vec3, 4>& v, Polytope& p) {
  p.clear();
  const Vec3 centroid = (v[0] + v[1] + v[2] + v[3]) / 4.0;
  for (const Vec3& x : v)
    p.push_vertex(x);
  for (int skip = 0; skip < 4; ++skip) {
    std::array<Vec3, 3> f;
    int k = 0;
    for (int i = 0; i < 4; ++i) {
      if (i != skip) f[k++] = v[i];
    }
    Vec3 n = (f[1] - f[0]).cross(f[2] - f[0]);
    if (n.norm() < 1e-3) return false;
    n.normalize();
    if (n.dot(centroid - f[0]) > 0.0) n = -n;
    p.push_plane({n, n.dot(f[0])});
  }
  return true;
}

class Random : public testutil::RandomGeometry {
 public:
  using RandomGeometry::RandomGeometry;
  // Sometimes exactly zero, to exercise degenerate cores.
  double size(double lo, double hi) { return uniform(0, 1) < 0.1 ? 0.0 : uniform(lo, hi); }

  AnyShape shape(int kind) {
    AnyShape s;
    s.kind = kind;
    switch (kind) {
      case 0:
        s.sphere = {point(1.0), size(0.05, 0.5)};
        break;
      case 1: {
        const Vec3 a = point(1.0);
        s.capsule = {a, a + rotation().col(0) * size(0.1, 1.0), size(0.02, 0.3)};
        break;
      }
      case 2:
        s.box.pose = pose(1.0);
        s.box.half_extents = {size(0.02, 0.5), uniform(0.02, 0.5), uniform(0.02, 0.5)};
        break;
      case 3:
        s.cylinder.pose = pose(1.0);
        s.cylinder.radius = uniform(0.02, 0.5);
        s.cylinder.half_height = size(0.02, 0.5);
        break;
      default:
        if (uniform(0, 1) < 0.5) {
          make_box_polytope(pose(1.0), {uniform(0.02, 0.5), uniform(0.02, 0.5), 0.3}, s.poly);
        } else {
          const Vec3 c = point(1.0);
          while (!make_tetrahedron({c + point(0.5), c + point(0.5), c + point(0.5), c + point(0.5)},
                                   s.poly)) {
          }
        }
        break;
    }
    return s;
  }
};

// The witness points prove the distance: both on their shapes, |pa - pb| == distance, and the
// slab between them, normal to pb - pa, separates the shapes (closed-form extents).
void expect_optimal(const AnyShape& a, const AnyShape& b, const DistanceResult& r) {
  constexpr double kTol = 1e-9;
  ASSERT_TRUE(r.converged);
  EXPECT_TRUE(a.contains(r.point_a, kTol)) << r.point_a.transpose();
  EXPECT_TRUE(b.contains(r.point_b, kTol)) << r.point_b.transpose();
  EXPECT_NEAR((r.point_a - r.point_b).norm(), r.distance, 1e-12);
  EXPECT_EQ(r.intersecting, r.distance == 0.0);
  if (r.intersecting) {
    EXPECT_EQ(r.point_a, r.point_b);
    return;
  }
  ASSERT_GT(r.distance, 0.0);
  const Vec3 n = (r.point_b - r.point_a) / r.distance;
  // Slack grows as the direction of a tiny gap gets less certain.
  const double slack = kTol + 1e-12 / r.distance;
  EXPECT_LE(a.extent(n) - n.dot(r.point_a), slack) << "a not behind its witness plane";
  EXPECT_LE(b.extent(-n) + n.dot(r.point_b), slack) << "b not behind its witness plane";
}

Sphere sphere(const Vec3& c, double r) {
  return {c, r};
}
Box box(const Vec3& c, const Vec3& h, const Mat3& rot = Mat3::Identity()) {
  Box b;
  b.pose.linear() = rot;
  b.pose.translation() = c;
  b.half_extents = h;
  return b;
}
Cylinder cylinder(const Vec3& c, double r, double hh, const Mat3& rot = Mat3::Identity()) {
  Cylinder y;
  y.pose.linear() = rot;
  y.pose.translation() = c;
  y.radius = r;
  y.half_height = hh;
  return y;
}

void expect_point(const Vec3& actual, const Vec3& expected) {
  EXPECT_LT((actual - expected).norm(), 1e-9)
      << actual.transpose() << " vs " << expected.transpose();
}

// ---- Analytic cases.

TEST(Distance, SphereSphere) {
  const Sphere a = sphere({0, 0, 0}, 1.0);
  const Sphere b = sphere({3, 0, 0}, 0.5);
  const DistanceResult r = distance(&a, &b);
  EXPECT_NEAR(r.distance, 1.5, 1e-12);
  EXPECT_FALSE(r.intersecting);
  EXPECT_TRUE(r.converged);
  expect_point(r.point_a, {1, 0, 0});
  expect_point(r.point_b, {2.5, 0, 0});
  EXPECT_FALSE(intersect(&a, &b));

  const Sphere c = sphere({1.2, 0.5, 0}, 0.5);
  const DistanceResult o = distance(&a, &c);
  EXPECT_EQ(o.distance, 0.0);
  EXPECT_TRUE(o.intersecting);
  EXPECT_TRUE(contains(a, o.point_a, 1e-12));
  EXPECT_TRUE(contains(c, o.point_a, 1e-12));
  EXPECT_TRUE(intersect(&a, &c));

  const Sphere same = sphere({0, 0, 0}, 0.2);  // concentric: cores coincide
  EXPECT_TRUE(distance(&a, &same).intersecting);
  EXPECT_TRUE(intersect(&a, &same));
}

TEST(Distance, Touching) {
  const Sphere a = sphere({0, 0, 0}, 1.0);
  const Sphere b = sphere({2, 0, 0}, 1.0);
  const DistanceResult r = distance(&a, &b);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_TRUE(r.intersecting);
  expect_point(r.point_a, {1, 0, 0});
  const Box lo = box({0.5, 0.5, 0.5}, {0.5, 0.5, 0.5});
  const Box hi = box({1.5, 0.2, 0.3}, {0.5, 0.5, 0.5});  // face to face at x = 1
  EXPECT_LT(distance(&lo, &hi).distance, 1e-12);
}

TEST(Distance, CapsuleCapsuleParallel) {
  const Capsule a{{0, 0, 0}, {1, 0, 0}, 0.1};
  const Capsule b{{0.5, 1, 0}, {2, 1, 0}, 0.2};
  const DistanceResult r = distance(&a, &b);
  EXPECT_NEAR(r.distance, 0.7, 1e-12);
  EXPECT_NEAR(r.point_a.y(), 0.1, 1e-12);
  EXPECT_NEAR(r.point_b.y(), 0.8, 1e-12);
  // Any point of the overlap of the x ranges is a valid witness.
  EXPECT_GE(r.point_a.x(), 0.5 - 1e-12);
  EXPECT_LE(r.point_a.x(), 1.0 + 1e-12);
  EXPECT_NEAR(r.point_a.x(), r.point_b.x(), 1e-12);
  EXPECT_NEAR((r.point_a - r.point_b).norm(), r.distance, 1e-12);
  // Collinear, end to end.
  const Capsule c{{3, 0, 0}, {4, 0, 0}, 0.4};
  const DistanceResult e = distance(&a, &c);
  EXPECT_NEAR(e.distance, 1.5, 1e-12);
  expect_point(e.point_a, {1.1, 0, 0});
  expect_point(e.point_b, {2.6, 0, 0});
}

TEST(Distance, CapsuleCapsuleCrossing) {
  const Capsule a{{-1, 0, 0}, {1, 0, 0}, 0.1};
  const Capsule b{{0.3, -1, 1}, {0.3, 1, 1}, 0.2};
  const DistanceResult r = distance(&a, &b);
  EXPECT_NEAR(r.distance, 0.7, 1e-12);
  expect_point(r.point_a, {0.3, 0, 0.1});
  expect_point(r.point_b, {0.3, 0, 0.8});
  // Skew, not perpendicular: segments (t, 0, 0) and (0.5 + s, s, 2); closest at t = 0.5, s = 0.
  const Capsule c{{-2, 0, 0}, {2, 0, 0}, 0.0};
  const Capsule d{{-0.5, -1, 2}, {1.5, 1, 2}, 0.0};
  const DistanceResult sk = distance(&c, &d);
  EXPECT_NEAR(sk.distance, 2.0, 1e-12);
  expect_point(sk.point_a, {0.5, 0, 0});
  expect_point(sk.point_b, {0.5, 0, 2});
}

TEST(Distance, BoxBoxFaceEdgeCorner) {
  const Box a = box({0, 0, 0}, {1, 1, 1});
  const Box face =
      box({3, 0.2, -0.1}, {0.5, 0.5, 0.5}, Eigen::AngleAxisd(0.5, Vec3::UnitX()).matrix());
  const DistanceResult f = distance(&a, &face);
  EXPECT_NEAR(f.distance, 1.5, 1e-12);
  EXPECT_NEAR(f.point_a.x(), 1.0, 1e-12);
  EXPECT_NEAR(f.point_b.x(), 2.5, 1e-12);

  // Rotated 45 degrees about z: an edge points at a's face.
  const Box edge =
      box({3, 0, 0}, {0.5, 0.5, 0.5}, Eigen::AngleAxisd(kPi / 4, Vec3::UnitZ()).matrix());
  const DistanceResult e = distance(&a, &edge);
  EXPECT_NEAR(e.distance, 2.0 - 0.5 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(e.point_b.y(), 0.0, 1e-9);

  // Crossed edges: b turned 90 degrees about the diagonal u = (0, 1, 1)/sqrt2 keeps its edge at
  // -0.5 (0, 1, 1) from its centre but turns it into direction (0, 1, -1)/sqrt2, across a's edge
  // (y = z = 1, along x). Closest points: (0, 1, 1) and (0, 2.5, 2.5).
  const Box e2 = box({0, 3, 3}, {0.5, 0.5, 0.5},
                     Eigen::AngleAxisd(kPi / 2, Vec3(0, 1, 1).normalized()).matrix());
  const DistanceResult ee = distance(&a, &e2);
  EXPECT_NEAR(ee.distance, 1.5 * std::sqrt(2.0), 1e-12);
  expect_point(ee.point_a, {0, 1, 1});
  expect_point(ee.point_b, {0, 2.5, 2.5});

  const Box corner = box({3, 3, 3}, {0.5, 0.5, 0.5});
  const DistanceResult c = distance(&a, &corner);
  EXPECT_NEAR(c.distance, 1.5 * std::sqrt(3.0), 1e-12);
  expect_point(c.point_a, {1, 1, 1});
  expect_point(c.point_b, {2.5, 2.5, 2.5});
}

TEST(Distance, PointInside) {
  const Box a = box({0, 0, 0}, {1, 2, 3});
  const Sphere p = sphere({0.3, -1.5, 2.0}, 0.0);
  const DistanceResult r = distance(&a, &p);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_TRUE(r.intersecting);
  expect_point(r.point_a, p.center);
  expect_point(r.point_b, p.center);
  EXPECT_TRUE(intersect(&a, &p));
  const Box inner = box({0.1, 0.1, 0.1}, {0.2, 0.2, 0.2});
  EXPECT_TRUE(distance(&a, &inner).intersecting);
  EXPECT_TRUE(intersect(&inner, &a));
}

TEST(Distance, HandMadeCubePolytope) {
  Cube cube;
  for (int i = 0; i < 8; ++i) {
    cube.push_vertex(Vec3((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1));
  }
  const Sphere s = sphere({3, 2, 0.5}, 0.5);
  const DistanceResult r = distance(&cube, &s);
  EXPECT_NEAR(r.distance, std::sqrt(5.0) - 0.5, 1e-12);
  expect_point(r.point_a, {1, 1, 0.5});
  const Capsule c{{-3, 0, 0}, {-3, 0, 5}, 0.5};  // beside the face x = -1
  EXPECT_NEAR(distance(&cube, &c).distance, 1.5, 1e-12);
  const Box b = box({0, 0, -4}, {0.5, 0.5, 0.5});  // below
  EXPECT_NEAR(distance(&b, &cube).distance, 2.5, 1e-12);
  const Sphere inside = sphere({0.9, -0.9, 0.0}, 0.01);
  EXPECT_TRUE(distance(&cube, &inside).intersecting);
  EXPECT_TRUE(intersect(&cube, &inside));
}

TEST(Distance, Cylinder) {
  const Cylinder y = cylinder({0, 0, 0}, 1.0, 1.0);
  const Sphere side = sphere({3, 0, 0}, 0.5);
  const Sphere cap = sphere({0.3, 0.2, 3}, 0.5);
  const Sphere rim = sphere({3, 0, 3}, 0.5);
  EXPECT_NEAR(distance(&y, &side).distance, 1.5, 1e-10);
  EXPECT_NEAR(distance(&y, &cap).distance, 1.5, 1e-10);
  const DistanceResult r = distance(&y, &rim);
  EXPECT_NEAR(r.distance, std::sqrt(8.0) - 0.5, 1e-10);
  expect_point(r.point_a, {1, 0, 1});
  // Two upright cylinders side by side, and a tilted one.
  const Cylinder y2 = cylinder({3, 0, 0.5}, 1.0, 1.0);
  EXPECT_NEAR(distance(&y, &y2).distance, 1.0, 1e-10);
  const Cylinder tilted =
      cylinder({0, 4, 0}, 0.5, 2.0, Eigen::AngleAxisd(kPi / 2, Vec3::UnitY()).matrix());
  EXPECT_NEAR(distance(&y, &tilted).distance, 2.5, 1e-10);
  const Box above = box({0.5, 0, 2.5}, {0.5, 0.5, 0.5});
  EXPECT_NEAR(distance(&y, &above).distance, 1.0, 1e-10);
  // Disk (zero height) against a sphere above its rim.
  const Cylinder disk = cylinder({0, 0, 0}, 1.0, 0.0);
  EXPECT_NEAR(distance(&disk, &rim).distance, std::sqrt(4.0 + 9.0) - 0.5, 1e-10);
}

TEST(Distance, EmptyPolytope) {
  const Cube empty;
  const Sphere s = sphere({0, 0, 0}, 1.0);
  const DistanceResult r = distance(&empty, &s);
  EXPECT_EQ(r.distance, kInf);
  EXPECT_FALSE(r.intersecting);
  EXPECT_EQ(distance(&s, &empty).distance, kInf);
  EXPECT_EQ(distance(&empty, &empty).distance, kInf);
  EXPECT_FALSE(intersect(&empty, &s));
  EXPECT_FALSE(intersect(&s, &empty));
}

TEST(Distance, DegenerateCores) {
  // Zero-radius capsules are segments: their Minkowski difference is flat.
  const Capsule x{{-1, 0, 0}, {1, 0, 0}, 0.0};
  const Capsule y{{0, -1, 0}, {0, 1, 0}, 0.0};
  const DistanceResult r = distance(&x, &y);
  EXPECT_TRUE(r.intersecting);
  expect_point(r.point_a, {0, 0, 0});
  EXPECT_TRUE(intersect(&x, &y));
  const Capsule parallel{{-3, 1, 0}, {3, 1, 0}, 0.0};
  EXPECT_NEAR(distance(&x, &parallel).distance, 1.0, 1e-12);
  EXPECT_FALSE(intersect(&x, &parallel));
  const Capsule collinear{{0.5, 0, 0}, {4, 0, 0}, 0.0};
  EXPECT_TRUE(distance(&x, &collinear).intersecting);
  EXPECT_TRUE(intersect(&x, &collinear));
  // Points.
  const Sphere p{{1, 2, 3}, 0.0};
  const Sphere q{{1, 2, 3}, 0.0};
  const Sphere far{{1, 2, 5}, 0.0};
  EXPECT_TRUE(distance(&p, &q).intersecting);
  EXPECT_NEAR(distance(&p, &far).distance, 2.0, 1e-12);
  // Flat boxes in one plane: separated and overlapping.
  const Box f1 = box({0, 0, 0}, {1, 1, 0});
  const Box f2 = box({2.5, 0.3, 0}, {1, 1, 0});
  const Box f3 = box({1.5, 0.3, 0}, {1, 1, 0}, Eigen::AngleAxisd(0.3, Vec3::UnitZ()).matrix());
  EXPECT_NEAR(distance(&f1, &f2).distance, 0.5, 1e-12);
  EXPECT_FALSE(intersect(&f1, &f2));
  EXPECT_TRUE(distance(&f1, &f3).intersecting);
  EXPECT_TRUE(intersect(&f1, &f3));
  // Polytopes of 1, 2 and 3 vertices with duplicates.
  Cube one;
  one.push_vertex({2, 0, 0});
  one.push_vertex({2, 0, 0});
  EXPECT_NEAR(distance(&one, &p).distance, (Vec3(2, 0, 0) - p.center).norm(), 1e-12);
  Cube seg;
  seg.push_vertex({0, -1, 5});
  seg.push_vertex({0, 1, 5});
  seg.push_vertex({0, 1, 5});
  const Sphere below{{0, 0.5, 0}, 1.0};
  EXPECT_NEAR(distance(&seg, &below).distance, 4.0, 1e-12);
  Cube tri;
  tri.push_vertex({-1, -1, 2});
  tri.push_vertex({3, -1, 2});
  tri.push_vertex({-1, 3, 2});
  tri.push_vertex({3, -1, 2});
  const DistanceResult t = distance(&tri, &below);
  EXPECT_NEAR(t.distance, 1.0, 1e-12);
  expect_point(t.point_a, {0, 0.5, 2});
}

// Zero-radius capsules in one plane have a flat Minkowski difference: libccd's GJK cannot build a
// tetrahedron around the origin and answers "no" for some crossing pairs. intersect() must still
// say yes. Oracle: the 2D orientation test for proper segment crossings.
TEST(Distance, CoplanarSegmentsIntersect) {
  std::mt19937 gen(31);
  std::uniform_real_distribution<> u(-1.0, 1.0);
  const auto orient = [](const Vec3& a, const Vec3& b, const Vec3& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  };
  int crossing = 0;
  for (int i = 0; i < 1000; ++i) {
    const Capsule a{{u(gen), u(gen), 0.3}, {u(gen), u(gen), 0.3}, 0.0};
    const Capsule b{{u(gen), u(gen), 0.3}, {u(gen), u(gen), 0.3}, 0.0};
    const double o1 = orient(a.a, a.b, b.a);
    const double o2 = orient(a.a, a.b, b.b);
    const double o3 = orient(b.a, b.b, a.a);
    const double o4 = orient(b.a, b.b, a.b);
    if (std::min({std::abs(o1), std::abs(o2), std::abs(o3), std::abs(o4)}) < 1e-6) continue;
    const bool expected = o1 * o2 < 0.0 && o3 * o4 < 0.0;
    crossing += expected ? 1 : 0;
    EXPECT_EQ(intersect(&a, &b), expected) << i;
    EXPECT_EQ(distance(&a, &b).intersecting, expected) << i;
  }
  EXPECT_GT(crossing, 100);
}

TEST(Distance, BadInputIsConservative) {
  const Sphere ok{{0, 0, 0}, 1.0};
  const Sphere nan_center{{kNaN, 0, 100}, 1.0};
  const Sphere negative{{0, 0, 100}, -1.0};
  const Box inf_pose = box({kInf, 0, 100}, {1, 1, 1});
  const Box negative_box = box({0, 0, 100}, {1, -1, 1});
  const Cylinder nan_cyl = cylinder({0, 0, 100}, kNaN, 1.0);
  Cube nan_poly;
  nan_poly.push_vertex({0, 0, 100});
  nan_poly.push_vertex({0, kNaN, 100});
  nan_poly.push_vertex({1, 0, 100});
  const Sphere* null_sphere = nullptr;
  const Polytope* null_poly = nullptr;
  const Cube empty;
  const std::vector<ShapeRef> bad = {&nan_center, &negative, &inf_pose,   &negative_box,
                                     &nan_cyl,    &nan_poly, null_sphere, null_poly};
  for (std::size_t i = 0; i < bad.size(); ++i) {
    for (const ShapeRef& other : {ShapeRef(&ok), ShapeRef(&empty)}) {
      const DistanceResult r = distance(bad[i], other);
      EXPECT_EQ(r.distance, 0.0) << i;
      EXPECT_TRUE(r.intersecting) << i;
      EXPECT_FALSE(r.converged) << i;
      EXPECT_TRUE(intersect(other, bad[i])) << i;
    }
  }
}

// Coordinates whose squares overflow: no crash, and never more than the true distance.
TEST(Distance, OverflowingCoordinatesStaySafe) {
  const Sphere a{{1e200, 0, 0}, 1.0};
  const Box b = box({-1e200, 0, 0}, {1, 1, 1});
  const DistanceResult r = distance(&a, &b);
  EXPECT_TRUE(std::isfinite(r.distance));
  EXPECT_GE(r.distance, 0.0);
  EXPECT_LE(r.distance, 2e200);
  EXPECT_TRUE(r.point_a.allFinite());
  (void)intersect(&a, &b);  // must terminate without crashing, either answer is allowed
}

// ---- Random pairs of every kind: witness optimality, symmetry, intersect() agreement.

TEST(Distance, RandomPairsWitnessesAreOptimal) {
  Random rng(12345);
  int separated = 0;
  int overlapping = 0;
  for (int ka = 0; ka < 5; ++ka) {
    for (int kb = 0; kb < 5; ++kb) {
      for (int i = 0; i < 80; ++i) {
        const AnyShape a = rng.shape(ka);
        const AnyShape b = rng.shape(kb);
        const DistanceResult r = distance(a.ref(), b.ref());
        SCOPED_TRACE(testing::Message() << "kinds " << ka << "," << kb << " #" << i);
        expect_optimal(a, b, r);
        const DistanceResult s = distance(b.ref(), a.ref());
        EXPECT_NEAR(s.distance, r.distance, 1e-10);
        (r.intersecting ? overlapping : separated)++;
        // libccd intersection agrees outside libccd's own epsilon band.
        if (r.distance == 0.0 || r.distance > 1e-7) {
          EXPECT_EQ(intersect(a.ref(), b.ref()), r.intersecting) << r.distance;
        }
      }
    }
  }
  EXPECT_GT(separated, 500);
  EXPECT_GT(overlapping, 100);
}

TEST(Distance, FarFromOriginKeepsAccuracy) {
  Random rng(777);
  for (int ka = 0; ka < 5; ++ka) {
    for (int kb = 0; kb < 5; ++kb) {
      for (int i = 0; i < 10; ++i) {
        AnyShape a = rng.shape(ka);
        AnyShape b = rng.shape(kb);
        const double near = distance(a.ref(), b.ref()).distance;
        const Vec3 offset(1000.0, -2000.0, 500.0);
        a.translate(offset);
        b.translate(offset);
        const DistanceResult r = distance(a.ref(), b.ref());
        EXPECT_TRUE(r.converged);
        EXPECT_NEAR(r.distance, near, 1e-8) << ka << "," << kb;
      }
    }
  }
}

TEST(Distance, IterationCapGivesLowerBound) {
  Random rng(99);
  int capped = 0;
  for (int ka = 0; ka < 5; ++ka) {
    for (int kb = 2; kb < 5; ++kb) {  // kinds whose GJK takes several iterations
      for (int i = 0; i < 20; ++i) {
        const AnyShape a = rng.shape(ka);
        const AnyShape b = rng.shape(kb);
        const DistanceResult full = distance(a.ref(), b.ref());
        ASSERT_TRUE(full.converged);
        for (int cap = 1; cap < full.iterations; ++cap) {
          const DistanceResult r = distance(a.ref(), b.ref(), DistanceOptions{cap});
          EXPECT_LE(r.iterations, cap);
          EXPECT_GE(r.distance, 0.0);
          EXPECT_LE(r.distance, full.distance + 1e-12) << "cap " << cap;
          EXPECT_EQ(r.intersecting, r.distance == 0.0);
          EXPECT_TRUE(a.contains(r.point_a, 1e-9));
          EXPECT_TRUE(b.contains(r.point_b, 1e-9));
          if (!r.converged) {
            ++capped;
            EXPECT_LE(r.distance, (r.point_a - r.point_b).norm() + 1e-12);
          }
        }
      }
    }
  }
  EXPECT_GT(capped, 100);
}

TEST(Distance, NoHeapAllocation) {
  Random rng(5);
  std::vector<AnyShape> shapes;
  for (int i = 0; i < 40; ++i)
    shapes.push_back(rng.shape(i % 5));
  double sum = 0.0;
  int hits = 0;
  test::AllocationScope scope;
  for (const AnyShape& a : shapes) {
    for (const AnyShape& b : shapes) {
      sum += distance(a.ref(), b.ref()).distance;
      hits += intersect(a.ref(), b.ref()) ? 1 : 0;
    }
  }
  const long long allocations = scope.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(sum, 0.0);
  EXPECT_GT(hits, 0);
}

}  // namespace
}  // namespace vigil::geo
