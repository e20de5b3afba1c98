// Run-time threshold changes (the gateway's configuration message) must give exactly what a
// segmenter built with the new thresholds gives, without allocating.
#include <gtest/gtest.h>

#include "shared/pipeline/colour_background.hpp"
#include "shared/pipeline/depth_background.hpp"
#include "sim_frames.hpp"

namespace vigil::pipeline {
namespace {

using test::SimCamera;

TEST(RuntimeThresholds, DepthMarginChangeEqualsNewSegmenter) {
  sim::World world(sim::load_scenario(test::demo_scenario()));
  SimCamera cam(world, 0);
  ASSERT_TRUE(cam.depth());
  const DepthBackgroundModel model = test::learn_depth(cam, world.scenario().seed);
  DepthSegmenter changed(model, DepthSegmentParams{});
  ASSERT_TRUE(changed.set_range_margin(2.0f, 0.08f));
  EXPECT_FALSE(changed.set_range_margin(-1.0f, 0.08f));
  EXPECT_FALSE(changed.set_range_margin(2.0f, std::numeric_limits<float>::quiet_NaN()));
  DepthSegmentParams p;
  p.k_sigma = 2.0f;
  p.min_margin_m = 0.08f;
  DepthSegmenter fresh(model, p);
  const std::size_t n = static_cast<std::size_t>(cam.width()) * cam.height();
  std::vector<std::uint8_t> a(n), b(n);
  for (int k = 0; k < 5; ++k) {
    const double t = 9.0 + k * 0.1;
    world.set_time(t);
    cam.render(world.scene(), world.scenario().seed, static_cast<std::uint64_t>(90 + k), t);
    changed.segment(cam.depth_frame(), {cam.width(), cam.height(), a});
    fresh.segment(cam.depth_frame(), {cam.width(), cam.height(), b});
    ASSERT_EQ(a, b) << "frame " << k;
  }
  EXPECT_FLOAT_EQ(changed.params().k_sigma, 2.0f);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(changed.foreground_threshold()[i], fresh.foreground_threshold()[i]) << i;
  }
}

TEST(RuntimeThresholds, ColourThresholdChangeEqualsNewSegmenter) {
  sim::Scenario sc = sim::load_scenario(test::demo_scenario());
  sim::World world(std::move(sc));
  SimCamera cam(world, 2);
  ASSERT_FALSE(cam.depth());
  const ColourBackgroundModel model = test::learn_colour(cam, world.scenario().seed);
  ColourSegmenter changed(model, ColourSegmentParams{});
  ASSERT_TRUE(changed.set_threshold(3.0f, 20.0f));
  EXPECT_FALSE(changed.set_threshold(3.0f, 300.0f));
  ColourSegmentParams p;
  p.k_sigma = 3.0f;
  p.min_margin_dn = 20.0f;
  ColourSegmenter fresh(model, p);
  const std::size_t n = static_cast<std::size_t>(cam.width()) * cam.height();
  std::vector<std::uint8_t> a(n), b(n);
  world.set_time(10.0);
  cam.render(world.scene(), world.scenario().seed, 300, 10.0);
  changed.segment(cam.bayer_frame(), {cam.width(), cam.height(), a});
  fresh.segment(cam.bayer_frame(), {cam.width(), cam.height(), b});
  EXPECT_EQ(a, b);
  EXPECT_GT(std::count(a.begin(), a.end(), kForeground), 100);
}

}  // namespace
}  // namespace vigil::pipeline
