// Issue 3's A.d surface margin, end to end on the camera (CameraPipeline at level 5, its tiled
// cones as they are), judged by the simulator's ground truth:
//  - every true object surface point a detected pixel sees (the exact hit of the pixel's centre
//    ray, of 8 sub-pixel rays of the object's border pixels, and visible points sampled on the
//    objects' primitives whose pixel is detected) lies inside one of the frame's detected or
//    unseen-region cones, on tests/shared/pipeline/scenarios/blind_box.yaml (a flat box 5.5 m
//    from pmd1: far, dark pixels, amplitude down to 0.03) and on the demo (both PMD cameras);
//  - per pixel (interior object pixels: no flying pixels), the noise itself: the simulator's
//    (range - true range) / sigma(amplitude) is the model's (mean 0, sd 1), the true surface lies
//    in front of range - 5 cm (the old rule) at many pixels (so the case is real: only the
//    minimum over each piece kept the old cones whole) and in front of range - margin at none
//    (5 sigma: allowed up to 4 sigma's tail rate). The old rule's pieces (rebuilt as the pipeline
//    tiles) are checked too and printed;
//  - blind_box with pmd1's blind layer tiled at 8 px (README's "Known gap, A.d surface margin":
//    3 box points in no piece): every box point lies in a piece of the occupancy; those 3 lie
//    behind the robot (pixels kRobot at 2.6 m), in its shadow cone (principle 2), not in front of a
//    detected cone: counted and printed;
//  - the price on the demo (figures): how much earlier the cones start per object and per piece
//    for k = 5 and, rebuilt here (validated against the pipeline's own level-5 distance), the old
//    rule and k = 3, 4, with the level-5 distance and the distance to the closest detected object.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <vector>

#include "hal/sim/raycast.hpp"
#include "shared/geometry/hull2d.hpp"
#include "shared/pipeline/blind_layer.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/labelling.hpp"
#include "shared/pipeline/object_summary.hpp"
#include "shared/pipeline/safety_distance.hpp"
#include "shared/pipeline/unseen_space.hpp"
#include "shared/robot/kinematic_model.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline::test {
namespace {

using geo::Vec2;
using geo::Vec3;

// Release: every frame of the 20 s runs (200 per PMD camera); aarch64 under qemu every fifth;
// Debug and sanitizers run the simulator 10-30x slower: every tenth.
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__) && !defined(__aarch64__)
constexpr int kStep = 1;
#elif defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
constexpr int kStep = 5;
#else
constexpr int kStep = 10;
#endif
constexpr int kMaxCorners = 64;
using Cone =
    geo::FixedPolytope<cone_vertex_capacity(kMaxCorners), cone_plane_capacity(kMaxCorners)>;

std::filesystem::path blind_box() {
  return std::filesystem::path(VIGIL_SOURCE_DIR) / "tests/shared/pipeline/scenarios/blind_box.yaml";
}

// One PMD camera of a scenario through the camera's pipeline at level 5, the background learned
// from the empty cell, each frame processed at the true robot state.
class Rig {
 public:
  Rig(const std::filesystem::path& scenario, std::size_t camera)
      : world(sim::load_scenario(scenario)),
        cam(world, camera),
        model(world.cameras()[camera]),
        pipe(model, world.robot_model(), world.scenario().monitored_volume, capacity(), {}) {
    const sim::Scene empty;
    for (int k = 0; !pipe.learning_done(); ++k) {
      cam.render(empty, world.scenario().seed, kTrainingFrameBase + static_cast<std::uint64_t>(k),
                 0.0);
      pipe.learn(cam.depth_frame());
    }
    pipe.finish_learning();
  }
  static PipelineCapacity capacity() {
    PipelineCapacity cap;
    cap.max_pixels_per_object = 19200;
    cap.max_unseen_objects = 32;
    return cap;
  }
  int frames() const { return static_cast<int>(world.scenario().duration_s * cam.fps()); }

  const FrameResult& process(int k) {
    return render_and_process(world, cam, pipe, world.scenario().seed,
                              static_cast<std::uint64_t>(k), joints);
  }

  sim::World world;
  SimCamera cam;
  cam::CameraModel model;
  CameraPipeline pipe;
  RobotJoints joints;
};

// The detected pieces of one frame, rebuilt as the pipeline tiles them (camera_pipeline.cpp
// tiled_cones: each component cut into cone_tile_px squares, the hull of each piece's row
// extremes), each from its start under the old rule (margin null: minimum range - 5 cm) or the
// new one with `margin` (minimum of range - margin(amplitude), at the tile border also over the
// pixels' foreground 8-neighbours).
void tiled_pieces(const LabellingResult& labels, ImageView<const std::uint8_t> classes,
                  ImageView<const float> range, std::span<const float> amplitude,
                  const SurfaceMargin* margin, ConeHullBuilder& builder,
                  std::vector<std::unique_ptr<Cone>>& out, std::vector<double>& starts) {
  const int tile = PipelineCapacity{}.cone_tile_px;
  const auto start_at = [&](int x, int y) {
    const std::size_t i = static_cast<std::size_t>(y) * range.width + x;
    const double m = margin ? static_cast<double>(margin->at(amplitude[i])) : 0.05;
    return pixel_start_range(range.pixels[i], m);
  };
  for (const Component& c : labels.components) {
    struct Piece {
      std::map<int, std::pair<int, int>> rows;
      double start = std::numeric_limits<double>::infinity();
    };
    std::map<std::pair<int, int>, Piece> pieces;
    for (const Run& run : c.runs) {
      for (int x = run.x0; x <= run.x1; ++x) {
        Piece& p = pieces[{run.y / tile, x / tile}];
        auto it = p.rows.find(run.y);
        if (it == p.rows.end()) {
          p.rows[run.y] = {x, x};
        } else {
          it->second.first = std::min(it->second.first, x);
          it->second.second = std::max(it->second.second, x);
        }
        p.start = std::min(p.start, start_at(x, run.y));
        // The new rule's border pixels also take their foreground 8-neighbours' starts.
        const int tx = x % tile, ty = run.y % tile;
        if (margin == nullptr || (tx != 0 && tx != tile - 1 && ty != 0 && ty != tile - 1)) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xn = x + dx, yn = run.y + dy;
            if (xn >= 0 && yn >= 0 && xn < range.width && yn < range.height &&
                classes.at(xn, yn) == kForeground)
              p.start = std::min(p.start, start_at(xn, yn));
          }
      }
    }
    for (auto& [key, p] : pieces) {
      std::vector<geo::Pixel> pts, hull;
      for (const auto& [y, lohi] : p.rows) {
        pts.push_back({lohi.first, y});
        pts.push_back({lohi.second, y});
      }
      hull.resize(pts.size() + 1);
      hull.resize(geo::hull2d(pts, hull));
      auto cone = std::make_unique<Cone>();
      const double start = cone_start_of(p.start);
      ASSERT_TRUE(builder.build(hull, start, *cone).ok());
      out.push_back(std::move(cone));
      starts.push_back(start);
    }
  }
}

struct OracleStats {
  long checked = 0;       // true surface points seen by a detected pixel
  long dark = 0;          // of which the pixel's margin exceeds the 5 cm floor
  long failures = 0;      // in no detected or unseen-region cone of the pipeline
  long old_failures = 0;  // in no piece of the old rule (nor an unseen region)
  // Per pixel, centre rays of interior object pixels (no depth edge among their 4-neighbours:
  // no flying pixel), the noise itself: z = (measured - true range) / sigma(amplitude), and how
  // often the true surface lay in front of measured - margin: 5 cm (old), margin.at() (new).
  long pixels = 0;
  double sum_z = 0.0, sum_z2 = 0.0, max_z = 0.0;
  long old_pixel_exceed = 0, new_pixel_exceed = 0;
  double old_worst_m = 0.0;  // the largest such lead over measured - 5 cm
  float old_worst_amplitude = 0.0f;
  float old_worst_range = 0.0f;
};

// The oracle on one processed frame (see the file comment).
void check_frame(Rig& rig, const FrameResult& r, ConeHullBuilder& builder, Labeller& labeller,
                 std::mt19937& rng, OracleStats& s) {
  const int w = rig.cam.width(), h = rig.cam.height();
  const Occupancy& occ = rig.pipe.occupancy();
  ASSERT_TRUE(occ.ok);
  const std::span<const float> range = rig.cam.range();
  const std::span<const float> amplitude = rig.cam.amplitude();
  const ImageView<const float> rv(w, h, range);
  const SurfaceMargin margin;

  // The old rule's pieces: tiled as the pipeline does, each from its minimum range - 5 cm.
  const LabellingResult& labels = labeller.label(r.classes);
  std::vector<std::unique_ptr<Cone>> old_cones;
  std::vector<double> old_starts;
  tiled_pieces(labels, r.classes, rv, amplitude, nullptr, builder, old_cones, old_starts);
  const auto in_new = [&](const Vec3& p) {
    for (std::size_t i = 0; i < occ.outside_first; ++i)
      if (occ.kinds[i] != wire::ObjectKind::kRobot && occ.hulls[i]->contains(p, 1e-9)) return true;
    return false;
  };
  const auto in_old = [&](const Vec3& p) {
    for (const auto& c : old_cones)
      if (c->contains(p, 1e-9)) return true;
    for (std::size_t i = 0; i < occ.outside_first; ++i)
      if (occ.kinds[i] == wire::ObjectKind::kUnseen && occ.hulls[i]->contains(p, 1e-9)) return true;
    return false;
  };

  // Ground truth of this frame, prepared for rays from the focal point.
  const Vec3 origin = rig.model.focal_point();
  const TruthRays truth_rays(rig.world.scene(), rig.model);
  const auto first_hit = [&](const Vec3& dir, double& t_hit) {
    return truth_rays.first_hit(dir, t_hit);
  };
  int reported = 0;
  // The noise of pixel i whose centre ray truly hits at t_true (interior pixels only).
  const auto noise = [&](std::size_t i, double t_true) {
    const double sigma = range_sigma(amplitude[i], kPmdSigmaAtUnitAmplitudeM);
    if (!std::isfinite(sigma) || !(range[i] > 0.0f)) return;
    const double z = (range[i] - t_true) / sigma;
    ++s.pixels;
    s.sum_z += z;
    s.sum_z2 += z * z;
    s.max_z = std::max(s.max_z, z);
    s.new_pixel_exceed += t_true < range[i] - static_cast<double>(margin.at(amplitude[i]));
    if (t_true < range[i] - 0.05) {
      ++s.old_pixel_exceed;
      if (range[i] - 0.05 - t_true > s.old_worst_m) {
        s.old_worst_m = range[i] - 0.05 - t_true;
        s.old_worst_amplitude = amplitude[i];
        s.old_worst_range = range[i];
      }
    }
  };
  const auto check = [&](int x, int y, const Vec3& p) {
    const std::size_t i = static_cast<std::size_t>(y) * w + x;
    ++s.checked;
    s.dark += margin.at(amplitude[i]) > margin.min_m;
    if (!in_new(p)) {
      ++s.failures;
      if (reported++ < 10)
        ADD_FAILURE() << "t=" << rig.world.time() << ": pixel (" << x << ", " << y << ") range "
                      << range[i] << " amplitude " << amplitude[i] << ": true point "
                      << p.transpose() << " at " << (p - origin).norm() << " m is in no cone";
    }
    s.old_failures += !in_old(p);
  };

  const auto truth = rig.cam.truth();
  const auto detected = [&](int x, int y) {
    return r.classes.pixels[static_cast<std::size_t>(y) * w + x] == kForeground;
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint16_t id = truth[static_cast<std::size_t>(y) * w + x];
      if (id < sim::kTruthFirstObject || !detected(x, y)) continue;
      const Vec3 dir = rig.model.ray_world(Vec2(x, y));
      double t_hit = 0.0;
      if (first_hit(dir, t_hit) != id) continue;  // grazing ray: the renderer saw it, we not
      check(x, y, origin + t_hit * dir);
      bool border = false;
      constexpr int kNeighbours[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
      for (const auto& d : kNeighbours) {
        const int xn = x + d[0], yn = y + d[1];
        border = border || xn < 0 || yn < 0 || xn >= w || yn >= h ||
                 truth[static_cast<std::size_t>(yn) * w + xn] != id;
      }
      if (!border) {
        noise(static_cast<std::size_t>(y) * w + x, t_hit);
        continue;
      }
      for (const double ox : {-0.45, 0.0, 0.45})
        for (const double oy : {-0.45, 0.0, 0.45}) {
          if (ox == 0.0 && oy == 0.0) continue;
          const Vec3 d = rig.model.ray_world(Vec2(x + ox, y + oy));
          double th = 0.0;
          if (first_hit(d, th) != id) continue;
          check(x, y, origin + th * d);
        }
    }
  }
  for (const SurfaceSample& v : visible_object_points(rig.world.scene(), rig.model, rng, 300)) {
    if (detected(v.x, v.y)) check(v.x, v.y, v.p);
  }
}

OracleStats run_oracle(const std::filesystem::path& scenario, std::size_t camera) {
  Rig rig(scenario, camera);
  const int w = rig.cam.width(), h = rig.cam.height();
  ConeHullBuilder builder(rig.model, rig.world.scenario().monitored_volume, kMaxCorners);
  Labeller labeller({w, h, 64, w * h, kMaxCorners});
  std::mt19937 rng(static_cast<std::uint32_t>(11 + camera));
  OracleStats s;
  for (int k = 0; k < rig.frames(); k += kStep) {
    const FrameResult& r = rig.process(k);
    EXPECT_TRUE(r.ok);
    check_frame(rig, r, builder, labeller, rng, s);
  }
  const double n = static_cast<double>(std::max(s.pixels, 1L));
  const double mean = s.sum_z / n;
  std::printf(
      "%s: %ld true surface points behind detected pixels (%ld with a margin above 5 cm): %ld in "
      "no cone; old rule (minimum range - 5 cm): %ld in no piece. Interior pixels %ld: noise / "
      "sigma(amplitude) mean %.3f, sd %.3f, max %.2f; true surface in front of measured - 5 cm "
      "at %ld (%.2f %%; by up to %.3f m, pixel range %.2f m, amplitude %.3f), in front of "
      "measured - margin at %ld\n",
      rig.world.scenario().cameras[camera].id.c_str(), s.checked, s.dark, s.failures,
      s.old_failures, s.pixels, mean, std::sqrt(std::max(0.0, s.sum_z2 / n - mean * mean)), s.max_z,
      s.old_pixel_exceed, 100.0 * static_cast<double>(s.old_pixel_exceed) / n, s.old_worst_m,
      static_cast<double>(s.old_worst_range), static_cast<double>(s.old_worst_amplitude),
      s.new_pixel_exceed);
  return s;
}

// Per pixel: the simulator's noise is the model's (z about N(0, 1)); where the camera sees far and
// dark (old_exceeds), the old 5 cm leaves the true surface in front of range - 5 cm at more than
// a tenth of the pixels (the case is real); the margin at (almost) none: 5 sigma's one-sided tail
// is 2.9e-7, allowed are 4 sigma's 3.2e-5 and 1.
void expect_noise_covered(const OracleStats& s, bool old_exceeds) {
  EXPECT_GT(s.pixels, 100);
  if (old_exceeds) {
    EXPECT_GT(s.old_pixel_exceed, s.pixels / 10);
  }
  EXPECT_LE(static_cast<double>(s.new_pixel_exceed), 1.0 + 3.2e-5 * static_cast<double>(s.pixels));
  const double n = static_cast<double>(std::max(s.pixels, 1L));
  EXPECT_NEAR(s.sum_z / n, 0.0, 0.2);
  EXPECT_NEAR(std::sqrt(s.sum_z2 / n), 1.0, 0.2);
}

TEST(ConeMarginSim, BlindBoxFarDarkSurfacePointsLieInTheirCones) {
  const OracleStats s = run_oracle(blind_box(), 0);
  EXPECT_EQ(s.failures, 0);
  EXPECT_GT(s.dark, 20);  // far, dark pixels were checked
  expect_noise_covered(s, true);
}

TEST(ConeMarginSim, DemoPmd1SurfacePointsLieInTheirCones) {
  const OracleStats s = run_oracle(demo_scenario(), 0);
  EXPECT_EQ(s.failures, 0);
  EXPECT_GT(s.checked, 1000);
  expect_noise_covered(s, true);
}

TEST(ConeMarginSim, DemoPmd2SurfacePointsLieInTheirCones) {
  const OracleStats s = run_oracle(demo_scenario(), 1);
  EXPECT_EQ(s.failures, 0);
  EXPECT_GT(s.checked, 1000);
  expect_noise_covered(s, false);
}

// The case that found the gap (README "Known gap, A.d surface margin"): blind_box with pmd1's
// blind layer tiled at 8 px (the pipeline's is 16 px, whose bigger pieces cover more by chance).
// Every point of the box (interior grid, the scenario's geometry) lies in a detected or
// unseen-region cone of the frame, an outside piece, a piece of that finer blind layer, or the
// robot's shadow cone: the 3 points that were in no piece lie behind the arm (their pixels are
// kRobot: the arm at 2.6 m, or invalid where it is rendered; background unknown there), where
// principle 2 puts them, not in front of a detected cone; they are counted apart and printed.
TEST(ConeMarginSim, BlindBoxWithFinerBlindTilesHoldsTheWholeBox) {
  Rig rig(blind_box(), 0);
  const geo::Aabb& volume = rig.world.scenario().monitored_volume;
  BlindLayerParams fine;
  fine.tile_px = 8;
  fine.max_pieces = 512;
  BlindLayer layer(rig.model, volume, fine);
  ASSERT_TRUE(layer.update(rig.pipe.foreground_thresholds()));
  const std::size_t outside = UnseenSpace(rig.model, volume).pieces().size();
  std::vector<Vec3> box_points;
  for (int i = 0; i <= 6; ++i)
    for (int j = 0; j <= 6; ++j)
      for (double z : {0.005, 0.015, 0.025})
        box_points.emplace_back(-1.84 + 0.08 * i, -1.84 + 0.08 * j, z);
  long lost = 0, points = 0, in_cones = 0, shadow_only = 0;
  for (int k = 0; k < rig.frames(); k += kStep) {
    const FrameResult& r = rig.process(k);
    ASSERT_TRUE(r.ok);
    const Occupancy& occ = rig.pipe.occupancy();
    ASSERT_TRUE(occ.ok);
    ASSERT_LE(occ.outside_first + outside, occ.hulls.size());
    for (const Vec3& p : box_points) {
      ++points;
      bool in = false, in_cone = false;
      for (std::size_t i = 0; i < occ.outside_first + outside && !in; ++i) {
        if (occ.kinds[i] == wire::ObjectKind::kRobot || !occ.hulls[i]->contains(p, 1e-6)) continue;
        in = true;
        in_cone = i < occ.outside_first;
      }
      for (const geo::Polytope* piece : layer.pieces()) {
        if (in) break;
        in = piece->contains(p, 1e-6);
      }
      in_cones += in_cone;
      if (!in) {
        // Behind the robot (principle 2): its shadow cone, fused at the gateway, not unknown.
        bool shadow = false;
        for (std::size_t i = 0; i < occ.outside_first && !shadow; ++i)
          shadow = occ.kinds[i] == wire::ObjectKind::kRobot && occ.hulls[i]->contains(p, 1e-6);
        if (shadow) {
          ++shadow_only;
          continue;
        }
        ++lost;
        // What the camera saw there: the point's pixel, its class, range, amplitude, threshold.
        const std::optional<Vec2> px = rig.model.project(p);
        std::ostringstream seen;
        if (px && rig.model.in_image(*px)) {
          const int x = static_cast<int>(std::lround(px->x()));
          const int y = static_cast<int>(std::lround(px->y()));
          const std::size_t i = static_cast<std::size_t>(y) * rig.cam.width() + x;
          seen << " pixel (" << px->transpose() << ") class " << int{r.classes.pixels[i]}
               << " range " << rig.cam.range()[i] << " amplitude " << rig.cam.amplitude()[i]
               << " threshold " << rig.pipe.foreground_thresholds()[i] << ", point at "
               << (p - rig.model.focal_point()).norm() << " m";
        }
        ADD_FAILURE() << "frame " << k << ": box point " << p.transpose() << " in no piece;"
                      << seen.str();
      }
    }
  }
  std::printf(
      "blind box, pmd1, blind layer at 8 px (%zu pieces): %ld of %ld box points in no piece, %ld "
      "in a detected or unseen-region cone, %ld only in the robot's shadow cone\n",
      layer.pieces().size(), lost, points, in_cones, shadow_only);
  EXPECT_EQ(lost, 0);
}

// The price on the demo, for the chosen k = 5 (the pipeline's own cones) and, rebuilt here, for
// the old rule and k = 3, 4: how much earlier the cones start, and the level-5 distance (with
// every other hull of the frame's occupancy: unseen regions, robot shadow cones, outside and
// blind-layer pieces) and the distance to the closest detected object.
TEST(ConeMarginSim, DemoPriceOfThePerPixelMargin) {
  constexpr int kRules = 4;  // old, k = 3, 4, 5
  const char* names[kRules] = {"old (5 cm)", "k = 3", "k = 4", "k = 5"};
  for (std::size_t camera = 0; camera < 2; ++camera) {
    Rig rig(demo_scenario(), camera);
    const int w = rig.cam.width(), h = rig.cam.height();
    ConeHullBuilder builder(rig.model, rig.world.scenario().monitored_volume, kMaxCorners);
    Labeller labeller({w, h, 64, w * h, kMaxCorners});
    SurfaceMargin margins[kRules];
    for (int k = 1; k < kRules; ++k)
      margins[k].k_sigma = static_cast<float>(k + 2);
    robot::LinkPoses poses;
    robot::RobotGeometry geometry;
    SafetyZone zone;
    int frames = 0, objects = 0, pieces = 0, matched = 0, det_frames = 0;
    double sum_object = 0, max_object = 0;
    double sum_piece[kRules] = {}, max_piece[kRules] = {}, sum_d[kRules] = {}, sum_det[kRules] = {};
    int lower_det[kRules] = {};
    for (int k = 0; k < rig.frames(); k += kStep) {
      const FrameResult& r = rig.process(k);
      ASSERT_TRUE(r.ok);
      const Occupancy& occ = rig.pipe.occupancy();
      ASSERT_TRUE(occ.ok);
      const ImageView<const float> rv(w, h, rig.cam.range());
      const ImageView<const float> av(w, h, rig.cam.amplitude());
      const LabellingResult& labels = labeller.label(r.classes);
      for (const Component& c : labels.components) {
        const double d = cone_start_range(summarize(c, rv).min_range_m, 0.05) -
                         cone_start_of(summarize(c, rv, av).min_start_m);
        EXPECT_GE(d, -1e-9);
        ++objects;
        sum_object += d;
        max_object = std::max(max_object, d);
      }
      std::vector<std::unique_ptr<Cone>> rule_pieces[kRules];
      std::vector<double> starts[kRules];
      for (int q = 0; q < kRules; ++q)
        tiled_pieces(labels, r.classes, rv, rig.cam.amplitude(), q == 0 ? nullptr : &margins[q],
                     builder, rule_pieces[q], starts[q]);
      for (std::size_t i = 0; i < starts[0].size(); ++i) {
        ++pieces;
        for (int q = 0; q < kRules; ++q) {
          ASSERT_EQ(starts[q].size(), starts[0].size());
          sum_piece[q] += starts[0][i] - starts[q][i];
          max_piece[q] = std::max(max_piece[q], starts[0][i] - starts[q][i]);
        }
      }
      const double truth = rig.world.truth().min_distance_m;
      if (!std::isfinite(truth) || truth <= 0) continue;
      ASSERT_TRUE(robot::forward_kinematics(
          rig.world.robot_model(), std::span<const double>(rig.joints.q.data(), rig.joints.dof),
          poses));
      ASSERT_TRUE(robot::world_geometry(rig.world.robot_model(), poses, geometry));
      ASSERT_TRUE(build_safety_zone(geometry, 0.0, zone));
      const auto distance = [&](const std::vector<std::unique_ptr<Cone>>& detected,
                                bool detected_only) {
        std::vector<const geo::Polytope*> hulls;
        std::vector<wire::ObjectKind> kinds;
        for (const auto& c : detected) {
          hulls.push_back(c.get());
          kinds.push_back(wire::ObjectKind::kDetected);
        }
        for (std::size_t i = 0; i < occ.hulls.size(); ++i) {
          if (occ.kinds[i] == wire::ObjectKind::kDetected) continue;
          hulls.push_back(occ.hulls[i]);
          kinds.push_back(occ.kinds[i]);
        }
        return minimum_distance(zone, hulls, kinds, detected_only).distance;
      };
      double d[kRules], det[kRules];
      bool all_finite = true;
      for (int q = 0; q < kRules; ++q) {
        d[q] = distance(rule_pieces[q], false);
        det[q] = distance(rule_pieces[q], true);
        all_finite = all_finite && std::isfinite(det[q]);
      }
      // The rebuilt k = 5 pieces are the pipeline's: the same distance as it reported.
      matched += std::abs(d[kRules - 1] - static_cast<double>(r.distance.distance)) < 1e-5;
      EXPECT_LE(r.distance.distance, truth + 1e-6);
      ++frames;
      for (int q = 0; q < kRules; ++q)
        sum_d[q] += std::min(d[q], truth) / truth;
      if (all_finite) {
        ++det_frames;
        for (int q = 0; q < kRules; ++q) {
          sum_det[q] += det[q];
          lower_det[q] += det[q] < det[0] - 1e-6;
        }
      }
    }
    const double nf = std::max(frames, 1), np = std::max(pieces, 1), nd = std::max(det_frames, 1);
    std::printf(
        "demo %s, %d frames, %d objects, %d pieces: k = 5 starts each object earlier than the old "
        "rule by %.3f m mean, %.3f m at most; rebuilt pieces give the pipeline's level-5 distance "
        "in %d of %d frames\n",
        rig.world.scenario().cameras[camera].id.c_str(), frames, objects, pieces,
        sum_object / std::max(objects, 1), max_object, matched, frames);
    for (int q = 0; q < kRules; ++q)
      std::printf(
          "  %-10s: pieces start earlier by %.3f m mean (%.3f max); level-5 reported / true "
          "%.4f; closest detected object %.3f m mean (lower than old in %d of %d frames)\n",
          names[q], sum_piece[q] / np, max_piece[q], sum_d[q] / nf, sum_det[q] / nd, lower_det[q],
          det_frames);
    EXPECT_GT(frames, 10);
    EXPECT_GT(objects, frames);
    // The rebuilt pieces are the pipeline's (else the other rules' figures mean nothing).
    EXPECT_GE(matched * 10, frames * 9);
  }
}

}  // namespace
}  // namespace vigil::pipeline::test
