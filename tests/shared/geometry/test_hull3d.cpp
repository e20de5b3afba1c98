// Unit tests of hull3d: exact hulls of known solids, degenerate input, overflow, precision.
// Expected results come from the construction of each input (known corners and faces), never
// from the code under test. The qhull comparison is in oracle_hull_qhull.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "shared/geometry/hull3d.hpp"
#include "tests/support/alloc_counter.hpp"

namespace vigil::geo {
namespace {

using Cloud = std::vector<Vec3>;

Cloud cube_corners(const Vec3& lo, const Vec3& hi) {
  Cloud c;
  for (int i = 0; i < 8; ++i) {
    c.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  }
  return c;
}

bool has_point(std::span<const Vec3> set, const Vec3& p) {
  return std::any_of(set.begin(), set.end(), [&](const Vec3& q) { return q == p; });
}

// The vertex set equals `expected` exactly (as sets, bitwise equal coordinates).
void expect_vertex_set(const Polytope& out, const Cloud& expected) {
  EXPECT_EQ(out.vertices().size(), expected.size());
  for (const Vec3& e : expected)
    EXPECT_TRUE(has_point(out.vertices(), e)) << e.transpose();
}

// Properties any hull output must have, checked from the output alone: every input point is
// inside (within tol), every vertex is an input point and a true corner (on >= 3 planes whose
// normals span space), planes have unit normals and each holds >= 3 vertices (within on_tol), no
// duplicate vertices, no two planes for one face. corner_eps: least eigenvalue of sum n n^T over
// a vertex's planes (~ squared angle between them); a negative value skips the corner check.
void expect_valid_hull(const Cloud& pts, const Polytope& out, double tol, double on_tol = 0.0,
                       double corner_eps = 1e-12) {
  if (on_tol == 0.0) on_tol = tol;
  for (const Vec3& p : pts) {
    double worst = -1.0;
    for (const Plane& pl : out.planes())
      worst = std::max(worst, pl.signed_distance(p));
    ASSERT_TRUE(out.contains(p, tol)) << p.transpose() << " outside by " << worst;
  }
  const auto verts = out.vertices();
  const auto planes = out.planes();
  for (std::size_t i = 0; i < verts.size(); ++i) {
    EXPECT_TRUE(has_point(pts, verts[i]));
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_NE(verts[i], verts[j]);
    if (corner_eps < 0.0) continue;
    Mat3 ntn = Mat3::Zero();
    for (const Plane& pl : planes) {
      if (std::abs(pl.signed_distance(verts[i])) <= on_tol) {
        ntn += pl.normal * pl.normal.transpose();
      }
    }
    // Smallest eigenvalue of sum n n^T > 0 <=> the incident normals span R^3.
    Eigen::SelfAdjointEigenSolver<Mat3> es(ntn);
    EXPECT_GT(es.eigenvalues()[0], corner_eps)
        << "vertex is not a corner: " << verts[i].transpose();
  }
  for (std::size_t i = 0; i < planes.size(); ++i) {
    EXPECT_NEAR(planes[i].normal.norm(), 1.0, 1e-12);
    int on = 0;
    for (const Vec3& v : verts)
      on += std::abs(planes[i].signed_distance(v)) <= on_tol ? 1 : 0;
    EXPECT_GE(on, 3) << "plane " << i << " holds " << on << " vertices";
    // Coplanar faces are merged: no other plane holds all of this plane's vertices (within tol).
    int on_exact = 0;
    for (const Vec3& v : verts)
      on_exact += std::abs(planes[i].signed_distance(v)) <= tol ? 1 : 0;
    if (on_exact < 3) continue;
    for (std::size_t j = 0; j < planes.size(); ++j) {
      // Planes holding the same >= 3 vertices within tol are near parallel: filter cheaply.
      if (j == i || planes[i].normal.dot(planes[j].normal) < 0.99) continue;
      bool same = true;
      for (const Vec3& v : verts) {
        if (std::abs(planes[i].signed_distance(v)) <= tol) {
          same = same && std::abs(planes[j].signed_distance(v)) <= tol;
        }
      }
      EXPECT_FALSE(same) << "planes " << i << " and " << j << " are one face";
    }
  }
}

// One plane with this outward normal (to 1e-9) and offset (to tol).
void expect_plane(const Polytope& out, const Vec3& n, double offset, double tol = 1e-9) {
  int found = 0;
  for (const Plane& pl : out.planes()) {
    if (pl.normal.dot(n.normalized()) > 1.0 - 1e-9 && std::abs(pl.offset - offset) <= tol) ++found;
  }
  EXPECT_EQ(found, 1) << "plane " << n.transpose() << " / " << offset;
}

TEST(Hull3d, CubeCornersAndInteriorPoints) {
  Cloud pts = cube_corners(Vec3(-1, -2, -3), Vec3(1, 2, 3));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.99, 0.99);
  for (int i = 0; i < 200; ++i)
    pts.emplace_back(u(rng), 2 * u(rng), 3 * u(rng));
  std::shuffle(pts.begin(), pts.end(), rng);
  Hull3dScratch scratch(pts.size());
  FixedPolytope<64, 64> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_vertex_set(out, cube_corners(Vec3(-1, -2, -3), Vec3(1, 2, 3)));
  ASSERT_EQ(out.planes().size(), 6u);
  for (int a = 0; a < 3; ++a) {
    expect_plane(out, Vec3::Unit(a), a + 1.0);
    expect_plane(out, -Vec3::Unit(a), a + 1.0);
  }
  expect_valid_hull(pts, out, 1e-9);
  EXPECT_FALSE(out.contains(Vec3(1.001, 0, 0)));
}

TEST(Hull3d, Tetrahedron) {
  const Cloud pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Hull3dScratch scratch(4);
  FixedPolytope<8, 8> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_vertex_set(out, pts);
  ASSERT_EQ(out.planes().size(), 4u);
  expect_plane(out, Vec3(-1, 0, 0), 0.0);
  expect_plane(out, Vec3(0, -1, 0), 0.0);
  expect_plane(out, Vec3(0, 0, -1), 0.0);
  expect_plane(out, Vec3(1, 1, 1), 1.0 / std::sqrt(3.0));
  expect_valid_hull(pts, out, 1e-12);
}

// Lattice points of a cube: every face and edge carries many coplanar and collinear points that
// must neither become vertices nor split faces.
TEST(Hull3d, PointsOnFacesAndEdgesAreNotVertices) {
  Cloud pts;
  for (int i = 0; i <= 6; ++i) {
    for (int j = 0; j <= 6; ++j) {
      for (int k = 0; k <= 6; ++k)
        pts.emplace_back(i / 6.0, j / 6.0, k / 6.0);
    }
  }
  std::mt19937 rng(2);
  std::shuffle(pts.begin(), pts.end(), rng);
  Hull3dScratch scratch(pts.size());
  FixedPolytope<64, 64> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_vertex_set(out, cube_corners(Vec3::Zero(), Vec3::Ones()));
  EXPECT_EQ(out.planes().size(), 6u);
  expect_valid_hull(pts, out, 1e-9);
}

// Octahedron with edge midpoints and face centres: non-axis-aligned coplanar sets.
TEST(Hull3d, OctahedronWithEdgeAndFacePoints) {
  const Cloud corners = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  Cloud pts = corners;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (corners[i].dot(corners[j]) == 0.0) pts.push_back(0.5 * (corners[i] + corners[j]));
    }
  }
  for (int sx = -1; sx <= 1; sx += 2) {
    for (int sy = -1; sy <= 1; sy += 2) {
      for (int sz = -1; sz <= 1; sz += 2)
        pts.emplace_back(sx / 3.0, sy / 3.0, sz / 3.0);
    }
  }
  Hull3dScratch scratch(pts.size());
  FixedPolytope<32, 32> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_vertex_set(out, corners);
  EXPECT_EQ(out.planes().size(), 8u);
  expect_plane(out, Vec3(1, 1, 1), 1.0 / std::sqrt(3.0));
  expect_valid_hull(pts, out, 1e-9);
}

TEST(Hull3d, DuplicatesCountOnce) {
  const Cloud tet = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 2}};
  Cloud pts;
  for (int r = 0; r < 5; ++r) {
    for (const Vec3& p : tet)
      pts.push_back(p);
    pts.emplace_back(0.3, 0.3, 0.3);
  }
  Hull3dScratch scratch(pts.size());
  FixedPolytope<8, 8> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_vertex_set(out, tet);
  EXPECT_EQ(out.planes().size(), 4u);
  expect_valid_hull(pts, out, 1e-12);
}

TEST(Hull3d, EmptyInput) {
  Hull3dScratch scratch(4);
  FixedPolytope<8, 8> out;
  out.set_aabb({Vec3::Zero(), Vec3::Ones()});  // stale content must go
  EXPECT_EQ(hull3d({}, scratch, out), HullStatus::kEmpty);
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(out.planes().empty());
}

TEST(Hull3d, SinglePointAndCoincidentPoints) {
  const Vec3 p(0.5, -1.25, 3.0);
  for (std::size_t n : {1u, 2u, 7u}) {
    const Cloud pts(n, p);
    Hull3dScratch scratch(n);
    FixedPolytope<8, 8> out;
    ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kDegenerate);
    ASSERT_EQ(out.vertices().size(), 1u);
    EXPECT_EQ(out.vertices()[0], p);
    EXPECT_EQ(out.planes().size(), 6u);
    EXPECT_TRUE(out.contains(p, 0.0));
    for (int a = 0; a < 3; ++a) {
      EXPECT_FALSE(out.contains(p + 1e-6 * Vec3::Unit(a), 1e-9));
      EXPECT_FALSE(out.contains(p - 1e-6 * Vec3::Unit(a), 1e-9));
    }
  }
}

TEST(Hull3d, CollinearPointsGiveTheSegment) {
  const Vec3 a(1, 2, 3), d = Vec3(1, -2, 0.5).normalized();
  Cloud pts;
  for (int i = 0; i <= 40; ++i)
    pts.push_back(a + (i / 40.0) * 2.0 * d);
  pts.push_back(pts[10]);  // a duplicate too
  std::mt19937 rng(3);
  std::shuffle(pts.begin(), pts.end(), rng);
  Hull3dScratch scratch(pts.size());
  FixedPolytope<8, 8> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kDegenerate);
  const Vec3 b = a + 2.0 * d;
  ASSERT_EQ(out.vertices().size(), 2u);
  EXPECT_TRUE((out.vertices()[0] - a).norm() < 1e-15 || (out.vertices()[1] - a).norm() < 1e-15);
  EXPECT_TRUE((out.vertices()[0] - b).norm() < 1e-15 || (out.vertices()[1] - b).norm() < 1e-15);
  for (const Vec3& v : out.vertices())
    EXPECT_TRUE(has_point(pts, v));
  for (const Vec3& p : pts)
    EXPECT_TRUE(out.contains(p, 1e-12));
  // Exactly the segment: off the line, or beyond an end, is outside.
  const Vec3 side = d.unitOrthogonal();
  EXPECT_FALSE(out.contains(a + d + 1e-6 * side, 1e-9));
  EXPECT_FALSE(out.contains(a + d + 1e-6 * d.cross(side), 1e-9));
  EXPECT_FALSE(out.contains(b + 1e-6 * d, 1e-9));
  EXPECT_FALSE(out.contains(a - 1e-6 * d, 1e-9));
  EXPECT_TRUE(out.contains(a + 0.3 * d, 1e-9));
}

// A tilted square with points inside and on its edges: the flat hull is the square.
TEST(Hull3d, CoplanarPointsGiveTheFlatPolygon) {
  const Vec3 o(0.2, -0.4, 1.0);
  const Vec3 u = Vec3(1, 1, 0).normalized(), w = Vec3(-1, 1, 2).normalized();  // u . w == 0
  const Vec3 n = u.cross(w);
  auto at = [&](double s, double t) { return Vec3(o + s * u + t * w); };
  Cloud corners = {at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
  Cloud pts = corners;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> r(0.0, 1.0);
  for (int i = 0; i < 100; ++i)
    pts.push_back(at(r(rng), r(rng)));
  for (int i = 1; i < 10; ++i) {  // on the edges
    pts.push_back(at(i / 10.0, 0));
    pts.push_back(at(1, i / 10.0));
  }
  std::shuffle(pts.begin(), pts.end(), rng);
  Hull3dScratch scratch(pts.size());
  FixedPolytope<16, 16> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kDegenerate);
  expect_vertex_set(out, corners);
  ASSERT_EQ(out.planes().size(), 6u);  // two slab faces + four edges
  expect_plane(out, n, n.dot(o), 1e-12);
  expect_plane(out, -n, -n.dot(o), 1e-12);
  expect_plane(out, -w, -w.dot(o), 1e-12);
  expect_plane(out, u, u.dot(o) + 1.0, 1e-12);
  for (const Vec3& p : pts)
    EXPECT_TRUE(out.contains(p, 1e-12));
  EXPECT_FALSE(out.contains(at(0.5, 0.5) + 1e-6 * n, 1e-9));
  EXPECT_FALSE(out.contains(at(0.5, 0.5) - 1e-6 * n, 1e-9));
  EXPECT_FALSE(out.contains(at(1.0 + 1e-6, 0.5), 1e-9));
  EXPECT_TRUE(out.contains(at(0.5, 0.5), 1e-9));
}

TEST(Hull3d, FewerThanFourPoints) {
  const Cloud tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  Hull3dScratch scratch(3);
  FixedPolytope<8, 8> out;
  ASSERT_EQ(hull3d(tri, scratch, out), HullStatus::kDegenerate);
  expect_vertex_set(out, tri);
  EXPECT_EQ(out.planes().size(), 5u);
  EXPECT_FALSE(out.contains(Vec3(0.6, 0.6, 0), 1e-9));
  EXPECT_TRUE(out.contains(Vec3(0.4, 0.4, 0), 1e-9));

  const Cloud two = {{0, 0, 0}, {0, 0, 1}};
  ASSERT_EQ(hull3d(two, scratch, out), HullStatus::kDegenerate);
  expect_vertex_set(out, two);
  EXPECT_TRUE(out.contains(Vec3(0, 0, 0.5), 1e-12));
  EXPECT_FALSE(out.contains(Vec3(0, 1e-6, 0.5), 1e-9));
}

TEST(Hull3d, OutputCapacityOverflowGivesBoundingBox) {
  Cloud pts;
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  for (int i = 0; i < 100; ++i)
    pts.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  Hull3dScratch scratch(pts.size());
  FixedPolytope<8, 6> small;
  EXPECT_EQ(hull3d(pts, scratch, small), HullStatus::kOverflow);
  ASSERT_EQ(small.vertices().size(), 8u);
  ASSERT_EQ(small.planes().size(), 6u);
  Aabb box;
  for (const Vec3& p : pts)
    box.extend(p);
  EXPECT_EQ(small.bounds().min, box.min);
  EXPECT_EQ(small.bounds().max, box.max);
  for (const Vec3& p : pts)
    EXPECT_TRUE(small.contains(p, 0.0));

  // Too small even for a box: empty, still flagged (never a truncated hull).
  FixedPolytope<4, 4> tiny;
  EXPECT_EQ(hull3d(pts, scratch, tiny), HullStatus::kOverflow);
  EXPECT_TRUE(tiny.empty());

  // Enough vertices but too few planes for the square's flat hull: box again.
  const Cloud square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0}};
  FixedPolytope<8, 6> five;  // the square needs 6 planes: fits
  EXPECT_EQ(hull3d(square, scratch, five), HullStatus::kDegenerate);
  FixedPolytope<8, 5> four;
  EXPECT_EQ(hull3d(square, scratch, four), HullStatus::kOverflow);
  EXPECT_TRUE(four.empty());  // 5 planes cannot hold a box either
}

TEST(Hull3d, ScratchTooSmallGivesBoundingBox) {
  Cloud pts = cube_corners(Vec3(-1, -1, -1), Vec3(1, 2, 3));
  pts.emplace_back(0, 0, 0);
  Hull3dScratch scratch(4);
  FixedPolytope<16, 16> out;
  EXPECT_EQ(hull3d(pts, scratch, out), HullStatus::kOverflow);
  EXPECT_EQ(out.bounds().min, Vec3(-1, -1, -1));
  EXPECT_EQ(out.bounds().max, Vec3(1, 2, 3));
  for (const Vec3& p : pts)
    EXPECT_TRUE(out.contains(p, 0.0));
}

TEST(Hull3d, NonFiniteInputIsRejected) {
  Cloud pts = cube_corners(Vec3::Zero(), Vec3::Ones());
  pts[3].y() = std::numeric_limits<double>::quiet_NaN();
  Hull3dScratch scratch(pts.size());
  FixedPolytope<16, 16> out;
  EXPECT_EQ(hull3d(pts, scratch, out), HullStatus::kInvalidInput);
  EXPECT_TRUE(out.empty());
  pts[3].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(hull3d(pts, scratch, out), HullStatus::kInvalidInput);
  Hull3dScratch small(2);  // also on the overflow path
  EXPECT_EQ(hull3d(pts, small, out), HullStatus::kInvalidInput);
}

// A rotated box far from the origin: relative precision, not absolute, must decide.
TEST(Hull3d, LargeCoordinateOffset) {
  const Mat3 rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 centre(1000, 1000, 1000);
  Cloud corners;
  for (const Vec3& c : cube_corners(Vec3(-0.3, -0.2, -0.1), Vec3(0.3, 0.2, 0.1))) {
    corners.push_back(centre + rot * c);
  }
  Cloud pts = corners;
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-0.99, 0.99);
  for (int i = 0; i < 300; ++i) {
    pts.push_back(centre + rot * Vec3(0.3 * u(rng), 0.2 * u(rng), 0.1 * u(rng)));
  }
  for (int i = 0; i < 30; ++i) {  // on the faces (to rounding)
    pts.push_back(centre + rot * Vec3(0.3, 0.2 * u(rng), 0.1 * u(rng)));
  }
  std::shuffle(pts.begin(), pts.end(), rng);
  Hull3dScratch scratch(pts.size());
  FixedPolytope<64, 64> out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_vertex_set(out, corners);
  EXPECT_EQ(out.planes().size(), 6u);
  expect_plane(out, rot * Vec3::UnitX(), (rot * Vec3::UnitX()).dot(centre) + 0.3, 1e-9);
  expect_valid_hull(pts, out, 1e-9);
}

// Points of a plane with normal noise: below tol the set is flat, above it a thin solid.
TEST(Hull3d, NearlyCoplanarNoise) {
  const Vec3 n = Vec3(0.3, -0.2, 1.0).normalized();
  const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> r(-1.0, 1.0);
  for (double noise : {1e-12, 1e-6, 1e-3}) {
    Cloud pts;
    for (int i = 0; i < 500; ++i)
      pts.push_back(r(rng) * u + r(rng) * w + noise * r(rng) * n);
    Hull3dScratch scratch(pts.size());
    FixedPolytope<512, 1024> out;
    const HullStatus st = hull3d(pts, scratch, out);
    if (noise < 1e-9) {
      ASSERT_EQ(st, HullStatus::kDegenerate) << noise;
      for (const Vec3& p : pts)
        EXPECT_TRUE(out.contains(p, 1e-12));
      for (const Vec3& v : out.vertices())
        EXPECT_TRUE(has_point(pts, v));
    } else {
      ASSERT_EQ(st, HullStatus::kOk) << noise;
      // A slab 1000 tol thin: faces meet at angles ~1e-6 (no corner test), and near points may
      // raise a plane a few tol above its vertices (conservative).
      expect_valid_hull(pts, out, 1e-9, 4e-9, noise < 1e-5 ? -1.0 : 1e-12);
    }
    // Thin either way: nothing above the plane by more than the noise amplitude.
    EXPECT_FALSE(out.contains(2.0 * noise * n + 1e-9 * n, 1e-12));
  }
}

// Random clouds of several shapes: output properties only (values are checked against qhull in
// the oracle tests).
TEST(Hull3d, RandomCloudsAreValidHulls) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 15; ++trial) {
    Cloud pts;
    for (int i = 0; i < 200; ++i) {
      Vec3 p(u(rng), u(rng), u(rng));
      if (trial % 3 == 1) p = Vec3(g(rng), g(rng), g(rng));
      if (trial % 3 == 2) p = Vec3(g(rng), g(rng), g(rng)).normalized();  // all on the hull
      pts.push_back(p);
    }
    Hull3dScratch scratch(pts.size());
    FixedPolytope<200, 400> out;
    ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
    if (trial % 3 == 2) {
      EXPECT_EQ(out.vertices().size(), pts.size());
    }
    expect_valid_hull(pts, out, 1e-9);
  }
}

TEST(Hull3d, ScratchIsReusable) {
  Hull3dScratch scratch(500);
  FixedPolytope<64, 64> out;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  for (int trial = 0; trial < 5; ++trial) {
    Cloud pts = cube_corners(Vec3(-1, -1, -1), Vec3(1, 1, 1));
    for (int i = 0; i < 100 * (trial + 1) - 8; ++i)
      pts.emplace_back(u(rng), u(rng), u(rng));
    ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
    expect_vertex_set(out, cube_corners(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
    EXPECT_EQ(out.planes().size(), 6u);
  }
}

// The allocation counter is defined once per executable (test_distance.cpp); check that it is
// live first, so that a zero below means something.
TEST(Hull3d, NoHeapAllocation) {
  {
    test::AllocationScope probe;
    auto p = std::make_unique<int>(1);
    ASSERT_GT(probe.count(), 0) << "allocation counter not linked into this executable";
  }
  Cloud ball, flat, line;
  std::mt19937 rng(10);
  std::normal_distribution<double> g;
  for (int i = 0; i < 2000; ++i) {
    ball.push_back(Vec3(g(rng), g(rng), g(rng)));
    flat.emplace_back(g(rng), g(rng), 0.0);
    line.push_back(g(rng) * Vec3(1, 2, 3));
  }
  Hull3dScratch scratch(2000);
  FixedPolytope<2000, 4000> out;
  FixedPolytope<8, 6> small;
  test::AllocationScope scope;
  EXPECT_EQ(hull3d(ball, scratch, out), HullStatus::kOk);
  EXPECT_EQ(hull3d(flat, scratch, out), HullStatus::kDegenerate);
  EXPECT_EQ(hull3d(line, scratch, out), HullStatus::kDegenerate);
  EXPECT_EQ(hull3d(ball, scratch, small), HullStatus::kOverflow);
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace vigil::geo
