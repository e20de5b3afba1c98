// The depth blind layer as static unseen pieces (shared/pipeline/blind_layer.hpp), against
// oracles independent of its construction:
//  - the demo's PMD cameras with backgrounds learned from the simulator's empty cell: along every
//    pixel's centre ray (the camera model's back_project) and along rays through its footprint
//    corners, every point from the foreground threshold to where the ray leaves the monitored box
//    (found by bisection on the box, not by the ray table) lies in some piece when that segment is
//    at least D long; so does the simulator's noise-free surface point of every background pixel
//    whose surface lies behind its threshold (the true blind layer: an object surface there is
//    not seen). Usefulness: points well in front of the threshold are mostly free;
//  - tightness on the demo: the fitted near planes (and sub-tiles) against the plane at the
//    tile's smallest threshold (params.fit_plane = false): pieces' volume against the true blind
//    set (points at or beyond their own pixel's threshold, on a grid; none of them may be missed),
//    the pieces' height above that set over the floor columns the simulator's noise-free frame
//    shows as seen floor, and points at 0.9 x threshold in a piece; asserted with margins;
//  - a synthetic flat threshold image: points 1 cm in front of the threshold are in no piece;
//  - overflow merges into bigger tiles, flagged, and still covers every segment; bad input.
#include "shared/pipeline/blind_layer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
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
TEST(BlindLayer, DemoPmd2SubTilesCoverEverySegment) {
  BlindLayerParams p;
  p.split_tiles = true;
  expect_covered(1, "pmd2 with sub-tiles", p);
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

// How tight the pieces are, for one construction (params.fit_plane) on one demo camera.
struct Tightness {
  std::size_t pieces = 0;
  double volume = 0.0;         // sum of the pieces' volumes (m^3; exact)
  double true_volume = 0.0;    // the blind set (8 cm grid): range >= its pixel's threshold
  double excess_volume = 0.0;  // grid points in a piece but not blind
  long grid_missed = 0;        // grid points blind but in no piece (must be 0)
  long columns = 0;            // seen floor columns |x|, |y| < 1.2 m (4 cm grid)
  double floor_height = 0.0;   // highest piece point over them
  double excess_mean = 0.0;    // mean over them of (highest piece point - highest blind point)
  double excess_max = 0.0;
  double true_height = 0.0;  // highest blind point over them
  double front = 0.0;        // fraction of points at 0.9 x threshold that lie in some piece
  double update_ms = 0.0;    // one update() (figure only: this build, this machine's load)
};

// Highest z of the vertical line through (x, y) inside piece p, -inf when it misses p.
double column_top(const geo::Polytope& p, double x, double y) {
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  for (const geo::Plane& pl : p.planes()) {
    const double a = pl.normal.z(), b = pl.offset - pl.normal.x() * x - pl.normal.y() * y;
    if (std::abs(a) < 1e-12) {
      if (b < -1e-9) return -std::numeric_limits<double>::infinity();
    } else if (a > 0) {
      hi = std::min(hi, b / a);
    } else {
      lo = std::max(lo, b / a);
    }
  }
  return hi >= lo ? hi : -std::numeric_limits<double>::infinity();
}

// Oracles: blind = the point's pixel (its projection, rounded: the pixel whose footprint holds
// it) has a segment >= D (bisection, as check_camera) and the point's range is at least that
// pixel's threshold; "seen floor" = the simulator's noise-free range of the pixel the floor
// point (x, y, 0) projects to matches its distance (not hidden by the table or a wall).
std::vector<Tightness> tightness(std::size_t index, std::span<const BlindLayerParams> variants) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const sim::Scenario& sc = world.scenario();
  SimCamera cam(world, index);
  cam.enable_ideal(world);
  const DepthSegmenter seg(learn_depth(cam, sc.seed), DepthSegmentParams{});
  const cam::CameraModel& model = world.cameras()[index];
  const sim::Scene empty;
  cam.render(empty, sc.seed, 0, 0.0);
  const auto thr = seg.foreground_threshold();
  const Vec3 f = model.focal_point();
  const int w = cam.width(), h = cam.height();
  const double d = variants[0].detection_capability_m;
  std::vector<std::uint8_t> qualified(thr.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (!std::isfinite(thr[i])) continue;
      const double t1 = exit_by_bisection(f, model.ray_world(Vec2(x, y)), sc.monitored_volume);
      qualified[i] = t1 - std::max<double>(thr[i], 0.0) >= d + 0.004;
    }
  }
  const auto pixel_of = [&](const Vec3& p, std::size_t& i) {
    const auto px = model.project(p);
    if (!px) return false;
    const int x = static_cast<int>(std::lround(px->x())),
              y = static_cast<int>(std::lround(px->y()));
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    i = static_cast<std::size_t>(y) * w + x;
    return true;
  };
  const auto blind = [&](const Vec3& q) {
    std::size_t j = 0;
    return pixel_of(q, j) && qualified[j] && (q - f).norm() >= thr[j];
  };
  std::vector<Tightness> out;
  for (const BlindLayerParams& params : variants) {
    EXPECT_EQ(params.detection_capability_m, variants[0].detection_capability_m);
    BlindLayer layer(model, sc.monitored_volume, params);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_TRUE(layer.update(thr));
    Tightness r;
    r.update_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.pieces = layer.pieces().size();
    std::vector<geo::Aabb> bounds;
    for (const geo::Polytope* p : layer.pieces()) {
      r.volume += geo::volume(*p);
      bounds.push_back(p->bounds());
    }
    const auto in_piece = [&](const Vec3& q) {
      for (std::size_t k = 0; k < bounds.size(); ++k) {
        if (bounds[k].contains(q) && layer.pieces()[k]->contains(q, 1e-6)) return true;
      }
      return false;
    };
    // The whole volume on an 8 cm grid (cell centres).
    const double cell = 0.08;
    const Vec3 lo = sc.monitored_volume.min, hi = sc.monitored_volume.max;
    long blind_n = 0, excess_n = 0;
    for (double x = lo.x() + cell / 2; x < hi.x(); x += cell) {
      for (double y = lo.y() + cell / 2; y < hi.y(); y += cell) {
        for (double z = lo.z() + cell / 2; z < hi.z(); z += cell) {
          const Vec3 q(x, y, z);
          const bool b = blind(q), in = in_piece(q);
          blind_n += b;
          excess_n += in && !b;
          r.grid_missed += b && !in;
        }
      }
    }
    r.true_volume = static_cast<double>(blind_n) * cell * cell * cell;
    r.excess_volume = static_cast<double>(excess_n) * cell * cell * cell;
    // Seen floor columns near the robot.
    double excess_sum = 0.0;
    for (double x = -1.18; x < 1.2; x += 0.04) {
      for (double y = -1.18; y < 1.2; y += 0.04) {
        const Vec3 ground(x, y, 0.0);
        std::size_t i = 0;
        if (!pixel_of(ground, i) || !cam.ideal_valid()[i] ||
            std::abs(cam.ideal_range()[i] - (ground - f).norm()) > 0.03)
          continue;
        double top = 0.0;
        for (const geo::Polytope* p : layer.pieces())
          top = std::max(top, column_top(*p, x, y));
        double truth = 0.0;  // the true layer on this column: blind points from the floor up
        for (double z = 0.0; z < 1.5 && blind(Vec3(x, y, z)); z += 0.005)
          truth = z;
        ++r.columns;
        r.floor_height = std::max(r.floor_height, top);
        r.true_height = std::max(r.true_height, truth);
        excess_sum += top - truth;
        r.excess_max = std::max(r.excess_max, top - truth);
      }
    }
    r.excess_mean = excess_sum / static_cast<double>(std::max(r.columns, 1L));
    long front = 0, inside = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        if (!std::isfinite(thr[i])) continue;
        const Vec3 q = model.back_project(Vec2(x, y), 0.9 * std::max<double>(thr[i], 0.0));
        if (!sc.monitored_volume.contains(q)) continue;
        ++front;
        inside += layer.contains(q, 1e-6);
      }
    }
    r.front = static_cast<double>(inside) / static_cast<double>(std::max(front, 1L));
    out.push_back(r);
  }
  return out;
}

// The fitted near planes against the construction before them (a plane at the tile's smallest
// threshold): the pieces over the floor become slabs about as thick as the layer. Coverage of
// the fitted pieces: the oracle tests above (the default params fit) and grid_missed here.
TEST(BlindLayer, DemoFittedPlanesMakeFloorPiecesThin) {
  const char* names[2] = {"pmd1", "pmd2"};
  std::array<BlindLayerParams, 3> variants{};
  variants[0].fit_plane = false;   // before
  variants[2].split_tiles = true;  // and sub-tiles
  const char* labels[3] = {"before", "fitted", "fitted+split"};
  for (std::size_t c = 0; c < 2; ++c) {
    const std::vector<Tightness> r = tightness(c, variants);
    for (std::size_t v = 0; v < r.size(); ++v) {
      const Tightness& t = r[v];
      std::printf(
          "%s %s: %zu pieces, volume %.3f m^3 (the blind set %.3f m^3; piece points not blind "
          "%.3f m^3, blind points in no piece %ld); %ld seen floor columns |x|,|y| < 1.2 m: "
          "pieces up to z = %.3f m, the blind set up to %.3f m, pieces above the blind set by "
          "%.3f m mean, %.3f m max; points at 0.9 x threshold in a piece %.1f %%; update() %.1f "
          "ms\n",
          names[c], labels[v], t.pieces, t.volume, t.true_volume, t.excess_volume, t.grid_missed,
          t.columns, t.floor_height, t.true_height, t.excess_mean, t.excess_max, 100.0 * t.front,
          t.update_ms);
    }
    const Tightness &a = r[0], &b = r[1], &s = r[2];
    for (const Tightness& t : r) {
      EXPECT_GT(t.columns, 1500) << names[c];  // not vacuous
      EXPECT_GT(t.true_volume, 0.5) << names[c];
      EXPECT_EQ(t.grid_missed, 0) << names[c];
      EXPECT_LE(t.pieces, 128u) << names[c];
    }
    EXPECT_EQ(b.pieces, a.pieces) << names[c];
    // With a margin over the measured improvement (see the report): fails if it regresses.
    EXPECT_LT(b.excess_volume, 0.9 * a.excess_volume) << names[c];
    EXPECT_LT(b.excess_mean, 0.9 * a.excess_mean) << names[c];
    EXPECT_LT(b.front, 0.5 * a.front) << names[c];
    EXPECT_LT(s.excess_volume, b.excess_volume) << names[c];
  }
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
