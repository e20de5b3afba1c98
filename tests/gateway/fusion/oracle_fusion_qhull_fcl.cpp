// Oracle test of the fusion on rotated boxes, whose intersections have no closed form: the fused
// robot-shadow volume against qhull's half-space intersection (its hull's volume), the fused
// distance against FCL's distance between the robot sphere and the convex hull of qhull's
// intersection vertices (FCL Convex over qhull's triangulation). Neither oracle uses our clipping.
#include <gtest/gtest.h>

#include <fcl/fcl.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "gateway/fusion/fusion.hpp"
#include "tests/gateway/fusion/fusion_test_util.hpp"
#include "tests/shared/geometry/qhull_test_util.hpp"

namespace vigil::fusion {
namespace {

using geo::Plane;
using geo::Vec3;

struct RotatedBox {
  std::vector<Plane> planes;
  test::BoxPoly poly;
};

void make_box(const Vec3& c, const geo::Mat3& r, const Vec3& h, RotatedBox& b) {
  b.poly.clear();
  for (int i = 0; i < 8; ++i) {
    const Vec3 s((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    b.poly.push_vertex(c + r * s);
  }
  b.planes.clear();
  for (int k = 0; k < 3; ++k) {
    for (const double sign : {1.0, -1.0}) {
      const Vec3 n = sign * r.col(k);
      b.planes.push_back({n, n.dot(c) + h[k]});
      b.poly.push_plane(b.planes.back());
    }
  }
}

// Vertices of {x : planes} around an interior point (qhull 'H').
bool halfspace_vertices(const std::vector<Plane>& planes, const Vec3& interior,
                        std::vector<Vec3>& out) {
  std::vector<coordT> coords;
  for (const Plane& p : planes)
    coords.insert(coords.end(), {p.normal.x(), p.normal.y(), p.normal.z(), -p.offset});
  char options[128];
  std::snprintf(options, sizeof options, "qhull H%.17g,%.17g,%.17g", interior.x(), interior.y(),
                interior.z());
  geo::testutil::QhullRun run;
  if (qh_new_qhull(&run.qh, 4, static_cast<int>(planes.size()), coords.data(), False, options,
                   nullptr, stderr) != 0)
    return false;
  qhT* qh = &run.qh;
  facetT* facet = nullptr;
  out.clear();
  FORALLfacets {
    if (!(facet->offset < -qh->MINdenom)) return false;
    Vec3 v;
    for (int k = 0; k < 3; ++k)
      v[k] = facet->normal[k] / -facet->offset + qh->feasible_point[k];
    out.push_back(v);
  }
  return true;
}

double fcl_sphere_hull_distance(const Vec3& c, double radius, const std::vector<Vec3>& points) {
  const geo::testutil::TriangulatedHull h = geo::testutil::qhull_triangulated(points);
  EXPECT_TRUE(h.ok);
  auto vertices = std::make_shared<std::vector<Vec3>>();
  std::vector<int> index_of(points.size(), -1);
  for (const int id : h.vertex_ids) {
    index_of[static_cast<std::size_t>(id)] = static_cast<int>(vertices->size());
    vertices->push_back(points[static_cast<std::size_t>(id)]);
  }
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& t : h.triangles) {
    faces->insert(faces->end(), {3, index_of[static_cast<std::size_t>(t[0])],
                                 index_of[static_cast<std::size_t>(t[1])],
                                 index_of[static_cast<std::size_t>(t[2])]});
  }
  fcl::Convexd convex(vertices, static_cast<int>(h.triangles.size()), faces);
  fcl::Sphered sphere(radius);
  fcl::Transform3d at = fcl::Transform3d::Identity();
  at.translation() = c;
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-9;
  fcl::DistanceResultd result;
  fcl::distance(&convex, fcl::Transform3d::Identity(), &sphere, at, request, result);
  return std::max(0.0, result.min_distance);
}

geo::Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

TEST(FusionOracle, RotatedBoxesAgainstQhullAndFcl) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1), half(0.3, 0.8), off(-0.2, 0.2);
  const FusionConfig cfg = test::test_config();
  Fusion f(cfg);
  double worst_volume = 0, worst_distance = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Vec3 c0(u(rng), u(rng), 1.5 + 0.5 * u(rng));
    RotatedBox a, b;
    make_box(c0 + Vec3(off(rng), off(rng), off(rng)), random_rotation(rng),
             Vec3(half(rng), half(rng), half(rng)), a);
    make_box(c0 + Vec3(off(rng), off(rng), off(rng)), random_rotation(rng),
             Vec3(half(rng), half(rng), half(rng)), b);
    std::vector<Plane> all = a.planes;
    all.insert(all.end(), b.planes.begin(), b.planes.end());
    const geo::Aabb& m = cfg.monitored_volume;
    for (int k = 0; k < 3; ++k) {
      all.push_back({Vec3::Unit(k), m.max[k]});
      all.push_back({-Vec3::Unit(k), -m.min[k]});
    }
    std::vector<Vec3> meet;
    ASSERT_TRUE(halfspace_vertices(all, c0, meet)) << trial;
    const double qhull_volume =
        geo::testutil::qhull_hull(geo::testutil::qhull_coords(meet), 3, "qhull FA").volume;

    for (const bool shadow : {true, false}) {
      const PieceKind kind = shadow ? PieceKind::kRobotShadow : PieceKind::kUnknown;
      const Piece pa{&a.poly, kind, a.poly.bounds()}, pb{&b.poly, kind, b.poly.bounds()};
      CameraOccupancy occ[2];
      occ[0].camera_id = 1;
      occ[0].pieces = std::span<const Piece>(&pa, 1);
      occ[0].valid = true;
      occ[1] = occ[0];
      occ[1].camera_id = 2;
      occ[1].pieces = std::span<const Piece>(&pb, 1);
      // Shadow: the robot sits inside the intersection (attached). Unknown: 1.5 m away.
      Vec3 dir(u(rng), u(rng), u(rng));
      dir.normalize();
      const Vec3 robot = shadow ? c0 : c0 + 1.5 * dir;
      const pipeline::SafetyZone zone = test::sphere_zone(robot, 0.2);
      FusionInput in;
      in.occupancies = occ;
      in.zone = &zone;
      in.robot_speed_mps = 0;
      const FusionReport& r = f.run(in);
      if (shadow) {
        EXPECT_TRUE(std::isinf(r.distance)) << trial;
        EXPECT_NEAR(r.shadow_volume_m3, qhull_volume, 1e-9 + 1e-9 * qhull_volume) << trial;
        worst_volume = std::max(worst_volume, std::abs(r.shadow_volume_m3 - qhull_volume));
      } else {
        const double d = fcl_sphere_hull_distance(robot, 0.2, meet);
        EXPECT_NEAR(r.distance, d, 1e-6) << trial;
        worst_distance = std::max(worst_distance, std::abs(r.distance - d));
      }
    }
  }
  std::printf("rotated boxes: worst |volume - qhull| %.2e m3, worst |distance - FCL| %.2e m\n",
              worst_volume, worst_distance);
}

}  // namespace
}  // namespace vigil::fusion
