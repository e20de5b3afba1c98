// Bit-packed 3x3 morphology against a plain per-pixel reference written here (border: background
// for dilation, foreground for erosion), on widths around the 64-pixel word size; the safety
// properties (closing and dilation only add, opening only removes, kInvalid never changes); and
// the 3x3 median of usable ranges against a sort-based reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "shared/pipeline/mask_morphology.hpp"
#include "shared/pipeline/range_median.hpp"

namespace vigil::pipeline {
namespace {

using Mask = std::vector<std::uint8_t>;  // 0/1 foreground flags

Mask step_ref(const Mask& m, int w, int h, bool erode) {
  Mask out(m.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool acc = erode;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          const bool inside = xx >= 0 && yy >= 0 && xx < w && yy < h;
          const bool v = inside ? m[static_cast<std::size_t>(yy) * w + xx] != 0 : erode;
          acc = erode ? (acc && v) : (acc || v);
        }
      out[static_cast<std::size_t>(y) * w + x] = acc ? 1 : 0;
    }
  return out;
}

// The reference result on classes: what apply() must produce.
std::vector<std::uint8_t> apply_ref(const std::vector<std::uint8_t>& classes, int w, int h,
                                    const MorphologyOptions& o) {
  Mask m(classes.size());
  for (std::size_t i = 0; i < m.size(); ++i)
    m[i] = classes[i] == kForeground;
  if (o.opening) m = step_ref(step_ref(m, w, h, true), w, h, false);
  if (o.closing) m = step_ref(step_ref(m, w, h, false), w, h, true);
  for (int i = 0; i < o.dilate_px; ++i)
    m = step_ref(m, w, h, false);
  std::vector<std::uint8_t> out = classes;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (out[i] == kBackground && m[i]) out[i] = kForeground;
    if (out[i] == kForeground && !m[i]) out[i] = kBackground;
  }
  return out;
}

TEST(MaskMorphology, MatchesThePerPixelReference) {
  std::mt19937 rng(11);
  const int sizes[][2] = {{1, 1},  {1, 9},  {9, 1},   {7, 5},   {63, 4},
                          {64, 4}, {65, 6}, {130, 7}, {160, 12}};
  const MorphologyOptions options[] = {{false, true, 0},  {true, false, 0}, {true, true, 0},
                                       {false, false, 2}, {false, true, 1}, {true, true, 3}};
  for (const auto& s : sizes) {
    const int w = s[0], h = s[1];
    MaskMorphology morph(w, h);
    for (const double density : {0.1, 0.5, 0.85}) {
      for (const MorphologyOptions& o : options) {
        std::vector<std::uint8_t> c(static_cast<std::size_t>(w) * h);
        std::uniform_real_distribution<double> u(0, 1);
        for (auto& v : c) {
          const double r = u(rng);
          v = r < density ? kForeground : r < density + 0.1 ? kInvalid : kBackground;
        }
        const std::vector<std::uint8_t> expected = apply_ref(c, w, h, o);
        const MorphologyResult res = morph.apply({w, h, c}, o);
        ASSERT_EQ(c, expected) << w << "x" << h << " opening " << o.opening << " closing "
                               << o.closing << " dilate " << o.dilate_px;
        (void)res;
      }
    }
  }
}

TEST(MaskMorphology, ClosingOnlyAddsAndCountsWhatItAdds) {
  // A 1-pixel gap and a 1-pixel hole are filled; nothing foreground disappears, also at the
  // border (the erosion treats outside as foreground).
  std::vector<std::uint8_t> c = {
      1, 1, 1, 0, 1, 1, 0, 0,  //
      1, 0, 1, 0, 1, 1, 0, 0,  //
      1, 1, 1, 0, 1, 1, 0, 1,  //
  };
  const std::vector<std::uint8_t> before = c;
  MaskMorphology m(8, 3);
  const MorphologyResult r = m.apply({8, 3, c}, {false, true, 0});
  for (std::size_t i = 0; i < c.size(); ++i)
    if (before[i] == kForeground) {
      EXPECT_EQ(c[i], kForeground) << i;
    }
  EXPECT_EQ(c[1 * 8 + 1], kForeground);  // hole
  EXPECT_EQ(c[0 * 8 + 3], kForeground);  // gap column
  EXPECT_EQ(c[1 * 8 + 3], kForeground);
  EXPECT_EQ(c[2 * 8 + 3], kForeground);
  EXPECT_EQ(r.removed, 0u);
  std::uint32_t added = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    added += before[i] == kBackground && c[i] == kForeground;
  EXPECT_EQ(r.added, added);
}

TEST(MaskMorphology, InvalidPixelsStayInvalid) {
  std::vector<std::uint8_t> c = {
      1, 2, 1,  //
      2, 2, 2,  //
      1, 2, 1,  //
  };
  MaskMorphology m(3, 3);
  m.apply({3, 3, c}, {false, true, 2});
  EXPECT_EQ(c, (std::vector<std::uint8_t>{1, 2, 1, 2, 2, 2, 1, 2, 1}));
}

TEST(MaskMorphology, OpeningErasesWhatNo3x3SquareCovers) {
  // The documented hazard: a 2x2 object and a 1-pixel line vanish; a 3x3 object survives.
  const int w = 12, h = 5;
  std::vector<std::uint8_t> c(static_cast<std::size_t>(w) * h, kBackground);
  auto set = [&](int x, int y) { c[static_cast<std::size_t>(y) * w + x] = kForeground; };
  set(1, 1), set(2, 1), set(1, 2), set(2, 2);  // 2x2
  for (int y = 0; y < 5; ++y)
    set(4, y);  // line
  for (int y = 1; y < 4; ++y)
    for (int x = 7; x < 10; ++x)
      set(x, y);  // 3x3
  MaskMorphology m(w, h);
  const MorphologyResult r = m.apply({w, h, c}, {true, false, 0});
  EXPECT_EQ(r.added, 0u);
  EXPECT_EQ(r.removed, 4u + 5u);
  int left = 0;
  for (const auto v : c)
    left += v == kForeground;
  EXPECT_EQ(left, 9);
}

TEST(MaskMorphology, DilationGrowsByChebyshevPixels) {
  const int w = 11, h = 11;
  std::vector<std::uint8_t> c(static_cast<std::size_t>(w) * h, kBackground);
  c[5 * w + 5] = kForeground;
  MaskMorphology m(w, h);
  EXPECT_EQ(m.apply({w, h, c}, {false, false, 2}).added, 24u);  // a 5x5 square
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      EXPECT_EQ(c[static_cast<std::size_t>(y) * w + x] == kForeground,
                std::abs(x - 5) <= 2 && std::abs(y - 5) <= 2);
}

TEST(MaskMorphology, BadShapeOrOptionsChangeNothing) {
  MaskMorphology m(8, 4);
  std::vector<std::uint8_t> c(8 * 4, kBackground);
  c[9] = kForeground;
  const auto before = c;
  EXPECT_EQ(m.apply({8, 3, std::span(c).first(24)}, {false, false, 1}).added, 0u);
  EXPECT_EQ(m.apply({8, 4, c}, {false, false, 9}).added, 0u);
  EXPECT_EQ(m.apply({8, 4, c}, {false, false, -1}).added, 0u);
  EXPECT_EQ(c, before);
  EXPECT_THROW(MaskMorphology(0, 4), std::invalid_argument);
}

// Sort-based reference of median3x3_usable.
float median_ref(const std::vector<float>& r, const std::vector<std::uint8_t>& v, int w, int h,
                 int x, int y) {
  std::vector<float> votes;
  for (int yy = y - 1; yy <= y + 1; ++yy)
    for (int xx = x - 1; xx <= x + 1; ++xx) {
      if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
      const std::size_t i = static_cast<std::size_t>(yy) * w + xx;
      if (usable_range(r[i], v[i])) votes.push_back(r[i]);
    }
  std::sort(votes.begin(), votes.end());
  return votes[(votes.size() - 1) / 2];
}

TEST(RangeMedian, MatchesASortBasedReference) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> range(0.5f, 6.0f);
  for (const auto& s : {std::pair{1, 1}, std::pair{3, 1}, std::pair{1, 4}, std::pair{17, 13}}) {
    const int w = s.first, h = s.second;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    std::vector<float> r(n), out(n, -1.0f);
    std::vector<std::uint8_t> v(n);
    for (std::size_t i = 0; i < n; ++i) {
      r[i] = range(rng);
      v[i] = rng() % 5 != 0;
      if (rng() % 17 == 0) r[i] = std::numeric_limits<float>::quiet_NaN();  // flagged valid
    }
    ASSERT_TRUE(median3x3_usable({w, h, r}, {w, h, v}, {w, h, out}));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const float expected = usable_range(r[i], v[i]) ? median_ref(r, v, w, h, x, y) : 0.0f;
        EXPECT_EQ(out[i], expected) << x << "," << y;
      }
  }
}

TEST(RangeMedian, RemovesAnOutlierAndTakesTheNearerMiddle) {
  std::vector<float> r(9, 3.0f);
  r[4] = 1.0f;  // outlier in the middle
  std::vector<std::uint8_t> v(9, 1);
  std::vector<float> out(9);
  ASSERT_TRUE(median3x3_usable({3, 3, r}, {3, 3, v}, {3, 3, out}));
  EXPECT_EQ(out[4], 3.0f);
  // Corner (0,0) has 4 votes {3, 3, 3, 1}: the lower middle is 3; with two 1s it is 1.
  r[1] = 1.0f;
  ASSERT_TRUE(median3x3_usable({3, 3, r}, {3, 3, v}, {3, 3, out}));
  EXPECT_EQ(out[0], 1.0f);
  std::vector<float> wrong(8);
  EXPECT_FALSE(median3x3_usable({3, 3, r}, {3, 3, v}, {2, 4, wrong}));
}

TEST(RangeMedian, UsableRange) {
  EXPECT_TRUE(usable_range(1.0f, 1));
  EXPECT_FALSE(usable_range(1.0f, 0));
  EXPECT_FALSE(usable_range(0.0f, 1));
  EXPECT_FALSE(usable_range(-1.0f, 1));
  EXPECT_FALSE(usable_range(std::numeric_limits<float>::infinity(), 1));
  EXPECT_FALSE(usable_range(std::numeric_limits<float>::quiet_NaN(), 1));
}

}  // namespace
}  // namespace vigil::pipeline
