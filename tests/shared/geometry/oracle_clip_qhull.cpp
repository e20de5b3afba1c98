// Oracle test of polytope clipping against qhull (libqhull_r C API): intersection volume, vertices
// and planes against qhull's half-space intersection ('H' with an interior point, then the hull
// of the intersection points with its volume, 'FA'); emptiness against qhull's hull of the
// Minkowski difference A - B (A and B intersect iff it contains the origin). Test polytopes are
// qhull hulls of random points (vertices and facet planes), independent of our hull3d.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "shared/geometry/clip.hpp"
#include "tests/shared/geometry/qhull_test_util.hpp"

namespace vigil::geo {
namespace {

using Poly = FixedPolytope<512, 256>;

using testutil::QhullRun;

// What qhull says about a point set's hull.
struct QHull {
  bool ok = false;
  std::vector<Vec3> vertices;
  std::vector<Plane> planes;       // facets (coplanar ones merged by qhull's default 'C-0')
  std::vector<double> facet_area;  // per plane
  double volume = 0.0;
};

QHull qhull_hull(const std::vector<Vec3>& points) {
  const testutil::QhullHull q = testutil::qhull_hull(testutil::qhull_coords(points), 3, "qhull FA");
  QHull h{q.ok, {}, q.planes, q.facet_area, q.volume};
  for (const int id : q.vertex_ids)
    h.vertices.push_back(points[static_cast<std::size_t>(id)]);
  return h;
}

// Vertices of {x : planes} by qhull's half-space intersection around an interior point.
bool qhull_halfspace_vertices(const std::vector<Plane>& planes, const Vec3& interior,
                              std::vector<Vec3>& out) {
  std::vector<coordT> coords;
  for (const Plane& p : planes) {
    coords.insert(coords.end(), {p.normal.x(), p.normal.y(), p.normal.z(), -p.offset});
  }
  char options[128];
  std::snprintf(options, sizeof options, "qhull H%.17g,%.17g,%.17g", interior.x(), interior.y(),
                interior.z());
  QhullRun run;
  if (qh_new_qhull(&run.qh, 4, static_cast<int>(planes.size()), coords.data(), False, options,
                   nullptr, stderr) != 0) {
    return false;
  }
  qhT* qh = &run.qh;
  facetT* facet = nullptr;
  out.clear();
  // Each facet of the dual hull is a vertex of the intersection (as qhull's 'Fp' prints it).
  FORALLfacets {
    if (!(facet->offset < -qh->MINdenom)) return false;  // unbounded: cannot happen here
    Vec3 v;
    for (int k = 0; k < 3; ++k)
      v[k] = facet->normal[k] / -facet->offset + qh->feasible_point[k];
    out.push_back(v);
  }
  return true;
}

// Signed separation of A and B: > 0 disjoint (distance), < 0 overlapping (minus the penetration
// depth), from qhull's hull of the Minkowski difference {a - b}.
double minkowski_separation(const Poly& a, const Poly& b) {
  std::vector<Vec3> diff;
  for (const Vec3& p : a.vertices()) {
    for (const Vec3& q : b.vertices())
      diff.push_back(p - q);
  }
  const QHull h = qhull_hull(diff);
  EXPECT_TRUE(h.ok);
  double sep = -std::numeric_limits<double>::infinity();
  for (const Plane& p : h.planes)
    sep = std::max(sep, -p.offset);  // signed distance of origin
  return sep;
}

// Depth of x in the polytope of `planes` (n, offset as 4 plain doubles each: fast in Debug too):
// distance to the nearest face plane, < 0 outside. Stops early once below `floor` (the caller
// only wants points deeper than that).
double depth(const std::vector<double>& planes, const Vec3& x, double floor) {
  double d = std::numeric_limits<double>::infinity();
  const double x0 = x.x(), x1 = x.y(), x2 = x.z();
  for (std::size_t i = 0; i + 3 < planes.size(); i += 4) {
    d = std::min(d, planes[i + 3] - (planes[i] * x0 + planes[i + 1] * x1 + planes[i + 2] * x2));
    if (d <= floor) break;
  }
  return d;
}

std::vector<double> flat_planes(const Poly& p) {
  std::vector<double> out;
  for (const Plane& q : p.planes()) {
    out.insert(out.end(), {q.normal.x(), q.normal.y(), q.normal.z(), q.offset});
  }
  return out;
}

struct Generator {
  std::mt19937_64 rng;
  explicit Generator(std::uint64_t seed) : rng(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  Vec3 unit() {
    std::normal_distribution<double> g;
    return Vec3(g(rng), g(rng), g(rng)).normalized();
  }

  // qhull hull of 4..40 random points (in a ball, on a sphere, or in a flat ellipsoid) of size
  // `scale` around `centre`, as vertices and facet planes.
  Poly polytope(const Vec3& centre, double scale) {
    const int n = std::uniform_int_distribution<int>(4, 40)(rng);
    const int kind = std::uniform_int_distribution<int>(0, 2)(rng);
    const Vec3 stretch =
        kind == 2 ? Vec3(1.0, uniform(0.3, 1.0), uniform(0.05, 0.3)) : Vec3(1, 1, 1);
    const Mat3 r = Eigen::AngleAxisd(uniform(0, M_PI), unit()).toRotationMatrix();
    std::vector<Vec3> pts;
    for (int i = 0; i < n; ++i) {
      const double radius = kind == 1 ? 1.0 : std::cbrt(uniform(0, 1));
      pts.push_back(centre + scale * (r * unit().cwiseProduct(stretch)) * radius);
    }
    const QHull h = qhull_hull(pts);
    EXPECT_TRUE(h.ok);
    Poly p;
    for (const Vec3& v : h.vertices)
      EXPECT_TRUE(p.push_vertex(v));
    for (const Plane& q : h.planes)
      EXPECT_TRUE(p.push_plane(q));
    return p;
  }
};

// The deepest of many random points of the bounding box overlap, as qhull's interior point.
Vec3 interior_point(const Poly& a, const Poly& b, Generator& g, double& best) {
  const Aabb ba = a.bounds();
  const Aabb bb = b.bounds();
  const Vec3 lo = ba.min.cwiseMax(bb.min);
  const Vec3 hi = ba.max.cwiseMin(bb.max);
  best = -std::numeric_limits<double>::infinity();
  Vec3 best_x = lo;
  if (((hi - lo).array() <= 0).any()) return best_x;
  const std::vector<double> pa = flat_planes(a);
  const std::vector<double> pb = flat_planes(b);
  const auto consider = [&](const Vec3& x) {
    const double d = std::min(depth(pa, x, best), depth(pb, x, best));
    if (d > best) {
      best = d;
      best_x = x;
    }
  };
  for (int i = 0; i < 200; ++i) {
    consider(Vec3(g.uniform(lo.x(), hi.x()), g.uniform(lo.y(), hi.y()), g.uniform(lo.z(), hi.z())));
  }
  // Then a shrinking random search around the best point.
  double step = 0.25 * (hi - lo).maxCoeff();
  for (int round = 0; round < 10; ++round, step *= 0.6) {
    const Vec3 centre = best_x;
    for (int i = 0; i < 25; ++i)
      consider(centre + step * g.unit());
  }
  return best_x;
}

double nearest(const Vec3& v, const std::vector<Vec3>& set) {
  double d = std::numeric_limits<double>::infinity();
  for (const Vec3& w : set)
    d = std::min(d, (v - w).norm());
  return d;
}

// Largest deviations seen (printed: how much margin the tolerances have).
double g_worst_volume = 0.0;
double g_worst_vertex = 0.0;

// Compares our a ∩ b with qhull's.
void compare_with_qhull(const Poly& ours, const std::vector<Plane>& halfspaces,
                        const Vec3& interior, const std::string& what) {
  std::vector<Vec3> hpts;
  ASSERT_TRUE(qhull_halfspace_vertices(halfspaces, interior, hpts)) << what;
  const QHull ref = qhull_hull(hpts);
  ASSERT_TRUE(ref.ok) << what;
  // Volume: relative error 1e-9.
  const double vol = volume(ours);
  EXPECT_NEAR(vol, ref.volume, 1e-9 * ref.volume) << what;
  g_worst_volume = std::max(g_worst_volume, std::abs(vol - ref.volume) / ref.volume);
  // Vertices: the same set (each of ours is a qhull vertex and vice versa), ours welded. A corner
  // of three nearly parallel planes is ill-conditioned: there residuals of 1e-13 m move it by up
  // to ~1e-8 m (seen at 100 m from the origin), so vertices match within 1e-7 m.
  const double eps = 1e-7;
  const std::vector<Vec3> mine(ours.vertices().begin(), ours.vertices().end());
  // (Aggregates first, one EXPECT each: gtest assertions in inner loops are slow in Debug.)
  double worst_ours = 0.0, worst_ref = 0.0, closest_pair = std::numeric_limits<double>::infinity();
  for (const Vec3& v : mine)
    worst_ours = std::max(worst_ours, nearest(v, ref.vertices));
  for (const Vec3& v : ref.vertices)
    worst_ref = std::max(worst_ref, nearest(v, mine));
  for (std::size_t i = 0; i < mine.size(); ++i) {
    for (std::size_t j = i + 1; j < mine.size(); ++j) {
      closest_pair = std::min(closest_pair, (mine[i] - mine[j]).norm());
    }
  }
  g_worst_vertex = std::max(g_worst_vertex, worst_ours);
  EXPECT_LE(worst_ours, eps) << what << ": a vertex of ours is no vertex of qhull's";
  EXPECT_LE(worst_ref, eps) << what << ": a vertex of qhull's is missing";
  EXPECT_GT(closest_pair, 1e-9) << what << ": duplicate vertex";
  // Planes: each of ours bounds a face (3 of qhull's vertices on it, none outside); each facet of
  // qhull's result with an area is one of ours.
  double outside = -std::numeric_limits<double>::infinity();
  int fewest_on = std::numeric_limits<int>::max();
  for (const Plane& p : ours.planes()) {
    int on = 0;
    for (const Vec3& v : ref.vertices) {
      const double d = p.signed_distance(v);
      outside = std::max(outside, d);
      on += std::abs(d) <= eps;
    }
    fewest_on = std::min(fewest_on, on);
  }
  EXPECT_LE(outside, eps) << what << ": a plane of ours cuts qhull's result";
  EXPECT_GE(fewest_on, 3) << what << ": a plane of ours bounds no face (redundant)";
  int missing = 0;
  for (std::size_t f = 0; f < ref.planes.size(); ++f) {
    if (ref.facet_area[f] < 1e-6) continue;  // sliver facets have ill-defined normals
    bool found = false;
    for (const Plane& p : ours.planes()) {
      found = found || ((p.normal - ref.planes[f].normal).norm() < 1e-6 &&
                        std::abs(p.offset - ref.planes[f].offset) < 1e-7);
    }
    missing += !found;
  }
  EXPECT_EQ(missing, 0) << what << ": facets of qhull's result that are none of our planes";
}

TEST(ClipOracle, RandomPairsMatchQhullHalfspaceIntersection) {
  Generator g(2024);
  ClipScratch scratch(512, 256);
  Poly out;
  int compared = 0, thin = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double scale = g.uniform(0.2, 1.5);
    // Some pairs far from the origin (precision), most near it; centres overlap often.
    const Vec3 base = trial % 5 == 0 ? Vec3(100.0, -50.0, 20.0) : Vec3::Zero();
    const Poly a = g.polytope(base, scale);
    const Poly b = g.polytope(base + g.unit() * g.uniform(0.0, 1.2) * scale, g.uniform(0.2, 1.5));
    const std::string what = "trial " + std::to_string(trial);
    const ClipStatus st = intersect_polytopes(a, b, scratch, out);
    ASSERT_TRUE(st == ClipStatus::kNonEmpty || st == ClipStatus::kEmpty) << what;
    const double sep = minkowski_separation(a, b);
    if (sep > 1e-6) {
      EXPECT_EQ(st, ClipStatus::kEmpty) << what << " sep " << sep;
      continue;
    }
    if (sep < -1e-6) {
      EXPECT_EQ(st, ClipStatus::kNonEmpty) << what << " sep " << sep;
    }
    double best = 0.0;
    const Vec3 x = interior_point(a, b, g, best);
    if (best < 1e-3 * scale || st != ClipStatus::kNonEmpty) {
      ++thin;  // too thin for qhull's 'H' to be reliable: emptiness checked above only
      continue;
    }
    std::vector<Plane> halfspaces(a.planes().begin(), a.planes().end());
    halfspaces.insert(halfspaces.end(), b.planes().begin(), b.planes().end());
    compare_with_qhull(out, halfspaces, x, what);
    ++compared;
    if (::testing::Test::HasFailure()) break;  // one report is enough
  }
  EXPECT_GT(compared, 700);  // of 1000: most pairs overlap
  std::printf(
      "compared %d pairs with qhull, %d too thin or empty; worst relative volume error %.2g,"
      " worst vertex distance %.2g m\n",
      compared, thin, g_worst_volume, g_worst_vertex);
}

TEST(ClipOracle, DisjointPairsAreEmpty) {
  // Pairs separated by a plane by construction (gap from 1 um to 0.5 m), checked with qhull's
  // Minkowski difference as well.
  Generator g(77);
  ClipScratch scratch(512, 256);
  Poly out;
  for (int trial = 0; trial < 1000; ++trial) {
    const Poly a = g.polytope(Vec3::Zero(), g.uniform(0.2, 1.5));
    Poly b = g.polytope(Vec3::Zero(), g.uniform(0.2, 1.5));
    const Vec3 d = g.unit();
    double amax = -1e300, bmin = 1e300;
    for (const Vec3& v : a.vertices())
      amax = std::max(amax, d.dot(v));
    for (const Vec3& v : b.vertices())
      bmin = std::min(bmin, d.dot(v));
    const double gap = trial % 4 == 0 ? 1e-6 : g.uniform(1e-3, 0.5);
    const Vec3 shift = (amax - bmin + gap) * d;
    Poly moved;
    for (const Vec3& v : b.vertices())
      moved.push_vertex(v + shift);
    for (const Plane& p : b.planes())
      moved.push_plane({p.normal, p.offset + p.normal.dot(shift)});
    const std::string what = "trial " + std::to_string(trial);
    EXPECT_GT(minkowski_separation(a, moved), 0.5 * gap) << what;
    EXPECT_EQ(intersect_polytopes(a, moved, scratch, out), ClipStatus::kEmpty) << what;
    EXPECT_EQ(intersect_polytopes(moved, a, scratch, out), ClipStatus::kEmpty) << what;
    EXPECT_TRUE(out.empty());
  }
}

TEST(ClipOracle, PlanesToVerticesMatchQhull) {
  // Random H-reps: planes tangent to a random ellipsoid around c (so c is interior), some
  // unbounded; the bound's planes are given to qhull as well.
  Generator g(5);
  ClipScratch scratch(512, 256);
  Poly out;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 c(g.uniform(-2, 2), g.uniform(-2, 2), g.uniform(-2, 2));
    const Vec3 axes(g.uniform(0.3, 2), g.uniform(0.3, 2), g.uniform(0.3, 2));
    const int n = std::uniform_int_distribution<int>(1, 60)(g.rng);
    std::vector<Plane> planes;
    for (int i = 0; i < n; ++i) {
      Vec3 u = g.unit();
      if (trial % 3 == 0) u.z() = std::abs(u.z());  // a half-sphere of normals: unbounded
      const Vec3 normal = u.cwiseQuotient(axes).normalized();
      const Vec3 touch = c + axes.cwiseProduct(u);  // point of the ellipsoid with that normal
      planes.push_back({normal, normal.dot(touch)});
    }
    Aabb bound;
    bound.min = c - Vec3::Constant(3.0);
    bound.max = c + Vec3::Constant(2.5);
    const std::string what = "trial " + std::to_string(trial);
    ASSERT_EQ(polytope_from_planes(planes, bound, scratch, out), ClipStatus::kNonEmpty) << what;
    std::vector<Plane> halfspaces = planes;
    for (int axis = 0; axis < 3; ++axis) {
      halfspaces.push_back({Vec3::Unit(axis), bound.max[axis]});
      halfspaces.push_back({-Vec3::Unit(axis), -bound.min[axis]});
    }
    compare_with_qhull(out, halfspaces, c, what);
    if (::testing::Test::HasFailure()) break;
  }
}

}  // namespace
}  // namespace vigil::geo
