// Oracle test of the GJK distance against FCL 0.7 on random pairs of every shape kind. Test
// polytopes are qhull hulls of random points (faces for FCL's Convex, planes for membership
// checks).
#include <gtest/gtest.h>

#include <fcl/fcl.h>
#include <libqhull_r/qhull_ra.h>  // C API: libqhullcpp's headers do not compile as C++20
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "shared/geometry/distance.hpp"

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

  ShapeRef ref() const {
    switch (kind) {
      case 0:
        return &sphere;
      case 1:
        return &capsule;
      case 2:
        return &box;
      case 3:
        return &cylinder;
      default:
        return hull.get();
    }
  }
};

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 t = b - a;
  const double tt = t.squaredNorm();
  const double u = tt > 0.0 ? std::clamp((p - a).dot(t) / tt, 0.0, 1.0) : 0.0;
  return (p - (a + u * t)).norm();
}

// Membership with closed forms (and qhull's planes for hulls), independent of the code under test.
bool contains(const OracleShape& s, const Vec3& p, double tol) {
  switch (s.kind) {
    case 0:
      return (p - s.sphere.center).norm() <= s.sphere.radius + tol;
    case 1:
      return segment_distance(p, s.capsule.a, s.capsule.b) <= s.capsule.radius + tol;
    case 2:
      return ((s.box.pose.inverse() * p).cwiseAbs().array() <= s.box.half_extents.array() + tol)
          .all();
    case 3: {
      const Vec3 l = s.cylinder.pose.inverse() * p;
      return std::hypot(l.x(), l.y()) <= s.cylinder.radius + tol &&
             std::abs(l.z()) <= s.cylinder.half_height + tol;
    }
    default:
      return s.hull->contains(p, tol);
  }
}

// One qhull run (reentrant C API), freed on scope exit.
struct QhullRun {
  qhT qh;
  QhullRun() { qh_zero(&qh, stderr); }
  ~QhullRun() {
    qh_freeqhull(&qh, !qh_ALL);
    int curlong = 0;
    int totlong = 0;
    qh_memfreeshort(&qh, &curlong, &totlong);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;
};

class ShapeFactory {
 public:
  explicit ShapeFactory(unsigned seed) : gen_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(gen_); }
  Vec3 point(double r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
  Pose pose(double r) {
    std::normal_distribution<> g;
    Pose p = Pose::Identity();
    p.linear() = Eigen::Quaterniond(g(gen_), g(gen_), g(gen_), g(gen_)).normalized().matrix();
    p.translation() = point(r);
    return p;
  }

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
    const int n = std::uniform_int_distribution<>(4, 60)(gen_);
    const Pose frame = pose(kSpread);
    const Vec3 scale(uniform(0.05, 0.6), uniform(0.05, 0.6), uniform(0.05, 0.6));
    std::vector<double> coords;
    std::vector<Vec3> points;
    for (int i = 0; i < n; ++i) {
      const Vec3 p = frame * Vec3(point(1.0).cwiseProduct(scale));
      points.push_back(p);
      coords.insert(coords.end(), {p.x(), p.y(), p.z()});
    }
    QhullRun qh;
    char options[] = "qhull Qt";  // triangulated facets
    ASSERT_EQ(qh_new_qhull(&qh.qh, 3, n, coords.data(), False, options, nullptr, stderr), 0);
    std::vector<int> index_of(static_cast<std::size_t>(n), -1);
    auto vertices = std::make_shared<std::vector<Vec3>>();
    for (vertexT* v = qh.qh.vertex_list; v != nullptr && v->next != nullptr; v = v->next) {
      const auto id = static_cast<std::size_t>(qh_pointid(&qh.qh, v->point));
      index_of[id] = static_cast<int>(vertices->size());
      vertices->push_back(points[id]);
      ASSERT_TRUE(s.hull->push_vertex(points[id]));
    }
    auto faces = std::make_shared<std::vector<int>>();
    int face_count = 0;
    for (facetT* f = qh.qh.facet_list; f != nullptr && f->next != nullptr; f = f->next) {
      const Vec3 normal(f->normal[0], f->normal[1], f->normal[2]);
      ASSERT_TRUE(s.hull->push_plane({normal, -f->offset}));  // qhull: n.x + offset <= 0 inside
      ASSERT_EQ(qh_setsize(&qh.qh, f->vertices), 3);
      std::array<int, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        auto* v = static_cast<vertexT*>(SETelem_(f->vertices, k));
        tri[static_cast<std::size_t>(k)] =
            index_of[static_cast<std::size_t>(qh_pointid(&qh.qh, v->point))];
      }
      const auto& vs = *vertices;
      // FCL wants counter-clockwise faces seen from outside.
      if ((vs[tri[1]] - vs[tri[0]]).cross(vs[tri[2]] - vs[tri[0]]).dot(normal) < 0.0) {
        std::swap(tri[1], tri[2]);
      }
      faces->insert(faces->end(), {3, tri[0], tri[1], tri[2]});
      ++face_count;
    }
    s.fcl_geometry = std::make_shared<fcl::Convexd>(vertices, face_count, faces);
  }

  std::mt19937 gen_;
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
