// hull3d against qhull (libqhull_r), hull2d against cv::convexHull. qhull gives the vertex set,
// the facet planes and the volume of the input; our hull's volume is computed here from our
// output alone (qhull on our vertices, and a fan over the faces rebuilt from our planes).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "shared/geometry/hull2d.hpp"
#include "shared/geometry/hull3d.hpp"
#include "tests/shared/geometry/qhull_test_util.hpp"

namespace vigil::geo {
namespace {

using Cloud = std::vector<Vec3>;
using Out = FixedPolytope<4096, 8192>;

struct QhullResult {
  bool ok = false;
  std::vector<int> vertices;  // input indices, sorted
  std::vector<Plane> planes;  // facets (merged where coplanar)
  double volume = 0.0;        // area in 2D
};

// qhull with default options (premerged coplanar facets), dim 2 or 3.
QhullResult run_qhull(const std::vector<double>& coords, int dim) {
  const testutil::QhullHull h = testutil::qhull_hull(coords, dim, "qhull");
  QhullResult r{h.ok, h.vertex_ids, h.planes, h.volume};
  std::sort(r.vertices.begin(), r.vertices.end());
  return r;
}

QhullResult qhull3(const Cloud& pts) {
  return run_qhull(testutil::qhull_coords(pts), 3);
}

// Input index of each output vertex (vertices are exact copies of input points).
std::vector<int> vertex_ids(const Cloud& pts, const Polytope& out) {
  std::map<std::array<double, 3>, int> index;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    index.emplace(std::array<double, 3>{pts[i].x(), pts[i].y(), pts[i].z()}, static_cast<int>(i));
  }
  std::vector<int> ids;
  for (const Vec3& v : out.vertices()) {
    auto it = index.find({v.x(), v.y(), v.z()});
    EXPECT_NE(it, index.end()) << "vertex is not an input point: " << v.transpose();
    if (it != index.end()) ids.push_back(it->second);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

// Volume from our planes: each plane's face polygon is rebuilt from the vertices on it (sorted
// by angle), and the cone from the vertex centroid over it adds area * height / 3.
double volume_from_planes(const Polytope& out, double on_tol) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : out.vertices())
    c += v;
  c /= static_cast<double>(out.vertices().size());
  double vol = 0.0;
  for (const Plane& pl : out.planes()) {
    std::vector<Vec3> face;
    for (const Vec3& v : out.vertices()) {
      if (std::abs(pl.signed_distance(v)) <= on_tol) face.push_back(v);
    }
    if (face.size() < 3) continue;
    Vec3 fc = Vec3::Zero();
    for (const Vec3& v : face)
      fc += v;
    fc /= static_cast<double>(face.size());
    const Vec3 u = pl.normal.unitOrthogonal(), w = pl.normal.cross(u);
    std::sort(face.begin(), face.end(), [&](const Vec3& a, const Vec3& b) {
      return std::atan2(w.dot(a - fc), u.dot(a - fc)) < std::atan2(w.dot(b - fc), u.dot(b - fc));
    });
    double area = 0.0;
    for (std::size_t i = 0; i < face.size(); ++i) {
      area += 0.5 * (face[i] - fc).cross(face[(i + 1) % face.size()] - fc).dot(pl.normal);
    }
    vol += area * (pl.offset - pl.normal.dot(c)) / 3.0;
  }
  return vol;
}

// Full comparison for a solid hull: vertex set, facet planes (both ways), volumes.
void expect_matches_qhull(const Cloud& pts, const Polytope& out, double plane_tol = 1e-9) {
  const QhullResult q = qhull3(pts);
  ASSERT_TRUE(q.ok);
  const std::vector<int> ids = vertex_ids(pts, out);
  EXPECT_EQ(ids, q.vertices);
  EXPECT_EQ(out.planes().size(), q.planes.size());
  // Matching planes (sets sorted by normal.x, so that each search looks at a narrow window).
  auto by_x = [](const Plane& a, const Plane& b) { return a.normal.x() < b.normal.x(); };
  std::vector<Plane> ours_sorted(out.planes().begin(), out.planes().end());
  std::vector<Plane> q_sorted = q.planes;
  std::sort(ours_sorted.begin(), ours_sorted.end(), by_x);
  std::sort(q_sorted.begin(), q_sorted.end(), by_x);
  auto match = [&](const Plane& a, const std::vector<Plane>& set) {
    Plane lo = a;
    lo.normal.x() -= 1e-6;
    for (auto it = std::lower_bound(set.begin(), set.end(), lo, by_x);
         it != set.end() && it->normal.x() <= a.normal.x() + 1e-6; ++it) {
      if (a.normal.dot(it->normal) > 1.0 - 1e-9 && std::abs(a.offset - it->offset) <= plane_tol) {
        return true;
      }
    }
    return false;
  };
  for (const Plane& p : q.planes)
    EXPECT_TRUE(match(p, ours_sorted)) << "qhull facet missing";
  for (const Plane& p : out.planes())
    EXPECT_TRUE(match(p, q_sorted)) << "plane not in qhull";
  // Our volume, from our output only.
  Cloud ours(out.vertices().begin(), out.vertices().end());
  const QhullResult qo = qhull3(ours);
  ASSERT_TRUE(qo.ok);
  EXPECT_NEAR(qo.volume, q.volume, 1e-12 * std::max(1.0, q.volume));
  EXPECT_NEAR(volume_from_planes(out, plane_tol), q.volume, 1e-9 * std::max(1.0, q.volume));
  for (const Vec3& p : pts)
    EXPECT_TRUE(out.contains(p, 1e-9));
}

enum class Shape { kCube, kBall, kSphere, kGauss };

Cloud random_cloud(Shape shape, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g;
  Cloud c;
  while (static_cast<int>(c.size()) < n) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const Vec3 q(g(rng), g(rng), g(rng));
    switch (shape) {
      case Shape::kCube:
        c.push_back(p);
        break;
      case Shape::kBall:
        if (p.norm() <= 1.0) c.push_back(p);
        break;
      case Shape::kSphere:
        c.push_back(q.normalized());
        break;
      case Shape::kGauss:
        c.push_back(q);
        break;
    }
  }
  return c;
}

TEST(Hull3dVsQhull, RandomClouds) {
  Hull3dScratch scratch(2000);
  Out out;
  int trial = 0;
  for (Shape shape : {Shape::kCube, Shape::kBall, Shape::kSphere, Shape::kGauss}) {
    for (int n : {5, 20, 200, 2000}) {
      for (int seed = 0; seed < (n < 2000 ? 4 : 1); ++seed, ++trial) {
        std::mt19937 rng(static_cast<unsigned>(1000 * trial + seed));
        const Cloud pts = random_cloud(shape, n, rng);
        ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
        SCOPED_TRACE(testing::Message() << "shape " << static_cast<int>(shape) << " n " << n);
        expect_matches_qhull(pts, out);
      }
    }
  }
}

TEST(Hull3dVsQhull, LargeCoordinateOffset) {
  Hull3dScratch scratch(1000);
  Out out;
  std::mt19937 rng(7);
  for (Shape shape : {Shape::kCube, Shape::kGauss, Shape::kSphere}) {
    Cloud pts = random_cloud(shape, 1000, rng);
    for (Vec3& p : pts)
      p = Vec3(1000, -1000, 1000) + 0.5 * p;
    ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
    expect_matches_qhull(pts, out, 1e-8);
  }
}

// Lattice of a box: faces and edges full of coplanar and collinear points.
TEST(Hull3dVsQhull, LatticeWithCoplanarAndCollinearPoints) {
  Cloud pts;
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 5; ++j) {
      for (int k = 0; k <= 3; ++k)
        pts.emplace_back(0.25 * i, 0.2 * j - 0.5, 0.1 * k);
    }
  }
  std::mt19937 rng(3);
  std::shuffle(pts.begin(), pts.end(), rng);
  Hull3dScratch scratch(pts.size());
  Out out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_matches_qhull(pts, out);
  EXPECT_EQ(out.vertices().size(), 8u);
  EXPECT_EQ(out.planes().size(), 6u);
}

// A depth camera's view of a surface patch and its cone to the far bound: the far points are
// exactly coplanar (z = far) on a pixel grid, the near surface is noisy.
TEST(Hull3dVsQhull, DepthCameraCone) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.005);
  Cloud pts;
  const double f = 200.0, cx = 80.0, cy = 60.0;
  for (int v = 30; v < 70; ++v) {
    for (int u = 50; u < 75; ++u) {
      if ((u - 62) * (u - 62) + (v - 50) * (v - 50) > 150) continue;  // a round blob
      const Vec3 ray((u - cx) / f, (v - cy) / f, 1.0);
      pts.push_back(ray * (2.0 + 0.2 * std::sin(0.3 * u) + noise(rng)));
      pts.push_back(ray * 7.5);
    }
  }
  Hull3dScratch scratch(pts.size());
  Out out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  expect_matches_qhull(pts, out);
}

TEST(Hull3dVsQhull, DuplicatedPoints) {
  std::mt19937 rng(5);
  const Cloud unique = random_cloud(Shape::kBall, 300, rng);
  Cloud pts = unique;
  pts.insert(pts.end(), unique.begin(), unique.end());
  pts.insert(pts.end(), unique.begin(), unique.begin() + 100);
  std::shuffle(pts.begin(), pts.end(), rng);
  Hull3dScratch scratch(pts.size());
  Out out;
  ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
  const QhullResult q = qhull3(unique);
  ASSERT_TRUE(q.ok);
  std::vector<int> ids = vertex_ids(unique, out);  // positions, as indices into unique
  EXPECT_EQ(ids, q.vertices);
  EXPECT_EQ(out.planes().size(), q.planes.size());
}

// Thin but solid: noise above tol across a plane. From 1e4 tol on, the vertex set is exact.
// Closer to tol, faces meet at angles where a vertex sticks out of its neighbours' planes by
// about tol: such vertices may be merged away, so ours is a subset of qhull's whose hull every
// dropped vertex is within a few tol of (merged faces are planar to about 2 tol; measured
// <= 2.03 tol here). Our planes still contain every point (checked above).
TEST(Hull3dVsQhull, NearlyCoplanarNoise) {
  const Vec3 n = Vec3(0.2, 0.5, 1.0).normalized();
  const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  Hull3dScratch scratch(1000);
  Out out;
  for (double amplitude : {1e-7, 1e-6, 1e-5, 1e-4, 1e-3}) {
    SCOPED_TRACE(testing::Message() << "amplitude " << amplitude);
    std::mt19937 rng(6);
    std::uniform_real_distribution<double> r(-1.0, 1.0);
    Cloud pts;
    for (int i = 0; i < 1000; ++i)
      pts.push_back(r(rng) * u + r(rng) * w + amplitude * r(rng) * n);
    ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kOk);
    for (const Vec3& p : pts)
      EXPECT_TRUE(out.contains(p, 1e-9));
    const QhullResult q = qhull3(pts);
    ASSERT_TRUE(q.ok);
    const std::vector<int> ids = vertex_ids(pts, out);
    Cloud ours(out.vertices().begin(), out.vertices().end());
    const QhullResult qo = qhull3(ours);
    ASSERT_TRUE(qo.ok);
    if (amplitude >= 1e-5) {
      EXPECT_EQ(ids, q.vertices);
      EXPECT_NEAR(qo.volume, q.volume, 1e-12);
      continue;
    }
    EXPECT_TRUE(std::includes(q.vertices.begin(), q.vertices.end(), ids.begin(), ids.end()));
    for (int id : q.vertices) {
      if (std::binary_search(ids.begin(), ids.end(), id)) continue;
      double out_by = -1.0;
      for (const Plane& pl : qo.planes) {
        out_by = std::max(out_by, pl.signed_distance(pts[static_cast<std::size_t>(id)]));
      }
      EXPECT_LE(out_by, 3e-9) << "dropped vertex " << id;
    }
  }
}

// Flat sets: qhull in 2D on the plane coordinates of the construction is the oracle.
TEST(Hull3dVsQhull, CoplanarCloudsAgainst2dQhull) {
  Hull3dScratch scratch(500);
  Out out;
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::normal_distribution<double> g;
    const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
    const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
    const Vec3 o(g(rng), g(rng), g(rng));
    Cloud pts;
    std::vector<double> st;
    for (int i = 0; i < 500; ++i) {
      const double s = seed % 2 ? g(rng) : std::round(8 * g(rng)) / 8;  // grid: collinear sets
      const double t = seed % 2 ? g(rng) : std::round(8 * g(rng)) / 8;
      pts.push_back(o + s * u + t * w);
      st.insert(st.end(), {s, t});
    }
    ASSERT_EQ(hull3d(pts, scratch, out), HullStatus::kDegenerate);
    const QhullResult q = run_qhull(st, 2);
    ASSERT_TRUE(q.ok);
    // Duplicates (grid) have several indices: compare positions.
    std::vector<int> q_first;
    for (int id : q.vertices) {
      const Vec3& p = pts[static_cast<std::size_t>(id)];
      q_first.push_back(static_cast<int>(std::find(pts.begin(), pts.end(), p) - pts.begin()));
    }
    std::vector<int> ours;
    for (const Vec3& v : out.vertices()) {
      ours.push_back(static_cast<int>(std::find(pts.begin(), pts.end(), v) - pts.begin()));
    }
    std::sort(q_first.begin(), q_first.end());
    std::sort(ours.begin(), ours.end());
    q_first.erase(std::unique(q_first.begin(), q_first.end()), q_first.end());
    EXPECT_EQ(ours, q_first) << "seed " << seed;
    EXPECT_EQ(out.planes().size(), out.vertices().size() + 2);
    // Our polygon's area, from our vertices in the same plane coordinates.
    std::vector<double> ours_st;
    for (const Vec3& v : out.vertices())
      ours_st.insert(ours_st.end(), {u.dot(v - o), w.dot(v - o)});
    EXPECT_NEAR(run_qhull(ours_st, 2).volume, q.volume, 1e-9);
    for (const Vec3& p : pts)
      EXPECT_TRUE(out.contains(p, 1e-9));
    EXPECT_FALSE(out.contains(o + 1e-6 * n, 1e-9));
  }
}

// hull2d against cv::convexHull: same corners in the same (counter-clockwise) cyclic order.
TEST(Hull2dVsOpenCv, RandomPixelSets) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const int range = trial % 3 == 0 ? 10 : (trial % 3 == 1 ? 160 : 100000);
    std::uniform_int_distribution<int> c(-range, range);
    const std::size_t n = 3 + static_cast<std::size_t>(trial) % 500;
    std::vector<Pixel> pts(n);
    std::vector<cv::Point> cv_pts;
    for (Pixel& p : pts) {
      p = {c(rng), c(rng)};
      cv_pts.emplace_back(p.x, p.y);
    }
    std::vector<Pixel> out(n + 1);
    out.resize(hull2d(pts, out));
    std::vector<cv::Point> cv_hull;
    cv::convexHull(cv_pts, cv_hull, /*clockwise=*/false, /*returnPoints=*/true);
    ASSERT_EQ(out.size(), cv_hull.size()) << "trial " << trial;
    if (out.size() < 3) continue;  // OpenCV's order for degenerate sets is unspecified
    // OpenCV's counter-clockwise is with y up, as ours: rotate to our first corner and compare.
    const auto start = std::find(cv_hull.begin(), cv_hull.end(), cv::Point(out[0].x, out[0].y));
    ASSERT_NE(start, cv_hull.end());
    std::rotate(cv_hull.begin(), start, cv_hull.end());
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i].x, cv_hull[i].x) << "trial " << trial << " corner " << i;
      EXPECT_EQ(out[i].y, cv_hull[i].y) << "trial " << trial << " corner " << i;
    }
  }
}

}  // namespace
}  // namespace vigil::geo
