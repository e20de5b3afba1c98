// Oracle test of the GJK distance against FCL 0.7 on random pairs of every shape kind. Test
// polytopes are qhull hulls of random points (faces for FCL's Convex, planes for membership
// checks).
#include <gtest/gtest.h>

#include <fcl/fcl.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <variant>
#include <vector>

#include "shared/geometry/distance.hpp"
#include "tests/shared/geometry/geometry_test_util.hpp"
#include "tests/shared/geometry/qhull_test_util.hpp"

namespace vigil::geo {
namespace {

using Hull = FixedPolytope<64, 128>;
constexpr const char* kKindName[] = {"sphere", "capsule", "box", "cylinder", "polytope"};
// Shapes are placed in [-kSpread, kSpread]^3: about a quarter of the pairs overlap.
constexpr double kSpread = 0.6;

struct OracleShape {
  int kind = 0;
  Sphere sphere;
  Capsule capsule;
  Box box;
  Cylinder cylinder;
  std::shared_ptr<Hull> hull = std::make_shared<Hull>();
  std::shared_ptr<fcl::CollisionGeometryd> fcl_geometry;
  fcl::Transform3d fcl_pose = fcl::Transform3d::Identity();

  ShapeRef ref() const { return testutil::shape_ref(kind, sphere, capsule, box, cylinder, *hull); }
};

// Membership with closed forms (and qhull's planes for hulls), independent of the code under test.
bool contains(const OracleShape& s, const Vec3& p, double tol) {
  return std::visit([&](auto* shape) { return testutil::contains(*shape, p, tol); }, s.ref());
}

class ShapeFactory : public testutil::RandomGeometry {
 public:
  using RandomGeometry::RandomGeometry;

  OracleShape make(int kind) {
    OracleShape s;
    s.kind = kind;
    switch (kind) {
      case 0:
        s.sphere = {point(kSpread), uniform(0.02, 0.5)};
        s.fcl_geometry = std::make_shared<fcl::Sphered>(s.sphere.radius);
        s.fcl_pose.translation() = s.sphere.center;
        break;
      case 1: {
        const Vec3 a = point(kSpread);
        const Vec3 axis = pose(0.0).linear().col(0);
        const double length = uniform(0.05, 1.0);
        s.capsule = {a, a + length * axis, uniform(0.02, 0.3)};
        // FCL's capsule is centred on its local z axis.
        s.fcl_geometry = std::make_shared<fcl::Capsuled>(s.capsule.radius, length);
        s.fcl_pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis).matrix();
        s.fcl_pose.translation() = 0.5 * (s.capsule.a + s.capsule.b);
        break;
      }
      case 2:
        s.box.pose = pose(kSpread);
        s.box.half_extents = {uniform(0.02, 0.5), uniform(0.02, 0.5), uniform(0.02, 0.5)};
        s.fcl_geometry = std::make_shared<fcl::Boxd>(2.0 * s.box.half_extents);
        s.fcl_pose = s.box.pose;
        break;
      case 3:
        s.cylinder.pose = pose(kSpread);
        s.cylinder.radius = uniform(0.02, 0.5);
        s.cylinder.half_height = uniform(0.02, 0.5);
        s.fcl_geometry =
            std::make_shared<fcl::Cylinderd>(s.cylinder.radius, 2.0 * s.cylinder.half_height);
        s.fcl_pose = s.cylinder.pose;
        break;
      default:
        make_hull(s);
        break;
    }
    return s;
  }

 private:
  // Hull of 4..60 random points in a random ellipsoid-ish cloud, by qhull.
  void make_hull(OracleShape& s) {
    const int n = std::uniform_int_distribution<>(4, 60)(engine());
    const Pose frame = pose(kSpread);
    const Vec3 scale(uniform(0.05, 0.6), uniform(0.05, 0.6), uniform(0.05, 0.6));
    std::vector<Vec3> points;
    for (int i = 0; i < n; ++i)
      points.push_back(frame * Vec3(point(1.0).cwiseProduct(scale)));
    const testutil::TriangulatedHull h = testutil::qhull_triangulated(points);
    ASSERT_TRUE(h.ok) << "qhull failed or gave a facet that is not a triangle";
    std::vector<int> index_of(static_cast<std::size_t>(n), -1);
    auto vertices = std::make_shared<std::vector<Vec3>>();
    for (const int id : h.vertex_ids) {
      const Vec3& p = points[static_cast<std::size_t>(id)];
      index_of[static_cast<std::size_t>(id)] = static_cast<int>(vertices->size());
      vertices->push_back(p);
      ASSERT_TRUE(s.hull->push_vertex(p));
    }
    auto faces = std::make_shared<std::vector<int>>();
    const int face_count = static_cast<int>(h.triangles.size());
    for (std::size_t f = 0; f < h.triangles.size(); ++f) {
      ASSERT_TRUE(s.hull->push_plane(h.planes[f]));
      const std::array<int, 3>& t = h.triangles[f];  // counter-clockwise from outside, for FCL
      faces->insert(faces->end(), {3, index_of[static_cast<std::size_t>(t[0])],
                                   index_of[static_cast<std::size_t>(t[1])],
                                   index_of[static_cast<std::size_t>(t[2])]});
    }
    s.fcl_geometry = std::make_shared<fcl::Convexd>(vertices, face_count, faces);
  }
};

// FCL's answer: distance (<= 0 when FCL finds the shapes in collision) and collision flag.
struct FclAnswer {
  double distance;
  bool collide;
};

FclAnswer ask_fcl(const OracleShape& a, const OracleShape& b, fcl::GJKSolverType solver,
                  double tolerance) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.gjk_solver_type = solver;
  request.distance_tolerance = tolerance;
  fcl::DistanceResultd result;
  fcl::distance(a.fcl_geometry.get(), a.fcl_pose, b.fcl_geometry.get(), b.fcl_pose, request,
                result);
  fcl::CollisionRequestd creq;
  creq.gjk_solver_type = solver;
  fcl::CollisionResultd cres;
  fcl::collide(a.fcl_geometry.get(), a.fcl_pose, b.fcl_geometry.get(), b.fcl_pose, creq, cres);
  return {result.min_distance, cres.isCollision()};
}

// FCL's accuracy: its libccd GJK stops when the distance changes by less than
// distance_tolerance between iterations, and on curved supports (FCL runs spheres and capsules as
// curved shapes) that leaves errors up to ~6e-4 m at the default 1e-6 (GST_INDEP: up to ~2e-3 m on
// box/polytope pairs). With GST_LIBCCD and 1e-12 it agrees with the closed forms FCL uses for
// sphere/capsule pairs to 1e-14 and with everything else to ~2e-8 m, well inside the 1e-6 m bound,
// so FCL is the oracle for every pair type here.
constexpr double kFclTolerance = 1e-12;
constexpr double kMaxError = 1e-6;      // metres, on separated pairs
constexpr double kBand = 1e-6;          // pairs closer than this may disagree on intersection
constexpr int kPairsPerKindPair = 420;  // x 25 ordered kind pairs = 10,500 pairs

struct Stats {
  int separated = 0;
  int intersecting = 0;
  double max_error = 0.0;
  int max_iterations = 0;
};

TEST(DistanceOracle, AgreesWithFclOnRandomPairs) {
  ShapeFactory factory(20240611);
  std::array<std::array<Stats, 5>, 5> stats{};
  int pairs = 0;
  for (int ka = 0; ka < 5; ++ka) {
    for (int kb = 0; kb < 5; ++kb) {
      Stats& st = stats[ka][kb];
      for (int i = 0; i < kPairsPerKindPair; ++i, ++pairs) {
        const OracleShape a = factory.make(ka);
        const OracleShape b = factory.make(kb);
        SCOPED_TRACE(testing::Message() << kKindName[ka] << " vs " << kKindName[kb] << " #" << i);
        const DistanceResult r = distance(a.ref(), b.ref());
        const bool ours_intersect = intersect(a.ref(), b.ref());
        const FclAnswer f = ask_fcl(a, b, fcl::GST_LIBCCD, kFclTolerance);
        st.max_iterations = std::max(st.max_iterations, r.iterations);

        // Witness points: on their shapes and as far apart as the distance says.
        ASSERT_TRUE(r.converged);
        EXPECT_TRUE(contains(a, r.point_a, 1e-9));
        EXPECT_TRUE(contains(b, r.point_b, 1e-9));
        EXPECT_NEAR((r.point_a - r.point_b).norm(), r.distance, 1e-12);

        const bool fcl_intersect = f.collide || f.distance <= 0.0;
        if (r.intersecting) {
          ++st.intersecting;
          EXPECT_LT(f.distance, kBand) << "ours: intersecting, FCL: separated";
        } else {
          ++st.separated;
          if (fcl_intersect) {
            EXPECT_LT(r.distance, kBand) << "FCL: intersecting, ours: " << r.distance;
          } else {
            const double error = std::abs(r.distance - f.distance);
            st.max_error = std::max(st.max_error, error);
            EXPECT_LE(error, kMaxError) << "ours " << r.distance << " FCL " << f.distance;
          }
        }
        if (std::min(std::abs(f.distance), r.distance) >= kBand || (r.intersecting && f.collide)) {
          EXPECT_EQ(ours_intersect, fcl_intersect) << "intersect() vs FCL, d = " << r.distance;
        }
      }
      EXPECT_GT(st.separated, kPairsPerKindPair / 4);
      EXPECT_GT(st.intersecting, kPairsPerKindPair / 20);
    }
  }
  EXPECT_GE(pairs, 10000);
  std::printf("%-9s %-9s %9s %9s %10s %6s\n", "a", "b", "separated", "overlap", "max |err|",
              "iters");
  for (int ka = 0; ka < 5; ++ka) {
    for (int kb = 0; kb < 5; ++kb) {
      const Stats& st = stats[ka][kb];
      std::printf("%-9s %-9s %9d %9d %10.2e %6d\n", kKindName[ka], kKindName[kb], st.separated,
                  st.intersecting, st.max_error, st.max_iterations);
    }
  }
}

}  // namespace
}  // namespace vigil::geo
