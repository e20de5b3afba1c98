// A.a colour: the Bayer background model on synthetic mosaics with known values and noise; no
// foreground under global illumination changes (and plenty without the gain compensation, so
// the test can fail); objects found whole, also one that differs in a single channel; a large
// object does not fool the gain; limits flagged; bad input rejected.
#include "shared/pipeline/colour_background.hpp"

#include <gtest/gtest.h>

#include "tests/shared/pipeline/pipeline_test_util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace vigil::pipeline {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;
constexpr std::size_t kN = static_cast<std::size_t>(kW) * kH;

using testutil::Gauss;

// Background of each Bayer site: a texture in 40..199 DN.
double background(int x, int y) {
  return 40.0 + (x * 37 + y * 91) % 160;
}
int channel(int x, int y) {
  return (y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2);
}

using Mosaic = std::vector<std::uint8_t>;

std::uint8_t quantise(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

// The background under gain g with sensor noise sigma.
Mosaic frame(Gauss& n, double gain, double sigma = 1.5) {
  Mosaic m(kN);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      m[static_cast<std::size_t>(y) * kW + x] = quantise(gain * background(x, y) + sigma * n());
  return m;
}

// Paints an object of linear colour rgb over [x0, x1) x [y0, y1), under gain g, with noise.
void paint(Mosaic& m, Gauss& n, int x0, int y0, int x1, int y1, const double (&rgb)[3], double gain,
           double sigma = 1.5) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      m[static_cast<std::size_t>(y) * kW + x] = quantise(gain * rgb[channel(x, y)] + sigma * n());
}

struct Trained {
  ColourBackgroundModel model;
  std::vector<double> gains;  // applied to the training frames
};

Trained train(std::uint32_t seed = 1) {
  Gauss n(seed);
  std::mt19937 rng(seed);
  Trained t;
  ColourBackgroundLearner l(kW, kH);
  for (int k = 0; k < 16; ++k) {
    const double g = 1.0 + 0.02 * (static_cast<double>(rng() % 1001) / 1000.0 - 0.5);  // +-1 %
    t.gains.push_back(g);
    const Mosaic m = frame(n, g);
    l.add({kW, kH, m});
  }
  t.model = l.finish();
  return t;
}

int count_foreground(const Mosaic& mask) {
  return static_cast<int>(std::count(mask.begin(), mask.end(), kForeground));
}

TEST(ColourBackground, LearnsBackgroundNoiseAndTrainingGains) {
  const Trained t = train();
  ASSERT_EQ(t.model.mean_dn.size(), kN);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      EXPECT_NEAR(t.model.mean_dn[i], background(x, y), 0.015 * background(x, y) + 1.0);
      EXPECT_GE(t.model.sigma_dn[i], 1.0f);  // the floor
      EXPECT_LT(t.model.sigma_dn[i], 3.5f);
    }
  // Gains are estimated relative to the training median: each ratio to the applied gain is the
  // same constant (to the precision of a median of 192 ratios of about 2 % noise each).
  ASSERT_EQ(t.model.training_gain.size(), 16u);
  const double c = t.model.training_gain[0] / t.gains[0];
  for (std::size_t k = 0; k < 16; ++k)
    EXPECT_NEAR(t.model.training_gain[k] / t.gains[k], c, 0.006) << k;  // 192 samples here
}

TEST(ColourBackground, GlobalGainChangeGivesNoForeground) {
  const Trained t = train();
  ColourSegmenter seg(t.model, ColourSegmentParams{});
  EXPECT_GT(seg.gain_samples(), 64u);
  Gauss n(2);
  Mosaic mask(kN, 99);
  for (const double g : {0.85, 0.92, 1.0, 1.06, 1.12, 1.2}) {
    const Mosaic m = frame(n, g);
    const SegmentStats st = seg.segment({kW, kH, m}, {kW, kH, mask});
    ASSERT_TRUE(st.ok);
    EXPECT_EQ(count_foreground(mask), 0) << "gain " << g;
    EXPECT_EQ(st.foreground, 0u);
    EXPECT_EQ(st.background, kN);
    EXPECT_NEAR(st.gain, g, 0.01 * g) << "gain " << g;
    EXPECT_FALSE(st.gain_clamped);
    EXPECT_FALSE(st.gain_unreliable);
  }
  // Without the compensation (the gain pinned near 1) the same change is "foreground".
  ColourSegmentParams pinned;
  pinned.max_gain_change = 0.001f;
  ColourSegmenter naive(t.model, pinned);
  const Mosaic m = frame(n, 1.12);
  const SegmentStats st = naive.segment({kW, kH, m}, {kW, kH, mask});
  EXPECT_TRUE(st.gain_clamped);
  EXPECT_GT(count_foreground(mask), static_cast<int>(kN / 4));
  EXPECT_EQ(naive.counters().gain_clamped_frames, 1u);
}

TEST(ColourBackground, ObjectIsFoundWholeAtQuadResolution) {
  const Trained t = train();
  ColourSegmentParams p;
  p.morphology.closing = false;  // the raw per-quad result
  ColourSegmenter seg(t.model, p);
  Gauss n(3);
  Mosaic m = frame(n, 1.04);
  const double rgb[3] = {235, 235, 10};   // far from every background value (40..199)
  paint(m, n, 13, 7, 23, 17, rgb, 1.04);  // odd corner: quads 12..23 x 6..17
  Mosaic mask(kN);
  const SegmentStats st = seg.segment({kW, kH, m}, {kW, kH, mask});
  ASSERT_TRUE(st.ok);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool in_quads = x >= 12 && x < 24 && y >= 6 && y < 18;
      const std::uint8_t c = mask[static_cast<std::size_t>(y) * kW + x];
      if (x >= 13 && x < 23 && y >= 7 && y < 17) {
        EXPECT_EQ(c, kForeground) << x << "," << y;
      }
      if (!in_quads) {
        EXPECT_EQ(c, kBackground) << x << "," << y;
      }
    }
  EXPECT_EQ(st.foreground, static_cast<std::uint32_t>(count_foreground(mask)));
}

TEST(ColourBackground, SingleChannelDifferenceGivesASolidMask) {
  const Trained t = train();
  ColourSegmentParams p;
  p.morphology.closing = false;
  ColourSegmenter seg(t.model, p);
  Gauss n(4);
  Mosaic m = frame(n, 1.0);
  // Blue sites +60 DN, red and green exactly the background: only 1 site in 4 differs, at odd
  // row and column, so both the row and the column neighbours take it from there.
  for (int y = 20; y < 30; ++y)
    for (int x = 30; x < 44; ++x)
      if (channel(x, y) == 2)
        m[static_cast<std::size_t>(y) * kW + x] = quantise(background(x, y) + 60.0 + 1.5 * n());
  Mosaic mask(kN);
  ASSERT_TRUE(seg.segment({kW, kH, m}, {kW, kH, mask}).ok);
  for (int y = 20; y < 30; ++y)
    for (int x = 30; x < 44; ++x)
      EXPECT_EQ(mask[static_cast<std::size_t>(y) * kW + x], kForeground) << x << "," << y;
  EXPECT_EQ(count_foreground(mask), 10 * 14);
}

TEST(ColourBackground, TinyObjectIsFound) {
  const Trained t = train();
  ColourSegmenter seg(t.model, ColourSegmentParams{});
  Gauss n(5);
  Mosaic m = frame(n, 0.97);
  const double grey[3] = {20, 20, 20};
  paint(m, n, 31, 21, 34, 24, grey, 0.97);  // 3x3 pixels at an odd corner
  Mosaic mask(kN);
  ASSERT_TRUE(seg.segment({kW, kH, m}, {kW, kH, mask}).ok);
  for (int y = 21; y < 24; ++y)
    for (int x = 31; x < 34; ++x)
      EXPECT_EQ(mask[static_cast<std::size_t>(y) * kW + x], kForeground) << x << "," << y;
  EXPECT_LE(count_foreground(mask), 4 * 4);  // its quads, nothing else
}

TEST(ColourBackground, LargeObjectDoesNotMoveTheGain) {
  const Trained t = train();
  ColourSegmenter seg(t.model, ColourSegmentParams{});
  Gauss n(6);
  Mosaic m = frame(n, 1.1);
  const double dark[3] = {25, 30, 28};
  paint(m, n, 0, 0, 20, kH, dark, 1.1);  // 31 % of the image, 3 of 8 gain sample columns
  Mosaic mask(kN);
  const SegmentStats st = seg.segment({kW, kH, m}, {kW, kH, mask});
  ASSERT_TRUE(st.ok);
  EXPECT_NEAR(st.gain, 1.1, 0.015);
  for (int y = 0; y < kH; ++y)
    for (int x = 22; x < kW; ++x)  // beyond the object's quads and the closing's reach
      EXPECT_EQ(mask[static_cast<std::size_t>(y) * kW + x], kBackground) << x << "," << y;
}

TEST(ColourBackground, GainBeyondTheLimitIsClampedAndFlagged) {
  const Trained t = train();
  ColourSegmenter seg(t.model, ColourSegmentParams{});
  Gauss n(7);
  const Mosaic m = frame(n, 1.5);
  Mosaic mask(kN);
  const SegmentStats st = seg.segment({kW, kH, m}, {kW, kH, mask});
  ASSERT_TRUE(st.ok);
  EXPECT_TRUE(st.gain_clamped);
  EXPECT_DOUBLE_EQ(st.gain, 1.25);
  EXPECT_GT(st.foreground, 0u);  // visible, not silently absorbed
}

TEST(ColourBackground, DarkSceneHasNoReliableGain) {
  ColourBackgroundModel dark;
  dark.width = kW;
  dark.height = kH;
  dark.mean_dn.assign(kN, 5.0f);  // below gain_min_dn: no gain samples
  dark.sigma_dn.assign(kN, 1.0f);
  ColourSegmenter seg(dark, ColourSegmentParams{});
  EXPECT_EQ(seg.gain_samples(), 0u);
  const Mosaic m(kN, 5);
  Mosaic mask(kN);
  const SegmentStats st = seg.segment({kW, kH, m}, {kW, kH, mask});
  EXPECT_TRUE(st.gain_unreliable);
  EXPECT_EQ(st.gain, 1.0);
  EXPECT_EQ(st.foreground, 0u);
}

TEST(ColourBackground, RejectsBadFramesConservatively) {
  const Trained t = train();
  ColourSegmenter seg(t.model, ColourSegmentParams{});
  const Mosaic small(kN - 2, 100);
  Mosaic mask(kN, kForeground);
  SegmentStats st = seg.segment({kW, kH, small}, {kW, kH, mask});
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.invalid, kN);
  for (const auto v : mask)
    EXPECT_EQ(v, kInvalid);
  Gauss n(8);
  const Mosaic m = frame(n, 1.0);
  Mosaic wrong(kN - kW * 2, 7);
  EXPECT_FALSE(seg.segment({kW, kH, m}, {kW, kH - 2, wrong}).ok);
  for (const auto v : wrong)
    EXPECT_EQ(v, 7);
  EXPECT_EQ(seg.counters().rejected_frames, 2u);
}

TEST(ColourBackground, SegmentationIsDeterministic) {
  const Trained t = train();
  ColourSegmenter seg(t.model, ColourSegmentParams{});
  Gauss n(9);
  Mosaic m = frame(n, 1.03);
  const double rgb[3] = {100, 200, 50};
  paint(m, n, 5, 5, 20, 30, rgb, 1.03);
  Mosaic a(kN), b(kN);
  seg.segment({kW, kH, m}, {kW, kH, a});
  seg.segment({kW, kH, m}, {kW, kH, b});
  EXPECT_EQ(a, b);
}

TEST(ColourBackground, LearnerAndSegmenterRejectBadParameters) {
  EXPECT_THROW(ColourBackgroundLearner(63, 48), std::invalid_argument);  // odd: no RGGB quads
  EXPECT_THROW(ColourBackgroundLearner(64, 0), std::invalid_argument);
  ColourLearnParams lp;
  lp.frames = 0;
  EXPECT_THROW(ColourBackgroundLearner(64, 48, lp), std::invalid_argument);
  lp = {};
  lp.min_sigma_dn = -1.0f;
  EXPECT_THROW(ColourBackgroundLearner(64, 48, lp), std::invalid_argument);
  lp = {};
  lp.frames = 1;
  ColourBackgroundLearner l(kW, kH, lp);
  EXPECT_THROW(l.finish(), std::logic_error);
  const Mosaic short_frame(kN - 1);
  EXPECT_THROW(l.add({kW, kH, short_frame}), std::invalid_argument);
  Gauss n(10);
  const Mosaic m = frame(n, 1.0);
  l.add({kW, kH, m});
  EXPECT_THROW(l.add({kW, kH, m}), std::invalid_argument);  // full
  const ColourBackgroundModel model = l.finish();

  auto rejects = [&](auto change) {
    ColourSegmentParams p;
    change(p);
    EXPECT_THROW(ColourSegmenter(model, p), std::invalid_argument);
  };
  rejects([](ColourSegmentParams& p) { p.k_sigma = -1.0f; });
  rejects([](ColourSegmentParams& p) { p.rel_tolerance = 1.5f; });
  rejects([](ColourSegmentParams& p) { p.max_gain_change = 0.0f; });
  rejects([](ColourSegmentParams& p) { p.max_gain_change = 1.0f; });
  rejects([](ColourSegmentParams& p) { p.gain_min_dn = 1.0f; });
  rejects([](ColourSegmentParams& p) { p.gain_grid_step = 0; });
  rejects([](ColourSegmentParams& p) { p.morphology.dilate_px = 9; });
  ColourBackgroundModel broken = model;
  broken.sigma_dn.pop_back();
  EXPECT_THROW(ColourSegmenter(broken, ColourSegmentParams{}), std::invalid_argument);
  broken = model;
  broken.mean_dn[3] = 300.0f;
  EXPECT_THROW(ColourSegmenter(broken, ColourSegmentParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace vigil::pipeline
