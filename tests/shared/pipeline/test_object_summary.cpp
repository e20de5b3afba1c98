// Per-object summaries and level-2 pixel lists from A.b's components, against values computed
// directly from the mask and the range image: the minimum range over all pixels also when the
// pixel list is truncated, the overflow flags, unusable ranges, and the reduction to the
// silhouette when a list does not fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "shared/pipeline/labelling.hpp"
#include "shared/pipeline/object_summary.hpp"

namespace vigil::pipeline {
namespace {

constexpr int kW = 40, kH = 30;

struct Scene {
  std::vector<std::uint8_t> mask = std::vector<std::uint8_t>(kW * kH, kBackground);
  std::vector<float> range = std::vector<float>(kW * kH, 9.0f);
  ImageView<const float> range_view() const { return {kW, kH, range}; }
};

// A 10x8 block with ranges 2.0 + 0.01 (x + y), its smallest at the far end of the raster order.
Scene block() {
  Scene s;
  for (int y = 10; y < 18; ++y)
    for (int x = 5; x < 15; ++x) {
      s.mask[static_cast<std::size_t>(y) * kW + x] = kForeground;
      s.range[static_cast<std::size_t>(y) * kW + x] = 2.0f + 0.01f * static_cast<float>(x + y);
    }
  s.range[static_cast<std::size_t>(17) * kW + 14] = 1.25f;  // the last pixel is the closest
  return s;
}

TEST(ObjectSummary, MinimumRangeCoversEveryPixelEvenWhenTheListIsTruncated) {
  Scene s = block();
  Labeller lab({kW, kH, 4, 20, 16});  // 20 < 80 pixels: truncated list
  const LabellingResult& r = lab.label({kW, kH, s.mask});
  ASSERT_EQ(r.components.size(), 1u);
  const Component& c = r.components[0];
  ASSERT_TRUE(c.pixels_truncated);
  const ObjectSummary sum = summarize(c, s.range_view());
  EXPECT_EQ(sum.pixel_count, 80u);
  EXPECT_EQ(sum.min_range_m, 1.25f);
  EXPECT_TRUE(sum.pixels_truncated);
  EXPECT_EQ(sum.flags, wire::object_flag::kMerged);
  // Colour: no range image.
  EXPECT_EQ(summarize(c, {}).min_range_m, std::numeric_limits<float>::infinity());
  // An unusable range makes the whole object's depth unknown.
  s.range[static_cast<std::size_t>(12) * kW + 7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(summarize(c, s.range_view()).min_range_m, 0.0f);
  s.range[static_cast<std::size_t>(12) * kW + 7] = -1.0f;
  EXPECT_EQ(summarize(c, s.range_view()).min_range_m, 0.0f);
  // A range image that does not cover the component (a caller error): unknown too.
  const ImageView<const float> narrow(10, kH, std::span(s.range).first(10 * kH));
  EXPECT_EQ(summarize(c, narrow).min_range_m, 0.0f);
}

TEST(ObjectSummary, FlagsMarkEveryOverflow) {
  Scene s;
  for (int i = 0; i < 5; ++i)  // five separate pixels, room for two objects: one merged
    s.mask[static_cast<std::size_t>(2 * i) * kW + 2 * i] = kForeground;
  Labeller lab({kW, kH, 2, 100, 16});
  const LabellingResult& r = lab.label({kW, kH, s.mask});
  ASSERT_EQ(r.components.size(), 2u);
  EXPECT_EQ(summarize(r.components[0], {}).flags, 0);
  EXPECT_EQ(summarize(r.components[1], {}).flags, wire::object_flag::kMerged);
  Scene disc;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (std::hypot(x - 20.0, y - 15.0) < 12.0)
        disc.mask[static_cast<std::size_t>(y) * kW + x] = kForeground;
  Labeller small_hull({kW, kH, 2, kW * kH, 4});
  const Component& k = small_hull.label({kW, kH, disc.mask}).components[0];
  ASSERT_TRUE(k.silhouette_is_box);
  EXPECT_EQ(summarize(k, {}).flags, wire::object_flag::kMerged);
}

TEST(ObjectSummary, PixelListsHoldEveryPixelOrTheSilhouetteWithTheMinimumRange) {
  Scene s = block();
  s.range[static_cast<std::size_t>(11) * kW + 6] = std::numeric_limits<float>::infinity();
  Labeller lab({kW, kH, 4, 20, 16});
  const Component& c = lab.label({kW, kH, s.mask}).components[0];
  const ObjectSummary sum = summarize(c, s.range_view());
  // Room for all 80: every pixel in raster order, with its range (unusable: 0).
  std::vector<wire::PixelSample> out(80);
  PixelListResult pl = object_pixel_samples(c, sum, s.range_view(), out);
  EXPECT_FALSE(pl.reduced);
  ASSERT_EQ(pl.count, 80u);
  std::size_t i = 0;
  for (int y = 10; y < 18; ++y)
    for (int x = 5; x < 15; ++x, ++i) {
      EXPECT_EQ(out[i].x, x);
      EXPECT_EQ(out[i].y, y);
      const float want = s.range[static_cast<std::size_t>(y) * kW + x];
      EXPECT_EQ(out[i].range, std::isfinite(want) ? want : 0.0f);
    }
  // Colour: no ranges.
  pl = object_pixel_samples(c, summarize(c, {}), {}, out);
  EXPECT_EQ(pl.count, 80u);
  EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](const auto& p) { return p.range == 0.0f; }));
  // No room: the silhouette corners, each with the object's minimum range.
  std::vector<wire::PixelSample> few(79);
  pl = object_pixel_samples(c, sum, s.range_view(), few);
  EXPECT_TRUE(pl.reduced);
  ASSERT_EQ(pl.count, c.silhouette.size());
  for (std::size_t k = 0; k < pl.count; ++k) {
    EXPECT_EQ(few[k].x, c.silhouette[k].x);
    EXPECT_EQ(few[k].y, c.silhouette[k].y);
    EXPECT_EQ(few[k].range, sum.min_range_m);
  }
  EXPECT_EQ(reduce_to_silhouette(c, 2.0f, std::span(few).first(c.silhouette.size() - 1)), 0u);
  EXPECT_EQ(reduce_to_silhouette(c, std::numeric_limits<float>::infinity(), few),
            c.silhouette.size());
  EXPECT_EQ(few[0].range, 0.0f);  // not finite: unknown
}

}  // namespace
}  // namespace vigil::pipeline
