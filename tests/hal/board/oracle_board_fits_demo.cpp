// The sim-host board's capacities fit the demo scenario with margin, measured with the real A.a
// segmentation and A.b labelling on the simulator's frames and against its ground truth (the
// independent oracle: how many pixels the robot and the objects cover in each camera). Sampled
// every 0.5 s (PMD) and 1 s (colour) over the whole 20 s run; a capacity must exceed 1.5 x the
// largest need seen. Host-only (a long run in the debug build).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "hal/board/board_config.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::board {
namespace {

using namespace vigil::pipeline;
using pipeline::test::SimCamera;

constexpr double kMargin = 1.5;

struct Need {
  std::size_t objects = 0, unseen = 0, hull = 0;
  std::uint32_t pixels = 0, truth_pixels = 0;
};

void update(Need& need, const LabellingResult& r, bool unseen) {
  ASSERT_TRUE(r.ok);
  EXPECT_FALSE(r.object_overflow);
  EXPECT_FALSE(r.pixel_overflow);
  EXPECT_FALSE(r.hull_overflow);
  (unseen ? need.unseen : need.objects) =
      std::max(unseen ? need.unseen : need.objects, r.components.size());
  for (const Component& c : r.components) {
    need.pixels = std::max(need.pixels, c.pixel_count);
    need.hull = std::max(need.hull, c.silhouette.size());
  }
}

TEST(SimHostBoard, CapacitiesFitTheDemoWithMargin) {
  const BoardConfig board =
      load_board((std::filesystem::path(VIGIL_SOURCE_DIR) / "boards/sim-host/board.yaml").string());
  sim::World world(sim::load_scenario(pipeline::test::demo_scenario()));
  const std::uint64_t seed = world.scenario().seed;
  for (std::size_t ci = 0; ci < world.cameras().size(); ++ci) {
    SimCamera cam(world, ci);
    const Capacities& cap =
        board.capacities(cam.depth() ? cam::SensorType::kPmd : cam::SensorType::kColour);
    const int w = cam.width(), h = cam.height();
    std::vector<std::uint8_t> classes(static_cast<std::size_t>(w) * h), invalid(classes.size());
    Labeller objects({w, h, cap.max_objects, cap.max_pixels_per_object, cap.max_hull_vertices});
    Labeller unseen(
        {w, h, cap.max_unseen_objects, cap.max_pixels_per_object, cap.max_hull_vertices});
    std::unique_ptr<DepthSegmenter> depth;
    std::unique_ptr<ColourSegmenter> colour;
    // The learners' and segmenters' defaults: what the pipeline runs with.
    if (cam.depth()) {
      depth = std::make_unique<DepthSegmenter>(pipeline::test::learn_depth(cam, seed),
                                               DepthSegmentParams{});
    } else {
      colour = std::make_unique<ColourSegmenter>(pipeline::test::learn_colour(cam, seed),
                                                 ColourSegmentParams{});
    }
    Need need;
    const int step = cam.depth() ? 5 : 30;
    for (int k = 0; static_cast<double>(k) / cam.fps() < world.scenario().duration_s; k += step) {
      const double t = static_cast<double>(k) / cam.fps();
      world.set_time(t);
      cam.render(world.scene(), seed, static_cast<std::uint64_t>(k), t);
      std::uint32_t covered = 0;
      for (const std::uint16_t id : cam.truth())
        covered += id >= sim::kTruthRobot;
      need.truth_pixels = std::max(need.truth_pixels, covered);
      const ImageView<std::uint8_t> view(w, h, classes);
      if (depth) {
        depth->segment(cam.depth_frame(), view);
      } else {
        colour->segment(cam.bayer_frame(), view);
      }
      update(need, objects.label(view), false);
      if (depth) {  // unseen regions: the components of invalid depth
        for (std::size_t i = 0; i < classes.size(); ++i)
          invalid[i] = classes[i] == kInvalid ? kForeground : kBackground;
        update(need, unseen.label({w, h, invalid}), true);
      }
    }
    std::printf(
        "camera %zu (%s): objects <= %zu / %d, unseen <= %zu / %d, pixels <= %u "
        "(robot + objects cover <= %u) / %d, hull corners <= %zu / %d\n",
        ci, cam.depth() ? "pmd" : "colour", need.objects, cap.max_objects, need.unseen,
        cap.max_unseen_objects, need.pixels, need.truth_pixels, cap.max_pixels_per_object,
        need.hull, cap.max_hull_vertices);
    EXPECT_GT(need.objects, 0u) << "the path was exercised";
    EXPECT_GE(cap.max_objects, kMargin * static_cast<double>(need.objects)) << ci;
    EXPECT_GE(cap.max_unseen_objects, kMargin * static_cast<double>(need.unseen)) << ci;
    EXPECT_GE(cap.max_pixels_per_object, kMargin * static_cast<double>(need.pixels)) << ci;
    EXPECT_GE(cap.max_pixels_per_object, static_cast<int>(need.truth_pixels)) << ci;
    EXPECT_GE(cap.max_hull_vertices, kMargin * static_cast<double>(need.hull)) << ci;
  }
}

}  // namespace
}  // namespace vigil::board
