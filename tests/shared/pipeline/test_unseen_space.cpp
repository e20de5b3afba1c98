// The unseen space outside a camera's view volume, on random points of the monitored box:
//  - partition: a point is in some piece iff it is not in the view volume polytope, and in at
//    most one piece (the pieces are disjoint); their volumes add up to the box minus the view
//    volume;
//  - safety, against the camera model itself (project(), in_image(), near/far, range limit):
//    every point the camera cannot see is in a piece;
//  - usefulness: a point the camera sees well inside its image (1 px from the pixel-centre
//    rectangle; 3 px with the distorted lens, whose view volume is inscribed) is in no piece.
// For the demo's cameras, a distorted one, one outside the box looking away, and a broken one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/clip.hpp"
#include "shared/pipeline/unseen_space.hpp"

namespace vigil::pipeline {
namespace {

using geo::Vec2;
using geo::Vec3;

const geo::Aabb kBox{Vec3(-2, -2, 0), Vec3(2, 2, 3)};

struct Case {
  std::string name;
  cam::CameraModel camera;
  double inner_margin_px = 1.0;
};

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back({"pmd1", cam::pmd_vision_19k(cam::look_at({1.85, 1.85, 2.85}, {0, 0, 0.8}))});
  c.push_back({"pmd2", cam::pmd_vision_19k(cam::look_at({-1.85, -1.85, 2.85}, {0, 0, 0.8}))});
  c.push_back({"col1", cam::colour_firewire(cam::look_at({1.85, -1.85, 2.85}, {0, 0, 0.8}))});
  c.push_back({"col2", cam::colour_firewire(cam::look_at({-1.85, 1.85, 2.85}, {0, 0, 0.8}))});
  Case d{"distorted", cam::pmd_vision_19k(cam::look_at({0, -1.9, 2.9}, {0, 0.5, 0.5})), 3.0};
  d.camera.intrinsics.k1 = -0.25;
  d.camera.intrinsics.k2 = 0.08;
  d.camera.intrinsics.p1 = 0.002;
  d.camera.intrinsics.p2 = -0.001;
  c.push_back(d);
  c.push_back({"looking away", cam::pmd_vision_19k(cam::look_at({5, 0, 1.5}, {9, 0, 1.5}))});
  Case near{"short far plane", cam::colour_firewire(cam::look_at({0, 0, 2.9}, {0, 0, 0}))};
  near.camera.far_m = 1.5;  // the floor is beyond it: a far piece
  c.push_back(near);
  return c;
}

// What the camera model says about p: seen (inside its depth of view and range, projecting onto
// the sensor area), and seen with margin (well inside: the view volume must contain it).
struct Truth {
  bool seen = false;
  bool well_seen = false;
};
Truth truth(const cam::CameraModel& c, const Vec3& p, double margin_px) {
  Truth t;
  const Vec3 pc = c.camera_to_world.inverse() * p;
  const double range = pc.norm();
  const std::optional<Vec2> px = c.project(p);
  if (!px || pc.z() < c.near_m || pc.z() > c.far_m || range > c.max_range_m) return t;
  t.seen = c.in_image(*px);
  const double m = margin_px;
  t.well_seen = px->x() >= m && px->y() >= m && px->x() <= c.intrinsics.width - 1 - m &&
                px->y() <= c.intrinsics.height - 1 - m && pc.z() > c.near_m + 0.01 &&
                pc.z() < c.far_m - 0.01 && range < c.max_range_m / std::sqrt(1.0 + 0.5) - 0.01;
  return t;
}

// Distance from p to the nearest plane of any of the polytopes (to skip points on boundaries).
double boundary_distance(const Vec3& p, std::span<const geo::Plane> planes) {
  double d = std::numeric_limits<double>::infinity();
  for (const geo::Plane& pl : planes)
    d = std::min(d, std::abs(pl.signed_distance(p)));
  return d;
}

TEST(UnseenSpace, PartitionsTheBoxOutsideTheViewVolumeAndCoversWhatTheCameraCannotSee) {
  for (const Case& k : cases()) {
    SCOPED_TRACE(k.name);
    const UnseenSpace unseen(k.camera, kBox);
    EXPECT_TRUE(unseen.exact());
    ASSERT_FALSE(unseen.view_volume().empty());
    ASSERT_GE(unseen.pieces().size(), 1u);
    ASSERT_LE(unseen.pieces().size(), kMaxUnseenPieces);
    for (const geo::Polytope* p : unseen.pieces()) {
      EXPECT_FALSE(p->empty());
      for (const Vec3& v : p->vertices())  // inside the box
        EXPECT_TRUE(kBox.contains(v) ||
                    (v - v.cwiseMax(kBox.min).cwiseMin(kBox.max)).norm() < 1e-9);
    }
    std::vector<geo::Plane> planes(unseen.view_volume().planes().begin(),
                                   unseen.view_volume().planes().end());
    for (int a = 0; a < 3; ++a) {
      Vec3 n = Vec3::Zero();
      n[a] = 1.0;
      planes.push_back({n, kBox.max[a]});
      planes.push_back({-n, -kBox.min[a]});
    }
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int unseen_points = 0, seen_points = 0, well_seen = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 p = kBox.min + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(kBox.size());
      if (boundary_distance(p, planes) < 1e-7) continue;
      int in_pieces = 0;
      for (const geo::Polytope* piece : unseen.pieces())
        in_pieces += piece->contains(p, 0.0) ? 1 : 0;
      const bool in_view = unseen.view_volume().contains(p, 0.0);
      EXPECT_EQ(in_pieces, in_view ? 0 : 1) << p.transpose();
      EXPECT_EQ(unseen.contains(p), !in_view);
      const Truth t = truth(k.camera, p, k.inner_margin_px);
      if (!t.seen) {
        EXPECT_EQ(in_pieces, 1) << "unseen point missed " << p.transpose();
      }
      if (t.well_seen) {
        EXPECT_EQ(in_pieces, 0) << "seen point counted unseen " << p.transpose();
      }
      unseen_points += t.seen ? 0 : 1;
      seen_points += t.seen ? 1 : 0;
      well_seen += t.well_seen ? 1 : 0;
    }
    EXPECT_GT(unseen_points, 0);
    if (k.name != "looking away") {
      EXPECT_GT(well_seen, 1000);
    }

    // Volumes: pieces + (box ∩ view volume) = box.
    geo::FixedPolytope<8, 6> box;
    box.set_aabb(kBox);
    geo::ClipScratch scratch(64, 32);
    geo::FixedPolytope<32, 16> seen_part;
    const geo::ClipStatus st =
        geo::intersect_polytopes(box, unseen.view_volume(), scratch, seen_part);
    double total = st == geo::ClipStatus::kNonEmpty ? geo::volume(seen_part) : 0.0;
    for (const geo::Polytope* piece : unseen.pieces())
      total += geo::volume(*piece);
    EXPECT_NEAR(total, 48.0, 1e-6);
    std::printf("%s: %zu pieces, seen part of the box %.2f m^3 of 48\n", k.name.c_str(),
                unseen.pieces().size(),
                st == geo::ClipStatus::kNonEmpty ? geo::volume(seen_part) : 0.0);
  }
}

TEST(UnseenSpace, ACameraThatSeesNothingLeavesTheWholeBoxUnseen) {
  cam::CameraModel c = cam::pmd_vision_19k(cam::look_at({0, 0, 2.9}, {0, 0, 0}));
  c.near_m = 0.0;  // invalid: the view volume is empty
  const UnseenSpace unseen(c, kBox);
  ASSERT_EQ(unseen.pieces().size(), 1u);
  EXPECT_TRUE(unseen.contains(Vec3(0, 0, 1)));
  EXPECT_TRUE(unseen.contains(kBox.min));
  EXPECT_NEAR(geo::volume(*unseen.pieces()[0]), 48.0, 1e-9);
  EXPECT_THROW(UnseenSpace(c, geo::Aabb{}), std::invalid_argument);
}

}  // namespace
}  // namespace vigil::pipeline
