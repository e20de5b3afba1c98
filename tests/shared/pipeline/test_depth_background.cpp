// A.a depth: the background model on synthetic frames with known noise (a slanted plane, a
// quiet and a noisy region), invalid and never-valid pixels, a disturbance passing during
// training; the foreground margin; the amplitude cue; the median option; rejection of bad input.
#include "shared/pipeline/depth_background.hpp"

#include <gtest/gtest.h>

#include "tests/shared/pipeline/pipeline_test_util.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace vigil::pipeline {
namespace {

constexpr int kW = 40;
constexpr int kH = 30;
constexpr std::size_t kN = static_cast<std::size_t>(kW) * kH;

using testutil::Gauss;

// The synthetic cell: a plane 3 m + 1 cm per column, noise 1 cm (x < 27) or 5 cm (x >= 27);
// amplitude 0.3 with 0.004 noise. Pixels (0,0) and (2,0) read invalid (as in training, below).
float true_range(int x, int) {
  return 3.0f + 0.01f * static_cast<float>(x);
}
float true_sigma(int x, int) {
  return x < 27 ? 0.01f : 0.05f;
}

struct Frame {
  std::vector<float> range = std::vector<float>(kN);
  std::vector<std::uint8_t> valid = std::vector<std::uint8_t>(kN, 1);
  std::vector<float> amplitude = std::vector<float>(kN);
  DepthFrame view(bool with_amplitude = true) const {
    return {kW, kH, range, valid,
            with_amplitude ? std::span<const float>(amplitude) : std::span<const float>()};
  }
  float& r(int x, int y) { return range[static_cast<std::size_t>(y) * kW + x]; }
  std::uint8_t& v(int x, int y) { return valid[static_cast<std::size_t>(y) * kW + x]; }
  float& a(int x, int y) { return amplitude[static_cast<std::size_t>(y) * kW + x]; }
};

Frame background_frame(Gauss& g, double noise_scale = 1.0) {
  Frame f;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      f.r(x, y) = static_cast<float>(true_range(x, y) + noise_scale * true_sigma(x, y) * g());
      f.a(x, y) = static_cast<float>(0.3 + noise_scale * 0.004 * g());
    }
  f.v(0, 0) = 0;
  f.v(2, 0) = 0;
  return f;
}

// Training frame k of 64: pixel (0,0) never valid, (1,0) valid in even frames, (2,0) in 10
// frames only, and a disturbance at 1.5 m over (10..12, 10..12) in 20 % of the frames.
Frame training_frame(Gauss& g, int k, double noise_scale = 1.0) {
  Frame f = background_frame(g, noise_scale);
  f.v(0, 0) = 0;
  f.r(0, 0) = 0.0f;
  f.v(1, 0) = k % 2 == 0;
  f.v(2, 0) = k < 10;
  if (k % 5 == 0)
    for (int y = 10; y <= 12; ++y)
      for (int x = 10; x <= 12; ++x)
        f.r(x, y) = 1.5f;
  return f;
}

DepthBackgroundModel learn(std::uint32_t seed = 1, double noise_scale = 1.0,
                           DepthLearnParams p = {}) {
  Gauss g(seed);
  DepthBackgroundLearner l(kW, kH, p);
  for (int k = 0; k < p.frames; ++k)
    l.add(training_frame(g, k, noise_scale).view());
  EXPECT_TRUE(l.full());
  return l.finish();
}

DepthSegmentParams range_only() {
  DepthSegmentParams p;
  p.use_amplitude = false;
  p.morphology.closing = false;
  return p;
}

std::uint8_t at(const std::vector<std::uint8_t>& c, int x, int y) {
  return c[static_cast<std::size_t>(y) * kW + x];
}

TEST(DepthBackground, LearnsTheMedianAndARobustNoise) {
  const DepthBackgroundModel m = learn();
  ASSERT_EQ(m.width, kW);
  EXPECT_EQ(m.frames, 64);
  for (int y = 1; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      ASSERT_TRUE(m.known(i));
      if (x >= 10 && x <= 12 && y >= 10 && y <= 12) continue;  // the disturbance, below
      // Median of 64 samples: standard error 1.25 sigma / 8.
      EXPECT_NEAR(m.range_m[i], true_range(x, y), 0.8 * true_sigma(x, y)) << x << "," << y;
      EXPECT_NEAR(m.sigma_m[i], true_sigma(x, y), 0.5 * true_sigma(x, y)) << x << "," << y;
      EXPECT_NEAR(m.amplitude[i], 0.3, 0.004);
      EXPECT_GE(m.amplitude_sigma[i], 0.004f);  // the floor
    }
  // The disturbance in 13 of 64 frames moves neither the median nor (much) the noise.
  for (int y = 10; y <= 12; ++y)
    for (int x = 10; x <= 12; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      EXPECT_NEAR(m.range_m[i], true_range(x, y), 0.01);
      EXPECT_LT(m.sigma_m[i], 2.0f * true_sigma(x, y));
    }
}

TEST(DepthBackground, NeverOrRarelyValidPixelsHaveAnUnknownBackground) {
  const DepthBackgroundModel m = learn();
  EXPECT_EQ(m.valid_frames[0], 0);
  EXPECT_FALSE(m.known(0));
  EXPECT_EQ(m.valid_frames[1], 32);  // invalid half the time: still known
  EXPECT_TRUE(m.known(1));
  EXPECT_NEAR(m.range_m[1], true_range(1, 0), 0.01);
  EXPECT_EQ(m.valid_frames[2], 10);  // below min_valid_frames = 16
  EXPECT_FALSE(m.known(2));
  EXPECT_EQ(m.range_m[2], 0.0f);
}

TEST(DepthBackground, ClassifiesForegroundBackgroundAndInvalid) {
  DepthSegmenter seg(learn(), range_only());
  Gauss g(99);
  Frame f = background_frame(g, 0.0);      // noise-free run-time frame: exact margins below
  f.r(5, 5) = true_range(5, 5) - 0.5f;     // far in front: foreground
  f.r(6, 5) = true_range(6, 5) - 0.02f;    // inside the margin (4 sigma, >= 3 cm): background
  f.r(7, 5) = true_range(7, 5) - 0.08f;    // beyond it: foreground
  f.r(30, 5) = true_range(30, 5) - 0.06f;  // noisy region, margin 20 cm: background
  f.r(31, 5) = true_range(31, 5) - 0.5f;   // foreground
  f.r(8, 5) = true_range(8, 5) + 1.0f;     // behind the background: background
  f.v(9, 5) = 0;                           // invalid flag
  f.r(10, 6) = std::numeric_limits<float>::quiet_NaN();  // flagged valid, but unusable
  f.r(11, 6) = std::numeric_limits<float>::infinity();
  f.r(12, 6) = 0.0f;
  f.r(13, 6) = -1.0f;
  f.v(0, 0) = 1;  // never valid in training, valid now: foreground (unknown background)
  f.r(0, 0) = 5.0f;
  // (2,0): unknown background and invalid: invalid
  std::vector<std::uint8_t> c(kN, 77);
  const SegmentStats st = seg.segment(f.view(false), {kW, kH, c});
  ASSERT_TRUE(st.ok);
  EXPECT_EQ(at(c, 5, 5), kForeground);
  EXPECT_EQ(at(c, 6, 5), kBackground);
  EXPECT_EQ(at(c, 7, 5), kForeground);
  EXPECT_EQ(at(c, 30, 5), kBackground);
  EXPECT_EQ(at(c, 31, 5), kForeground);
  EXPECT_EQ(at(c, 8, 5), kBackground);
  EXPECT_EQ(at(c, 9, 5), kInvalid);
  for (int x = 10; x <= 13; ++x)
    EXPECT_EQ(at(c, x, 6), kInvalid) << x;
  EXPECT_EQ(at(c, 0, 0), kForeground);
  EXPECT_EQ(at(c, 2, 0), kInvalid);
  EXPECT_EQ(st.foreground, 4u);
  EXPECT_EQ(st.invalid, 6u);
  EXPECT_EQ(st.background, kN - 10);
  EXPECT_EQ(st.bad_values, 4u);
  EXPECT_EQ(st.unknown_background, 1u);
  EXPECT_EQ(seg.counters().bad_values, 4u);
  EXPECT_EQ(seg.counters().frames, 1u);
}

TEST(DepthBackground, MinimumMarginAppliesWhenTheNoiseIsSmall) {
  // Noise-free training: sigma is the 2 mm floor, so max(4 x 2 mm, 3 cm) = 3 cm decides.
  const DepthBackgroundModel m = learn(1, 0.0);
  EXPECT_FLOAT_EQ(m.sigma_m[kW * 5 + 5], 0.002f);
  DepthSegmenter seg(m, range_only());
  const float thr = seg.foreground_threshold()[kW * 5 + 5];
  EXPECT_NEAR(thr, true_range(5, 5) - 0.03f, 1e-6);
  Gauss g(3);
  Frame f = background_frame(g, 0.0);
  f.r(5, 5) = true_range(5, 5) - 0.031f;
  f.r(6, 5) = true_range(6, 5) - 0.029f;
  std::vector<std::uint8_t> c(kN);
  ASSERT_TRUE(seg.segment(f.view(false), {kW, kH, c}).ok);
  EXPECT_EQ(at(c, 5, 5), kForeground);
  EXPECT_EQ(at(c, 6, 5), kBackground);
}

TEST(DepthBackground, FewFalsePositivesOnFreshBackgroundFrames) {
  DepthSegmentParams p;  // defaults: amplitude cue and closing on
  DepthSegmenter seg(learn(), p);
  Gauss g(1234);
  std::vector<std::uint8_t> c(kN);
  std::uint64_t fg = 0, total = 0;
  for (int k = 0; k < 100; ++k) {
    const Frame f = background_frame(g);
    const SegmentStats st = seg.segment(f.view(), {kW, kH, c});
    ASSERT_TRUE(st.ok);
    fg += st.foreground;
    total += kN;
  }
  EXPECT_LT(static_cast<double>(fg) / static_cast<double>(total), 1e-3);
}

TEST(DepthBackground, AmplitudeFindsAnObjectWithinTheRangeMargin) {
  const DepthBackgroundModel m = learn();
  DepthSegmentParams p = range_only();
  p.use_amplitude = true;
  DepthSegmenter with(m, p);
  DepthSegmenter without(m, range_only());
  Gauss g(5);
  Frame f = background_frame(g, 0.0);
  f.a(5, 5) = 0.2f;   // darker surface lying on the background: amplitude only
  f.a(6, 5) = 0.45f;  // brighter
  f.a(7, 5) = 0.31f;  // within 4 x 0.004 + 5 % of 0.3 = 0.031: background
  f.a(8, 5) = std::numeric_limits<float>::quiet_NaN();  // conservative
  std::vector<std::uint8_t> c(kN);
  const SegmentStats st = with.segment(f.view(), {kW, kH, c});
  ASSERT_TRUE(st.ok);
  EXPECT_EQ(at(c, 5, 5), kForeground);
  EXPECT_EQ(at(c, 6, 5), kForeground);
  EXPECT_EQ(at(c, 7, 5), kBackground);
  EXPECT_EQ(at(c, 8, 5), kForeground);
  EXPECT_EQ(st.amplitude_only, 3u);
  ASSERT_TRUE(without.segment(f.view(false), {kW, kH, c}).ok);
  EXPECT_EQ(at(c, 5, 5), kBackground);
  // use_amplitude without an amplitude image in the frame: the frame is rejected.
  EXPECT_FALSE(with.segment(f.view(false), {kW, kH, c}).ok);
}

TEST(DepthBackground, ClosingFillsAHoleInAnObject) {
  DepthSegmentParams p = range_only();
  p.morphology.closing = true;
  DepthSegmenter seg(learn(), p);
  Gauss g(6);
  Frame f = background_frame(g, 0.0);
  for (int y = 10; y < 15; ++y)
    for (int x = 10; x < 15; ++x)
      f.r(x, y) = 1.0f;
  f.r(12, 12) = true_range(12, 12);  // a pixel that reads the background
  std::vector<std::uint8_t> c(kN);
  const SegmentStats st = seg.segment(f.view(false), {kW, kH, c});
  EXPECT_EQ(at(c, 12, 12), kForeground);
  EXPECT_EQ(st.morphology_added, 1u);
  EXPECT_EQ(st.foreground, 25u);
}

TEST(DepthBackground, MedianOptionRemovesASingleOutlier) {
  DepthLearnParams lp;
  lp.median3x3 = true;
  const DepthBackgroundModel filtered = learn(1, 1.0, lp);
  EXPECT_TRUE(filtered.median3x3);
  DepthSegmentParams p = range_only();
  p.median3x3 = true;
  DepthSegmenter with(filtered, p);
  DepthSegmenter without(learn(), range_only());
  Gauss g(8);
  Frame f = background_frame(g, 0.0);
  f.r(20, 20) = 1.0f;  // one outlier
  std::vector<std::uint8_t> c(kN);
  ASSERT_TRUE(with.segment(f.view(false), {kW, kH, c}).ok);
  EXPECT_EQ(at(c, 20, 20), kBackground);
  EXPECT_EQ(with.filtered_range().size(), kN);
  ASSERT_TRUE(without.segment(f.view(false), {kW, kH, c}).ok);
  EXPECT_EQ(at(c, 20, 20), kForeground);
  EXPECT_TRUE(without.filtered_range().empty());
  // The filter setting must match the model's.
  EXPECT_THROW(DepthSegmenter(filtered, range_only()), std::invalid_argument);
}

TEST(DepthBackground, RejectsBadFramesConservatively) {
  DepthSegmenter seg(learn(), DepthSegmentParams{});
  Gauss g(9);
  const Frame f = background_frame(g);
  std::vector<std::uint8_t> c(kN, kForeground);
  // Frame of the wrong size: every pixel invalid (possibly occupied).
  const std::vector<float> short_range(kN - 1, 3.0f);
  DepthFrame bad = f.view();
  bad.range_m = short_range;
  SegmentStats st = seg.segment(bad, {kW, kH, c});
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.invalid, kN);
  for (const auto v : c)
    EXPECT_EQ(v, kInvalid);
  bad = f.view();
  bad.width = kW + 1;
  EXPECT_FALSE(seg.segment(bad, {kW, kH, c}).ok);
  // Output of the wrong size: nothing written.
  std::vector<std::uint8_t> small(kN - kW, 7);
  EXPECT_FALSE(seg.segment(f.view(), {kW, kH - 1, small}).ok);
  for (const auto v : small)
    EXPECT_EQ(v, 7);
  EXPECT_EQ(seg.counters().rejected_frames, 3u);
  EXPECT_EQ(seg.counters().frames, 3u);
}

TEST(DepthBackground, SegmentationIsDeterministic) {
  DepthSegmenter seg(learn(), DepthSegmentParams{});
  Gauss g(10);
  Frame f = background_frame(g);
  for (int y = 3; y < 9; ++y)
    for (int x = 3; x < 12; ++x)
      f.r(x, y) -= 0.4f;
  std::vector<std::uint8_t> a(kN), b(kN);
  seg.segment(f.view(), {kW, kH, a});
  seg.segment(f.view(), {kW, kH, b});
  EXPECT_EQ(a, b);
}

TEST(DepthBackground, LearnerAndSegmenterRejectBadParameters) {
  EXPECT_THROW(DepthBackgroundLearner(0, 5), std::invalid_argument);
  DepthLearnParams p;
  p.frames = 0;
  EXPECT_THROW(DepthBackgroundLearner(4, 4, p), std::invalid_argument);
  p = {};
  p.min_valid_frames = p.frames + 1;
  EXPECT_THROW(DepthBackgroundLearner(4, 4, p), std::invalid_argument);
  p = {};
  p.min_sigma_m = -1.0f;
  EXPECT_THROW(DepthBackgroundLearner(4, 4, p), std::invalid_argument);

  p = {};
  p.frames = 2;
  p.min_valid_frames = 1;
  DepthBackgroundLearner l(kW, kH, p);
  EXPECT_THROW(l.finish(), std::logic_error);
  Gauss g(11);
  const Frame f = background_frame(g);
  DepthFrame wrong = f.view();
  wrong.height = kH - 1;
  EXPECT_THROW(l.add(wrong), std::invalid_argument);
  l.add(f.view());
  EXPECT_THROW(l.add(f.view(false)), std::invalid_argument);  // amplitude in one, not the other
  l.add(f.view());
  EXPECT_THROW(l.add(f.view()), std::invalid_argument);  // full
  const DepthBackgroundModel m = l.finish();
  EXPECT_EQ(m.frames, 2);

  DepthSegmentParams s;
  s.k_sigma = -1.0f;
  EXPECT_THROW(DepthSegmenter(m, s), std::invalid_argument);
  s = {};
  s.min_margin_m = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(DepthSegmenter(m, s), std::invalid_argument);
  s = {};
  s.morphology.dilate_px = 9;
  EXPECT_THROW(DepthSegmenter(m, s), std::invalid_argument);
  DepthBackgroundModel broken = m;
  broken.sigma_m.pop_back();
  EXPECT_THROW(DepthSegmenter(broken, DepthSegmentParams{}), std::invalid_argument);
  broken = m;
  broken.range_m[5] = -2.0f;
  EXPECT_THROW(DepthSegmenter(broken, DepthSegmentParams{}), std::invalid_argument);
  broken = m;
  broken.amplitude.clear();  // learned without amplitude
  EXPECT_THROW(DepthSegmenter(broken, DepthSegmentParams{}), std::invalid_argument);
  EXPECT_NO_THROW(DepthSegmenter(broken, range_only()));
}

}  // namespace
}  // namespace vigil::pipeline
