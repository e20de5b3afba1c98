// The depth blind layer as static unseen pieces (shared/pipeline/blind_layer.hpp), against
// oracles independent of its construction:
//  - the demo's PMD cameras with backgrounds learned from the simulator's empty cell: along every
//    pixel's centre ray (the camera model's back_project) and along rays through its footprint
//    corners, every point from the foreground threshold to where the ray leaves the monitored box
//    (found by bisection on the box, not by the ray table) lies in some piece when that segment is
//    at least D long; so does the simulator's noise-free surface point of every background pixel
//    whose surface lies behind its threshold (the true blind layer: an object surface there is
//    not seen). Usefulness: points well in front of the threshold are mostly free;
//  - a synthetic flat threshold image: points 1 cm in front of the threshold are in no piece;
//  - overflow merges into bigger tiles, flagged, and still covers every segment; bad input.
#include "shared/pipeline/blind_layer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline::test {
namespace {

using geo::Vec2;
using geo::Vec3;

// Range where the ray from the focal point (inside the box) along dir leaves box, by bisection
// on Aabb::contains (the box is convex: one crossing), independent of the ray table's slab test.
double exit_by_bisection(const Vec3& origin, const Vec3& dir, const geo::Aabb& box) {
  if (!box.contains(origin)) return 0.0;
  double in = 0.0, out = 20.0;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (in + out);
    (box.contains(origin + mid * dir) ? in : out) = mid;
  }
  return in;
}

struct LayerCheck {
  long segments = 0;  // pixel rays with a segment >= D
  long points = 0;    // sampled points on those segments
  long missed = 0;    // of which in no piece
  long surfaces = 0;  // background pixels whose true surface is behind the threshold
  long surfaces_missed = 0;
  long front = 0;         // points at 0.9 x threshold
  long front_inside = 0;  // of which in some piece
};

LayerCheck check_camera(std::size_t index, const BlindLayerParams& params, std::size_t* pieces,
                        bool* overflow) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const sim::Scenario& sc = world.scenario();
  SimCamera cam(world, index);
  cam.enable_ideal(world);
  const DepthSegmenter seg(learn_depth(cam, sc.seed), DepthSegmentParams{});
  const cam::CameraModel& model = world.cameras()[index];
  BlindLayer layer(model, sc.monitored_volume, params);
  EXPECT_TRUE(layer.update(seg.foreground_threshold()));
  *pieces = layer.pieces().size();
  *overflow = layer.overflow();
  // The noise-free empty cell.
  const sim::Scene empty;
  cam.render(empty, sc.seed, 0, 0.0);

  LayerCheck c;
  const auto thr = seg.foreground_threshold();
  const double d = params.detection_capability_m;
  const Vec3 f = model.focal_point();
  const int w = cam.width(), h = cam.height();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (!std::isfinite(thr[i])) continue;
      const double t0 = std::max<double>(thr[i], 0.0);
      // Centre ray and four rays near the footprint corners.
      const Vec2 offsets[5] = {{0, 0}, {-0.45, -0.45}, {0.45, -0.45}, {0.45, 0.45}, {-0.45, 0.45}};
      // (Corner rays on every other pixel, 5 samples per segment: the debug build's time.)
      const int rays = (x + y) % 2 == 0 ? 5 : 1;
      for (int k = 0; k < rays; ++k) {
        const Vec3 dir = model.ray_world(Vec2(x, y) + offsets[k]);
        const double t1 = exit_by_bisection(f, dir, sc.monitored_volume) - 0.002;
        if (k == 0 && t1 - t0 < d + 0.004) break;  // below the detection capability
        if (k == 0) ++c.segments;
        for (int s = 0; s <= 4; ++s) {
          const double t = t0 + 0.001 + (t1 - t0 - 0.001) * s / 4.0;
          if (t > t1) continue;
          ++c.points;
          c.missed += !layer.contains(f + t * dir, 1e-6);
        }
      }
      if (cam.ideal_valid()[i] && cam.ideal_range()[i] > thr[i] &&
          cam.ideal_range()[i] - t0 >= d + 0.004) {
        const Vec3 p = model.back_project(Vec2(x, y), cam.ideal_range()[i] - 0.001);
        if (sc.monitored_volume.contains(p)) {
          ++c.surfaces;
          c.surfaces_missed += !layer.contains(p, 1e-6);
        }
      }
      const Vec3 q = model.back_project(Vec2(x, y), 0.9 * t0);
      if (sc.monitored_volume.contains(q)) {
        ++c.front;
        c.front_inside += layer.contains(q, 1e-6);
      }
    }
  }
  return c;
}

void expect_covered(std::size_t index, const char* name, const BlindLayerParams& params) {
  std::size_t pieces = 0;
  bool overflow = false;
  const LayerCheck c = check_camera(index, params, &pieces, &overflow);
  std::printf(
      "%s (tile %d, max %d, D %.2f m): %zu pieces%s; %ld rays with a segment >= D, %ld points, "
      "%ld missed; %ld true surfaces in the blind layer, %ld missed; points at 0.9 x threshold "
      "inside: %ld of %ld (%.1f %%)\n",
      name, params.tile_px, params.max_pieces, static_cast<double>(params.detection_capability_m),
      pieces, overflow ? " (overflow: merged)" : "", c.segments, c.points, c.missed, c.surfaces,
      c.surfaces_missed, c.front_inside, c.front,
      100.0 * static_cast<double>(c.front_inside) / static_cast<double>(std::max(c.front, 1L)));
  EXPECT_GT(c.segments, 1000) << name;  // not vacuous
  EXPECT_GT(c.surfaces, 100) << name;
  EXPECT_EQ(c.missed, 0) << name;
  EXPECT_EQ(c.surfaces_missed, 0) << name;
  EXPECT_LE(pieces, static_cast<std::size_t>(params.max_pieces));
  if (!overflow) {
    EXPECT_LT(c.front_inside * 4, c.front) << name << ": pieces far too large";
  }
}

TEST(BlindLayer, DemoPmd1EveryBlindSegmentIsInAPiece) {
  expect_covered(0, "pmd1", {});
}
TEST(BlindLayer, DemoPmd2EveryBlindSegmentIsInAPiece) {
  expect_covered(1, "pmd2", {});
}

TEST(BlindLayer, OverflowMergesIntoBiggerPiecesAndStillCovers) {
  BlindLayerParams p;
  p.max_pieces = 5;
  std::size_t pieces = 0;
  bool overflow = false;
  check_camera(0, p, &pieces, &overflow);  // checks coverage inside
  EXPECT_TRUE(overflow);
  EXPECT_LE(pieces, 5u);
  const LayerCheck c = check_camera(0, p, &pieces, &overflow);
  EXPECT_EQ(c.missed, 0);
  EXPECT_EQ(c.surfaces_missed, 0);
}

const geo::Aabb kBox{Vec3(-2, -2, 0), Vec3(2, 2, 3)};

cam::CameraModel down_camera() {
  return cam::pmd_vision_19k(cam::look_at({0, 0, 2.9}, {0, 0, 0}));
}

TEST(BlindLayer, FlatThresholdPointsInFrontAreFreeAndBehindAreNot) {
  const cam::CameraModel model = down_camera();
  BlindLayer layer(model, kBox, {});
  const std::size_t n = 160 * 120;
  std::vector<float> thr(n, 2.5f);
  ASSERT_TRUE(layer.update(thr));
  EXPECT_FALSE(layer.overflow());
  EXPECT_EQ(layer.pieces().size(), 80u);  // 10 x 8 tiles of 16 px
  long front_inside = 0, behind_missed = 0;
  for (int y = 0; y < 120; y += 3) {
    for (int x = 0; x < 160; x += 3) {
      front_inside += layer.contains(model.back_project(Vec2(x, y), 2.49), 1e-9);
      behind_missed += !layer.contains(model.back_project(Vec2(x, y), 2.51), 1e-9);
    }
  }
  EXPECT_EQ(front_inside, 0);
  EXPECT_EQ(behind_missed, 0);
}

TEST(BlindLayer, ThinSegmentsAndUnknownBackgroundGiveNoPiece) {
  const cam::CameraModel model = down_camera();
  BlindLayer layer(model, kBox, {});
  // The floor (z = 0) is 2.9 m below along the axis: a threshold 4 cm in front of the exit of
  // each ray is thinner than D = 5 cm.
  std::vector<float> thr(160 * 120);
  for (std::size_t i = 0; i < thr.size(); ++i)
    thr[i] = layer.exit_range()[i] - 0.04f;
  ASSERT_TRUE(layer.update(thr));
  EXPECT_EQ(layer.pieces().size(), 0u);
  std::fill(thr.begin(), thr.end(), std::numeric_limits<float>::infinity());
  ASSERT_TRUE(layer.update(thr));
  EXPECT_EQ(layer.pieces().size(), 0u);
  // One thick pixel makes its tile's piece.
  thr[50 * 160 + 70] = 1.0f;
  ASSERT_TRUE(layer.update(thr));
  EXPECT_EQ(layer.pieces().size(), 1u);
  EXPECT_TRUE(layer.contains(model.back_project(Vec2(70, 50), 2.0)));
}

TEST(BlindLayer, BadInputIsTheSafeStateOrThrows) {
  const cam::CameraModel model = down_camera();
  BlindLayer layer(model, kBox, {});
  std::vector<float> wrong(10, 1.0f);
  EXPECT_FALSE(layer.update(wrong));
  ASSERT_EQ(layer.pieces().size(), 1u);  // the whole view from the focal point on
  EXPECT_TRUE(layer.overflow());
  EXPECT_TRUE(layer.contains(model.back_project(Vec2(80, 60), 0.5)));
  EXPECT_TRUE(layer.contains(model.back_project(Vec2(0, 0), 2.0)));
  BlindLayerParams bad;
  bad.tile_px = 0;
  EXPECT_THROW(BlindLayer(model, kBox, bad), std::invalid_argument);
  bad = {};
  bad.max_pieces = 0;
  EXPECT_THROW(BlindLayer(model, kBox, bad), std::invalid_argument);
  bad = {};
  bad.detection_capability_m = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(BlindLayer(model, kBox, bad), std::invalid_argument);
  EXPECT_THROW(BlindLayer(model, geo::Aabb{}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace vigil::pipeline::test
