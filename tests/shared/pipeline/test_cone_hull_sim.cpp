// Issue 3's proof for A.d, on the simulated demo workcell (hal/sim/scenarios/demo.yaml; all four
// cameras, frames over the whole 20 s run): A.a + A.b + A.d as the camera runs them (detected
// objects; for depth cameras also the unseen regions, invalid rays grown by a pixel as
// unseen_mask.hpp explains, whose cones are whole cones), then against the simulator's exact
// geometry:
//  - every pixel whose truth id is an object and which lies inside a detected silhouette: the
//    exact hit of its centre ray on the object (raycast of the object's primitives) lies inside
//    the cone hull of one of the components whose silhouette contains the pixel; for the object's
//    border pixels also 8 sub-pixel rays of the footprint, where the object is what they see;
//  - points sampled on the objects' primitive surfaces and visible from the camera (no primitive
//    in front of them) whose pixel lies inside a detected silhouette: inside such a hull too.
// "Every true object surface point lies inside its detected hull." The depth cones start as the
// camera's do: at the object's minimum over its pixels of range - margin, the margin 5 sigma of
// the pixel's amplitude-given noise, at least PipelineSettings' default 5 cm (cone_hull.hpp).
// (With 5 cm alone, the rule before, every frame passed too: test_cone_margin_sim.cpp shows why
// and what the per-pixel margin adds.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "hal/sim/raycast.hpp"
#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/object_summary.hpp"
#include "shared/pipeline/unseen_mask.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline::test {
namespace {

using geo::Vec2;
using geo::Vec3;

const SurfaceMargin kSurfaceMargin{};  // PipelineSettings::surface_margin_m's default floor
constexpr int kMaxCorners = 64;
using Cone =
    geo::FixedPolytope<cone_vertex_capacity(kMaxCorners), cone_plane_capacity(kMaxCorners)>;

// Release: every PMD frame (200) and every third colour frame (200 of 600); aarch64 under qemu
// every tenth colour frame; Debug builds and sanitizers run the simulator 10-30x slower: the
// same checks on fewer frames (20 PMD, 6 colour).
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__) && !defined(__aarch64__)
constexpr int kDepthStep = 1;
constexpr int kColourStep = 3;
#elif defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
constexpr int kDepthStep = 1;
constexpr int kColourStep = 10;
#else
constexpr int kDepthStep = 10;
constexpr int kColourStep = 100;
#endif

struct Hull {
  const Component* component = nullptr;
  Cone cone;
};

struct Stats {
  long object_pixels = 0;   // pixels seeing an object
  long checked_pixels = 0;  // of which inside a silhouette: centre ray checked
  long checked_subrays = 0;
  long checked_surface = 0;  // visible surface samples inside a silhouette
  long failures = 0;
  long bad_cones = 0;
};

Stats run_camera(std::size_t index, int step) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const sim::Scenario& sc = world.scenario();
  SimCamera cam(world, index);
  const cam::CameraModel& model = world.cameras()[index];
  const int w = cam.width(), h = cam.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const bool depth = cam.depth();

  std::unique_ptr<DepthSegmenter> dseg;
  std::unique_ptr<ColourSegmenter> cseg;
  if (depth)
    dseg = std::make_unique<DepthSegmenter>(learn_depth(cam, sc.seed), DepthSegmentParams{});
  else
    cseg = std::make_unique<ColourSegmenter>(learn_colour(cam, sc.seed), ColourSegmentParams{});
  Labeller detected({w, h, 32, w * h, kMaxCorners});
  Labeller invalid({w, h, 16, w * h, kMaxCorners});
  ConeHullBuilder builder(model, sc.monitored_volume, kMaxCorners);
  std::vector<Hull> hulls(48);
  std::vector<std::uint8_t> classes(n), unseen(n);
  const ImageView<std::uint8_t> view(w, h, classes);
  const ImageView<std::uint8_t> unseen_view(w, h, unseen);
  const Vec3 origin = model.focal_point();
  std::mt19937 rng(static_cast<std::uint32_t>(7 + index));
  Stats s;
  int reported = 0;
  const auto fail = [&](const char* what, int x, int y, const Vec3& p) {
    ++s.failures;
    if (reported++ < 10)
      ADD_FAILURE() << sc.cameras[index].id << " t=" << world.time() << ": " << what
                    << " at pixel (" << x << ", " << y << "), point " << p.transpose()
                    << " is in no cone";
  };

  const int total = static_cast<int>(sc.duration_s * cam.fps());
  for (int k = 0; k < total; k += step) {
    const double t = k / cam.fps();
    world.set_time(t);
    cam.render(world.scene(), sc.seed, static_cast<std::uint64_t>(k), t);
    const SegmentStats st =
        depth ? dseg->segment(cam.depth_frame(), view) : cseg->segment(cam.bayer_frame(), view);
    EXPECT_TRUE(st.ok);

    // A.b + A.d, as the camera pipeline does it.
    std::size_t count = 0;
    const auto add = [&](const LabellingResult& labels, bool measured) {
      const ImageView<const float> range =
          measured ? ImageView<const float>(w, h, cam.range()) : ImageView<const float>();
      const ImageView<const float> amplitude =
          measured ? ImageView<const float>(w, h, cam.amplitude()) : ImageView<const float>();
      for (const Component& c : labels.components) {
        if (count == hulls.size()) return;
        const ObjectSummary sum = summarize(c, range, amplitude, kSurfaceMargin);
        const double start = measured ? cone_start_of(sum.min_start_m) : 0.0;
        Hull& hl = hulls[count++];
        hl.component = &c;
        if (!builder.build(c.silhouette, start, hl.cone).ok()) ++s.bad_cones;
      }
    };
    add(detected.label(view), depth);
    if (depth) {  // unseen regions: invalid rays grown by a pixel (unseen_mask.hpp)
      unseen_mask(view, unseen_view);
      add(invalid.label(unseen_view), false);
    }
    const std::span<const Hull> frame_hulls(hulls.data(), count);
    const auto covered = [&](int x, int y, const Vec3& p, bool& in_silhouette) {
      in_silhouette = false;
      for (const Hull& hl : frame_hulls) {
        const Component& c = *hl.component;
        if (x < c.box.x0 || x > c.box.x1 || y < c.box.y0 || y > c.box.y1) continue;
        if (!inside_silhouette(c.silhouette, x, y)) continue;
        in_silhouette = true;
        if (hl.cone.contains(p, 1e-9)) return true;
      }
      return false;
    };

    // Ground truth geometry of this frame, prepared for rays from the focal point.
    const TruthRays truth_rays(world.scene(), model);
    const auto first_hit = [&](const Vec3& dir, double& t_hit) {
      return truth_rays.first_hit(dir, t_hit);
    };

    const auto truth = cam.truth();
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::uint16_t id = truth[static_cast<std::size_t>(y) * w + x];
        if (id < sim::kTruthFirstObject) continue;
        ++s.object_pixels;
        const Vec3 dir = model.ray_world(Vec2(x, y));
        double t_hit = 0.0;
        if (first_hit(dir, t_hit) != id) continue;  // grazing ray: the renderer saw it, we not
        const Vec3 p = origin + t_hit * dir;
        bool in_sil = false;
        if (!covered(x, y, p, in_sil) && in_sil) fail("centre ray", x, y, p);
        if (!in_sil) continue;
        ++s.checked_pixels;
        // Border pixels of the object: sub-pixel rays of the footprint too.
        bool border = false;
        constexpr int kNeighbours[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
        for (const auto& d : kNeighbours) {
          const int xn = x + d[0], yn = y + d[1];
          border = border || xn < 0 || yn < 0 || xn >= w || yn >= h ||
                   truth[static_cast<std::size_t>(yn) * w + xn] != id;
        }
        if (!border) continue;
        for (const double ox : {-0.45, 0.0, 0.45})
          for (const double oy : {-0.45, 0.0, 0.45}) {
            if (ox == 0.0 && oy == 0.0) continue;
            const Vec3 d = model.ray_world(Vec2(x + ox, y + oy));
            double th = 0.0;
            if (first_hit(d, th) != id) continue;
            const Vec3 q = origin + th * d;
            bool sub_in = false;
            if (!covered(x, y, q, sub_in)) fail("sub-pixel ray", x, y, q);
            ++s.checked_subrays;
          }
      }
    }

    // Visible points on the objects' surfaces.
    for (const SurfaceSample& v : visible_object_points(world.scene(), model, rng, 400)) {
      bool in_sil = false;
      if (!covered(v.x, v.y, v.p, in_sil) && in_sil) fail("surface point", v.x, v.y, v.p);
      s.checked_surface += in_sil ? 1 : 0;
    }
  }
  std::printf(
      "%s: %ld object pixels, %ld inside silhouettes checked (%.1f %%), %ld sub-pixel rays, %ld "
      "surface points; %ld outside their cone; %ld bad cones\n",
      sc.cameras[index].id.c_str(), s.object_pixels, s.checked_pixels,
      s.object_pixels
          ? 100.0 * static_cast<double>(s.checked_pixels) / static_cast<double>(s.object_pixels)
          : 0.0,
      s.checked_subrays, s.checked_surface, s.failures, s.bad_cones);
  return s;
}

void expect_conservative(std::size_t index, int step) {
  const Stats s = run_camera(index, step);
  EXPECT_EQ(s.failures, 0);
  EXPECT_EQ(s.bad_cones, 0);
  // The check is not vacuous: most object pixels were inside a silhouette and were checked.
  EXPECT_GT(s.checked_pixels, s.object_pixels / 2);
  EXPECT_GT(s.checked_subrays, 100);
  EXPECT_GT(s.checked_surface, 100);
}

TEST(ConeHullSim, Pmd1EveryTrueSurfacePointIsInsideItsCone) {
  expect_conservative(0, kDepthStep);
}
TEST(ConeHullSim, Pmd2EveryTrueSurfacePointIsInsideItsCone) {
  expect_conservative(1, kDepthStep);
}
TEST(ConeHullSim, Col1EveryTrueSurfacePointIsInsideItsCone) {
  expect_conservative(2, kColourStep);
}
TEST(ConeHullSim, Col2EveryTrueSurfacePointIsInsideItsCone) {
  expect_conservative(3, kColourStep);
}

}  // namespace
}  // namespace vigil::pipeline::test
