// The per-frame functions allocate nothing: segmentation (every option on) and labelling of
// simulator frames of both camera types, and labelling of worst-case masks (a checkerboard, an
// object overflow, truncated pixel lists, box silhouettes). Start-up (learning, construction)
// may allocate; from the first frame on, nothing does.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in pipeline_tests
// GCC 12 cannot see that the counter's operator new/delete pair malloc with free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <gtest/gtest.h>

#include <vector>

#include "shared/pipeline/mask_morphology.hpp"
#include "shared/pipeline/range_median.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline::test {
namespace {

MorphologyOptions everything() {
  return {true, true, 1};
}

TEST(Allocations, DepthSegmentationAndLabellingPerFrameAllocateNothing) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const std::uint64_t seed = world.scenario().seed;
  SimCamera cam(world, 0);
  ASSERT_TRUE(cam.depth());
  DepthLearnParams lp;
  lp.frames = 16;
  lp.median3x3 = true;
  DepthSegmentParams sp;
  sp.median3x3 = true;
  sp.morphology = everything();
  DepthSegmenter seg(learn_depth(cam, seed, lp), sp);
  Labeller labeller({cam.width(), cam.height(), 8, 500, 16});  // small: exercise overflow paths
  std::vector<std::uint8_t> classes(static_cast<std::size_t>(cam.width()) * cam.height());
  const ImageView<std::uint8_t> view(cam.width(), cam.height(), classes);
  LabellingParams params;
  params.min_pixels = 2;
  long long allocations = 0;
  std::uint32_t foreground = 0;
  for (int k = 0; k < 20; ++k) {
    const double t = 1.0 * k;
    world.set_time(t);
    cam.render(world.scene(), seed, static_cast<std::uint64_t>(k), t);
    const vigil::test::AllocationScope scope;
    const SegmentStats st = seg.segment(cam.depth_frame(), view);
    const LabellingResult& r = labeller.label(view, params);
    allocations += scope.count();
    ASSERT_TRUE(st.ok && r.ok);
    foreground += st.foreground;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(foreground, 0u);  // the robot at least: the path was exercised
  EXPECT_GT(labeller.counters().truncated_pixel_lists, 0u);
}

TEST(Allocations, ColourSegmentationAndLabellingPerFrameAllocateNothing) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const std::uint64_t seed = world.scenario().seed;
  SimCamera cam(world, 2);
  ASSERT_FALSE(cam.depth());
  ColourLearnParams lp;
  lp.frames = 4;
  ColourSegmentParams sp;
  sp.morphology = everything();
  ColourSegmenter seg(learn_colour(cam, seed, lp), sp);
  Labeller labeller({cam.width(), cam.height(), 4, 1000, 8});
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(cam.width()) * cam.height());
  const ImageView<std::uint8_t> view(cam.width(), cam.height(), mask);
  long long allocations = 0;
  for (int k = 0; k < 4; ++k) {
    const double t = 5.0 * k;
    world.set_time(t);
    cam.render(world.scene(), seed, static_cast<std::uint64_t>(k), t);
    const vigil::test::AllocationScope scope;
    const SegmentStats st = seg.segment(cam.bayer_frame(), view);
    const LabellingResult& r = labeller.label(view);
    allocations += scope.count();
    ASSERT_TRUE(st.ok && r.ok);
    EXPECT_GT(st.foreground, 0u);
  }
  EXPECT_EQ(allocations, 0);
}

TEST(Allocations, WorstCaseLabellingAndFiltersAllocateNothing) {
  const int w = 160, h = 120;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<std::uint8_t> checker(n), stripes(n, kBackground), full(n, kForeground);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      checker[static_cast<std::size_t>(y) * w + x] = (x + y) % 2 == 0 ? kForeground : kBackground;
      if (x % 3 == 0 && y % 3 == 0) stripes[static_cast<std::size_t>(y) * w + x] = kForeground;
    }
  Labeller labeller({w, h, 16, 100, 4});
  MaskMorphology morph(w, h);
  std::vector<float> range(n, 2.0f), filtered(n);
  std::vector<std::uint8_t> valid(n, 1);
  std::vector<std::uint8_t> work(n);
  const vigil::test::AllocationScope scope;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(labeller.label({w, h, checker}).components.size(), 1u);  // every row all runs
    EXPECT_TRUE(labeller.label({w, h, stripes}).object_overflow);      // 2,160 components
    EXPECT_TRUE(labeller.label({w, h, full}).pixel_overflow);
    work = checker;  // same size: no allocation
    morph.apply({w, h, work}, everything());
    median3x3_usable({w, h, range}, {w, h, valid}, {w, h, filtered});
  }
  EXPECT_EQ(scope.count(), 0);
  // The counter is live: start-up allocates.
  const vigil::test::AllocationScope startup;
  const Labeller another({w, h, 16, 100, 4});
  EXPECT_GT(startup.count(), 0);
}

}  // namespace
}  // namespace vigil::pipeline::test
