// A.b labelling on hand-drawn masks (expected labels drawn by hand), the degradation rules
// (noise removal, object overflow merge, pixel-list and hull capacity), and random masks against
// an independent breadth-first flood fill written here.
#include "shared/pipeline/labelling.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace vigil::pipeline {
namespace {

// A mask drawn as text: '#' (or any digit / letter) is foreground, '.' background, 'x' kInvalid.
struct Drawn {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
  ImageView<const std::uint8_t> view() const { return {width, height, pixels}; }
};

Drawn draw(const std::vector<std::string>& rows) {
  Drawn d;
  d.height = static_cast<int>(rows.size());
  d.width = static_cast<int>(rows.front().size());
  for (const std::string& r : rows) {
    EXPECT_EQ(static_cast<int>(r.size()), d.width);
    for (const char c : r)
      d.pixels.push_back(c == '.' ? kBackground : c == 'x' ? kInvalid : kForeground);
  }
  return d;
}

// Labels as text: '.' for 0, '1'..'9' then 'a'.. for component index + 1.
std::vector<std::string> painted(const LabellingResult& r, int w, int h) {
  std::vector<std::int32_t> labels(static_cast<std::size_t>(w) * h, -1);
  EXPECT_TRUE(paint_labels(r, {w, h, labels}));
  std::vector<std::string> rows(static_cast<std::size_t>(h), std::string(w, '?'));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::int32_t l = labels[static_cast<std::size_t>(y) * w + x];
      rows[y][x] = l == 0   ? '.'
                   : l <= 9 ? static_cast<char>('0' + l)
                            : static_cast<char>('a' + l - 10);
    }
  return rows;
}

LabellingCapacity capacity(int w, int h, int objects = 32, int pixels = 1 << 20, int hull = 64) {
  return {w, h, objects, pixels, hull};
}

TEST(Labelling, EmptyMaskHasNoComponents) {
  const Drawn d = draw({"....", "....", "...."});
  Labeller l(capacity(d.width, d.height));
  const LabellingResult& r = l.label(d.view());
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.components.empty());
  EXPECT_EQ(r.foreground_pixels, 0u);
  EXPECT_FALSE(r.object_overflow);
}

TEST(Labelling, EightConnectivityJoinsDiagonals) {
  const Drawn d = draw({
      "#...#.#.",
      ".#.#...#",
      "..#....#",
      "........",
      "#.#.#.#.",
      "........",
      "##....#.",
      "..#.#...",
  });
  const std::vector<std::string> expected = {
      "1...1.2.", ".1.1...2", "..1....2", "........",
      "3.4.5.6.", "........", "77....8.", "..7.9...",
  };
  Labeller l(capacity(d.width, d.height));
  const LabellingResult& r = l.label(d.view());
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(painted(r, d.width, d.height), expected);
  EXPECT_EQ(r.components.size(), 9u);
}

TEST(Labelling, ShapesThatMergeLateAreOneComponent) {
  // A U, a spiral and a W whose arms meet only at the bottom or through a diagonal: the first
  // runs are in different sets until a later row unites them.
  const Drawn d = draw({
      "#...#.######.#...#",
      "#...#.#......#...#",
      "#...#.#.####.#.#.#",
      "#...#.#.#..#.#.#.#",
      "#...#.#.#.##.#.#.#",
      ".###..#.#....##.##",
      "......######....#.",
  });
  const std::vector<std::string> expected = {
      "1...1.222222.3...3", "1...1.2......3...3", "1...1.2.2222.3.3.3", "1...1.2.2..2.3.3.3",
      "1...1.2.2.22.3.3.3", ".111..2.2....33.33", "......222222....3.",
  };
  Labeller l(capacity(d.width, d.height));
  const LabellingResult& r = l.label(d.view());
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(painted(r, d.width, d.height), expected);
}

TEST(Labelling, StatisticsPixelListAndRuns) {
  const Drawn d = draw({
      "..........",
      "..###.....",
      ".#####....",
      "..#.##..#.",
      "........#.",
  });
  Labeller l(capacity(d.width, d.height));
  const LabellingResult& r = l.label(d.view());
  ASSERT_EQ(r.components.size(), 2u);
  const Component& a = r.components[0];
  EXPECT_EQ(a.pixel_count, 11u);
  EXPECT_EQ(a.box.x0, 1);
  EXPECT_EQ(a.box.y0, 1);
  EXPECT_EQ(a.box.x1, 5);
  EXPECT_EQ(a.box.y1, 3);
  ASSERT_EQ(a.runs.size(), 4u);  // row 3 has two runs
  EXPECT_EQ(a.runs[2].y, 3);
  EXPECT_EQ(a.runs[2].x0, 2);
  EXPECT_EQ(a.runs[2].x1, 2);
  EXPECT_EQ(a.runs[3].x0, 4);
  EXPECT_EQ(a.runs[3].x1, 5);
  ASSERT_EQ(a.pixels.size(), 11u);
  EXPECT_EQ(a.pixels[0], (geo::Pixel{2, 1}));
  EXPECT_EQ(a.pixels[3], (geo::Pixel{1, 2}));
  EXPECT_EQ(a.pixels[10], (geo::Pixel{5, 3}));
  EXPECT_FALSE(a.pixels_truncated);
  EXPECT_EQ(a.merged, 1u);
  EXPECT_FALSE(a.overflow);
  const Component& b = r.components[1];
  EXPECT_EQ(b.pixel_count, 2u);
  EXPECT_EQ(b.box.x0, 8);
  EXPECT_EQ(b.box.y0, 3);
  EXPECT_EQ(b.box.y1, 4);
  EXPECT_EQ(r.foreground_pixels, 13u);
}

TEST(Labelling, SilhouetteIsTheConvexHullOfThePixelCentres) {
  const Drawn d = draw({
      "#.......",
      "##......",
      "###.....",
      "#######.",
      "........",
  });
  Labeller l(capacity(d.width, d.height));
  const LabellingResult& r = l.label(d.view());
  ASSERT_EQ(r.components.size(), 1u);
  const auto s = r.components[0].silhouette;
  // Hand-computed: the triangle (0,0), (0,3), (6,3); (1,1) and (2,2) lie inside it (the
  // hypotenuse passes y = x / 2).
  std::vector<geo::Pixel> corners(s.begin(), s.end());
  ASSERT_EQ(corners.size(), 3u);
  auto has = [&](geo::Pixel p) {
    return std::find(corners.begin(), corners.end(), p) != corners.end();
  };
  EXPECT_TRUE(has({0, 0}));
  EXPECT_TRUE(has({0, 3}));
  EXPECT_TRUE(has({6, 3}));
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x)
      if (d.pixels[static_cast<std::size_t>(y) * d.width + x] == kForeground) {
        EXPECT_TRUE(inside_silhouette(s, x, y)) << x << "," << y;
      }
  EXPECT_TRUE(inside_silhouette(s, 3, 2));   // not foreground, inside the hull
  EXPECT_FALSE(inside_silhouette(s, 4, 1));  // above the hypotenuse
  EXPECT_FALSE(inside_silhouette(s, 7, 3));
  EXPECT_FALSE(r.components[0].silhouette_is_box);
}

TEST(Labelling, InsideSilhouetteDegenerateCorners) {
  const std::vector<geo::Pixel> point = {{2, 3}};
  EXPECT_TRUE(inside_silhouette(point, 2, 3));
  EXPECT_FALSE(inside_silhouette(point, 3, 3));
  const std::vector<geo::Pixel> segment = {{0, 0}, {4, 2}};
  EXPECT_TRUE(inside_silhouette(segment, 2, 1));
  EXPECT_FALSE(inside_silhouette(segment, 2, 2));
  EXPECT_FALSE(inside_silhouette(segment, 6, 3));  // on the line, beyond the end
  EXPECT_FALSE(inside_silhouette({}, 0, 0));
}

TEST(Labelling, MinPixelsRemovesSmallComponentsAndCountsThem) {
  const Drawn d = draw({
      "#....##...",
      ".....##...",
      "..#.......",
      ".#.....###",
  });
  Labeller l(capacity(d.width, d.height));
  LabellingParams p;
  p.min_pixels = 3;
  const LabellingResult& r = l.label(d.view(), p);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.raw_components, 4u);
  ASSERT_EQ(r.components.size(), 2u);  // the square (4 px) and the bar (exactly 3 px) stay
  EXPECT_EQ(r.components[0].pixel_count, 4u);
  EXPECT_EQ(r.components[1].pixel_count, 3u);
  EXPECT_EQ(r.noise_components, 2u);
  EXPECT_EQ(r.noise_pixels, 3u);
  EXPECT_EQ(l.counters().noise_components, 2u);
  EXPECT_EQ(painted(r, d.width, d.height),
            (std::vector<std::string>{".....11...", ".....11...", "..........", ".......222"}));
}

TEST(Labelling, TooManyComponentsMergeIntoACoveringOverflowObject) {
  const Drawn d = draw({
      "#.##.###....",
      "..##.###...#",
      "#........#..",
      "............",
      ".#.####.....",
  });
  // Components in raster order: A(0,0) 1px, B 4px, C 6px, D(11,1) 1px, E(0,2) 1px, F(9,2) 1px,
  // G(1,4) 1px, H 4px. With 4 slots: the 3 largest (C, B, H) stay, the other 5 merge into
  // slot 3.
  Labeller l(capacity(d.width, d.height, 4));
  const LabellingResult& r = l.label(d.view());
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.raw_components, 8u);
  ASSERT_EQ(r.components.size(), 4u);
  EXPECT_TRUE(r.object_overflow);
  EXPECT_EQ(r.merged_components, 5u);
  EXPECT_EQ(r.components[0].pixel_count, 4u);  // B, kept in raster order
  EXPECT_EQ(r.components[1].pixel_count, 6u);  // C
  EXPECT_EQ(r.components[2].pixel_count, 4u);  // H
  const Component& o = r.components[3];
  EXPECT_TRUE(o.overflow);
  EXPECT_EQ(o.merged, 5u);
  EXPECT_EQ(o.pixel_count, 5u);
  EXPECT_EQ(o.box.x0, 0);
  EXPECT_EQ(o.box.y0, 0);
  EXPECT_EQ(o.box.x1, 11);
  EXPECT_EQ(o.box.y1, 4);
  EXPECT_EQ(o.runs.size(), 5u);
  // Every foreground pixel is in some component, and the overflow silhouette covers its pixels.
  std::uint32_t total = 0;
  for (const Component& k : r.components)
    total += k.pixel_count;
  EXPECT_EQ(total, r.foreground_pixels);
  for (const geo::Pixel& p : o.pixels)
    EXPECT_TRUE(inside_silhouette(o.silhouette, p.x, p.y));
  EXPECT_EQ(l.counters().object_overflow_frames, 1u);
  EXPECT_EQ(l.counters().merged_components, 5u);
  EXPECT_EQ(painted(r, d.width, d.height), (std::vector<std::string>{
                                               "4.11.222....",
                                               "..11.222...4",
                                               "4........4..",
                                               "............",
                                               ".4.3333.....",
                                           }));
}

TEST(Labelling, OneSlotMergesEverything) {
  const Drawn d = draw({"#.#", "...", "#.#"});
  Labeller l(capacity(d.width, d.height, 1));
  const LabellingResult& r = l.label(d.view());
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_TRUE(r.components[0].overflow);
  EXPECT_EQ(r.components[0].merged, 4u);
  EXPECT_EQ(r.components[0].pixel_count, 4u);
  EXPECT_TRUE(inside_silhouette(r.components[0].silhouette, 1, 1));
}

TEST(Labelling, OverflowTiesKeepTheFirstInRasterOrder) {
  const Drawn d = draw({"#.#.#.#"});
  Labeller l(capacity(d.width, d.height, 3));
  const LabellingResult& r = l.label(d.view());
  ASSERT_EQ(r.components.size(), 3u);
  EXPECT_EQ(r.components[0].box.x0, 0);
  EXPECT_EQ(r.components[1].box.x0, 2);
  EXPECT_EQ(r.components[2].box.x0, 4);  // overflow: x = 4 and 6
  EXPECT_EQ(r.components[2].box.x1, 6);
  EXPECT_TRUE(r.components[2].overflow);
}

TEST(Labelling, PixelListTruncatesVisibly) {
  const Drawn d = draw({"#####", "#####", "....."});
  Labeller l(capacity(d.width, d.height, 4, 4));
  const LabellingResult& r = l.label(d.view());
  ASSERT_EQ(r.components.size(), 1u);
  const Component& k = r.components[0];
  EXPECT_EQ(k.pixel_count, 10u);
  ASSERT_EQ(k.pixels.size(), 4u);
  EXPECT_EQ(k.pixels[3], (geo::Pixel{3, 0}));
  EXPECT_TRUE(k.pixels_truncated);
  EXPECT_TRUE(r.pixel_overflow);
  EXPECT_EQ(k.runs.size(), 2u);  // the runs still describe every pixel
  EXPECT_EQ(k.silhouette.size(), 4u);
  EXPECT_EQ(l.counters().truncated_pixel_lists, 1u);
}

TEST(Labelling, TooManyHullCornersFallBackToTheBoundingBox) {
  const Drawn d = draw({
      "..###..",
      ".#####.",
      "#######",
      "#######",
      ".#####.",
      "..###..",
  });
  Labeller big(capacity(d.width, d.height, 4, 100, 16));
  EXPECT_EQ(big.label(d.view()).components[0].silhouette.size(), 8u);  // an octagon
  Labeller small(capacity(d.width, d.height, 4, 100, 4));
  const LabellingResult& r = small.label(d.view());
  const Component& k = r.components[0];
  EXPECT_TRUE(k.silhouette_is_box);
  EXPECT_TRUE(r.hull_overflow);
  ASSERT_EQ(k.silhouette.size(), 4u);
  EXPECT_TRUE(inside_silhouette(k.silhouette, 0, 0));  // the box covers the hull
  EXPECT_TRUE(inside_silhouette(k.silhouette, 6, 5));
  EXPECT_EQ(small.counters().box_silhouettes, 1u);
}

TEST(Labelling, ForegroundValueSelectsTheClass) {
  const Drawn d = draw({"#x.", "xx.", "..#"});
  Labeller l(capacity(d.width, d.height));
  EXPECT_EQ(l.label(d.view()).components.size(), 2u);  // kInvalid is not foreground
  LabellingParams p;
  p.foreground = kInvalid;
  const LabellingResult& r = l.label(d.view(), p);
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_EQ(r.components[0].pixel_count, 3u);
}

TEST(Labelling, WrongShapeOrParametersAreRejected) {
  Labeller l(capacity(8, 4));
  std::vector<std::uint8_t> small(8 * 3, kForeground);
  EXPECT_FALSE(l.label({8, 3, small}).ok);
  std::vector<std::uint8_t> short_span(8 * 4 - 1, kForeground);
  EXPECT_FALSE(l.label({8, 4, short_span}).ok);
  std::vector<std::uint8_t> ok(8 * 4, kForeground);
  LabellingParams p;
  p.min_pixels = 0;
  EXPECT_FALSE(l.label({8, 4, ok}, p).ok);
  EXPECT_EQ(l.counters().rejected_frames, 3u);
  EXPECT_TRUE(l.label({8, 4, ok}).ok);
  std::vector<std::int32_t> labels(8 * 3);
  EXPECT_FALSE(paint_labels(l.label({8, 4, ok}), {8, 3, labels}));
}

TEST(Labelling, ConstructorRejectsBadCapacities) {
  EXPECT_THROW(Labeller(capacity(0, 4)), std::invalid_argument);
  EXPECT_THROW(Labeller(capacity(70000, 4)), std::invalid_argument);
  EXPECT_THROW(Labeller(capacity(4, 4, 0)), std::invalid_argument);
  EXPECT_THROW(Labeller(capacity(4, 4, 1, 0)), std::invalid_argument);
  EXPECT_THROW(Labeller(capacity(4, 4, 1, 1, 3)), std::invalid_argument);
}

TEST(Labelling, CheckerboardIsOneComponentOfTheWorstCaseRunCount) {
  const int w = 67, h = 31;
  std::vector<std::uint8_t> m(static_cast<std::size_t>(w) * h);
  int n = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      m[static_cast<std::size_t>(y) * w + x] = (x + y) % 2 == 0 ? kForeground : kBackground;
      n += (x + y) % 2 == 0;
    }
  Labeller l(capacity(w, h));
  const LabellingResult& r = l.label({w, h, m});
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_EQ(r.components[0].pixel_count, static_cast<std::uint32_t>(n));
  EXPECT_EQ(r.components[0].runs.size(), static_cast<std::size_t>(n));
}

// Independent reference: breadth-first flood fill over the 8 neighbours.
std::vector<int> flood_fill(const std::vector<std::uint8_t>& m, int w, int h, int& count) {
  std::vector<int> label(m.size(), 0);
  std::vector<int> queue;
  count = 0;
  for (int s = 0; s < w * h; ++s) {
    if (m[s] != kForeground || label[s] != 0) continue;
    label[s] = ++count;
    queue.assign(1, s);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int x = queue[q] % w, y = queue[q] / w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const int j = yy * w + xx;
          if (m[j] == kForeground && label[j] == 0) {
            label[j] = count;
            queue.push_back(j);
          }
        }
    }
  }
  return label;
}

TEST(Labelling, RandomMasksMatchAFloodFill) {
  std::mt19937 rng(7);
  const int sizes[][2] = {{1, 1},   {1, 40}, {40, 1}, {7, 5},    {8, 8},
                          {37, 23}, {64, 3}, {65, 9}, {160, 120}};
  int checked = 0;
  for (const auto& s : sizes) {
    for (const double density : {0.05, 0.3, 0.5, 0.7, 0.95}) {
      const int w = s[0], h = s[1];
      std::vector<std::uint8_t> m(static_cast<std::size_t>(w) * h);
      std::bernoulli_distribution fg(density);
      for (auto& v : m)
        v = fg(rng) ? kForeground : (rng() % 4 == 0 ? kInvalid : kBackground);
      int count = 0;
      const std::vector<int> ref = flood_fill(m, w, h, count);
      Labeller l(capacity(w, h, ((w + 1) / 2) * ((h + 1) / 2)));  // the most 8-components
      const LabellingResult& r = l.label({w, h, m});
      ASSERT_TRUE(r.ok);
      ASSERT_EQ(static_cast<int>(r.components.size()), count);
      std::vector<std::int32_t> ours(m.size());
      ASSERT_TRUE(paint_labels(r, {w, h, ours}));
      // Same partition: a bijection between the reference's and our labels.
      std::map<int, int> to_ours, to_ref;
      for (std::size_t i = 0; i < m.size(); ++i) {
        ASSERT_EQ(ref[i] == 0, ours[i] == 0) << i;
        if (ref[i] == 0) continue;
        const auto a = to_ours.emplace(ref[i], ours[i]).first->second;
        const auto b = to_ref.emplace(ours[i], ref[i]).first->second;
        ASSERT_EQ(a, ours[i]);
        ASSERT_EQ(b, ref[i]);
      }
      // Statistics, pixel lists and silhouettes per component, in one pass over the pixels.
      const std::size_t nc = r.components.size();
      std::vector<std::uint32_t> n(nc, 0);
      std::vector<PixelBox> box(nc, PixelBox{w, h, -1, -1});
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const int l1 = ours[static_cast<std::size_t>(y) * w + x];
          if (l1 == 0) continue;
          const std::size_t c = static_cast<std::size_t>(l1 - 1);
          ++n[c];
          box[c] = {std::min(box[c].x0, x), std::min(box[c].y0, y), std::max(box[c].x1, x),
                    std::max(box[c].y1, y)};
          ASSERT_TRUE(inside_silhouette(r.components[c].silhouette, x, y));
        }
      for (std::size_t c = 0; c < nc; ++c) {
        const Component& k = r.components[c];
        EXPECT_EQ(k.pixel_count, n[c]);
        EXPECT_EQ(k.pixels.size(), n[c]);
        EXPECT_EQ(k.box.x0, box[c].x0);
        EXPECT_EQ(k.box.y0, box[c].y0);
        EXPECT_EQ(k.box.x1, box[c].x1);
        EXPECT_EQ(k.box.y1, box[c].y1);
        for (const geo::Pixel& p : k.silhouette)  // corners are pixels of the component
          EXPECT_EQ(ours[static_cast<std::size_t>(p.y) * w + p.x], static_cast<int>(c) + 1);
        for (const geo::Pixel& p : k.pixels)
          EXPECT_EQ(ours[static_cast<std::size_t>(p.y) * w + p.x], static_cast<int>(c) + 1);
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 45);
}

TEST(Labelling, RepeatedCallsGiveIdenticalResults) {
  std::mt19937 rng(3);
  const int w = 50, h = 40;
  std::vector<std::uint8_t> m(static_cast<std::size_t>(w) * h);
  for (auto& v : m)
    v = rng() % 3 == 0 ? kForeground : kBackground;
  Labeller l(capacity(w, h, 8, 50, 16));
  std::vector<std::int32_t> a(m.size()), b(m.size());
  ASSERT_TRUE(paint_labels(l.label({w, h, m}), {w, h, a}));
  std::vector<std::uint8_t> other(m.size(), kForeground);
  l.label({w, h, other});
  ASSERT_TRUE(paint_labels(l.label({w, h, m}), {w, h, b}));
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace vigil::pipeline
