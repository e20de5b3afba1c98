// Unit tests of hull2d (pixel silhouettes): known polygons, order, degenerate input, extremes,
// and the sort-free path for row-ordered input.
// The comparison against cv::convexHull on random sets is in oracle_hull_qhull.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "shared/geometry/hull2d.hpp"

namespace vigil::geo {
namespace {

using Pixels = std::vector<Pixel>;

Pixels run(Pixels pts) {
  Pixels out(pts.size() + 1);
  const std::size_t n = hull2d(pts, out);
  out.resize(n);
  return out;
}

// Twice the signed area (y up): > 0 for counter-clockwise.
long double twice_area(const Pixels& poly) {
  long double a = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Pixel& p = poly[i];
    const Pixel& q = poly[(i + 1) % poly.size()];
    a += static_cast<long double>(p.x) * q.y - static_cast<long double>(q.x) * p.y;
  }
  return a;
}

TEST(Hull2d, SquareWithInteriorAndEdgePixels) {
  Pixels pts;
  for (int x = 0; x <= 10; ++x) {
    for (int y = 0; y <= 10; ++y)
      pts.push_back({x + 3, y - 2});
  }
  std::mt19937 rng(1);
  std::shuffle(pts.begin(), pts.end(), rng);
  const Pixels hull = run(pts);
  // Counter-clockwise (y up) from the lowest-x, lowest-y pixel.
  const Pixels expected = {{3, -2}, {13, -2}, {13, 8}, {3, 8}};
  EXPECT_EQ(hull, expected);
}

TEST(Hull2d, CounterClockwiseConvexPolygon) {
  const Pixels pts = {{5, 0}, {9, 3}, {8, 8}, {2, 9}, {0, 4}, {4, 4}, {5, 5}, {3, 2}};
  const Pixels hull = run(pts);
  const Pixels expected = {{0, 4}, {5, 0}, {9, 3}, {8, 8}, {2, 9}};
  EXPECT_EQ(hull, expected);
  EXPECT_GT(twice_area(hull), 0);
}

TEST(Hull2d, PointsIsSortedInPlaceAndKeepsEveryPixel) {
  Pixels pts = {{3, 1}, {0, 0}, {3, 1}, {1, 5}, {2, 2}};
  Pixels sorted = pts;
  Pixels out(pts.size() + 1);
  EXPECT_EQ(hull2d(pts, out), 3u);
  std::sort(sorted.begin(), sorted.end(),
            [](const Pixel& a, const Pixel& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  EXPECT_EQ(pts, sorted);
}

// Input already in row order (y, then x: a silhouette's row extremes) or in (x, y) order takes
// the sort-free path; it must give exactly the corners, order and start of the sorting path
// (a shuffled copy), and leave the input as given.
TEST(Hull2d, SortedInputGivesTheSameHullAsShuffledInput) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 500; ++trial) {
    std::uniform_int_distribution<int> x(-30, 30);
    std::uniform_int_distribution<int> rows(1, 1 + trial % 40);
    std::bernoulli_distribution skip(0.2), single(0.2);
    Pixels pts;
    const int y0 = x(rng);
    const int count = rows(rng);
    for (int y = y0; y < y0 + count; ++y) {
      if (skip(rng) && y != y0) continue;
      int lo = x(rng), hi = x(rng);
      if (lo > hi) std::swap(lo, hi);
      if (single(rng)) hi = lo;
      pts.push_back({lo, y});
      pts.push_back({hi, y});
    }
    Pixels shuffled = pts;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    const Pixels expected = run(shuffled);
    Pixels given = pts;
    Pixels out(given.size() + 1);
    out.resize(hull2d(given, out));
    EXPECT_EQ(out, expected) << "trial " << trial << " (row order)";
    EXPECT_EQ(given, pts) << "trial " << trial << ": row-ordered input was reordered";
    Pixels by_x = pts;
    std::sort(by_x.begin(), by_x.end(), [](const Pixel& a, const Pixel& b) {
      return a.x < b.x || (a.x == b.x && a.y < b.y);
    });
    EXPECT_EQ(run(by_x), expected) << "trial " << trial << " (x order)";
  }
  // Degenerate row-ordered input: one row (collinear), one column, one pixel.
  EXPECT_EQ(run({{5, 2}, {9, 2}}), (Pixels{{5, 2}, {9, 2}}));
  EXPECT_EQ(run({{7, 0}, {7, 0}, {7, 1}, {7, 1}, {7, 4}, {7, 4}}), (Pixels{{7, 0}, {7, 4}}));
  EXPECT_EQ(run({{3, 3}, {3, 3}}), (Pixels{{3, 3}}));
  // A diamond in row order starts at its (x, y)-smallest corner, not its first row.
  EXPECT_EQ(run({{5, 0}, {5, 0}, {3, 2}, {7, 2}, {5, 4}, {5, 4}}),
            (Pixels{{3, 2}, {5, 0}, {7, 2}, {5, 4}}));
}

TEST(Hull2d, Degenerate) {
  EXPECT_TRUE(run({}).empty());
  EXPECT_EQ(run({{4, 7}}), (Pixels{{4, 7}}));
  EXPECT_EQ(run({{4, 7}, {4, 7}, {4, 7}}), (Pixels{{4, 7}}));
  EXPECT_EQ(run({{4, 7}, {1, 1}}), (Pixels{{1, 1}, {4, 7}}));
  // Collinear, shuffled, with duplicates: the two end points.
  EXPECT_EQ(run({{2, 3}, {0, 1}, {4, 5}, {1, 2}, {2, 3}, {3, 4}}), (Pixels{{0, 1}, {4, 5}}));
  EXPECT_EQ(run({{0, 5}, {0, 1}, {0, 3}}), (Pixels{{0, 1}, {0, 5}}));  // vertical
  // Duplicated corners of a triangle.
  EXPECT_EQ(run({{0, 0}, {2, 0}, {0, 2}, {0, 0}, {2, 0}, {1, 0}}),
            (Pixels{{0, 0}, {2, 0}, {0, 2}}));
}

TEST(Hull2d, OutputTooSmallReturnsZero) {
  Pixels pts = {{0, 0}, {1, 0}, {0, 1}};
  Pixels out(3);  // needs 4
  EXPECT_EQ(hull2d(pts, out), 0u);
}

// Extreme coordinates: the orientation test must not overflow.
TEST(Hull2d, ExtremeCoordinates) {
  constexpr std::int32_t lo = std::numeric_limits<std::int32_t>::min();
  constexpr std::int32_t hi = std::numeric_limits<std::int32_t>::max();
  const Pixels hull = run({{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}, {0, 0}, {hi, 0}, {hi - 1, 5}});
  const Pixels expected = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  EXPECT_EQ(hull, expected);
  // Nearly collinear at full range: (hi, hi - 1) is just right of the diagonal, so a corner.
  const Pixels tri = run({{lo, lo}, {hi, hi}, {hi, hi - 1}});
  EXPECT_EQ(tri.size(), 3u);
}

// Every random input pixel lies inside (or on) the hull and every corner is strictly convex.
TEST(Hull2d, RandomSetsAreConvexAndEnclosing) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_int_distribution<int> c(-20, 20);
    Pixels pts(1 + trial % 50);
    for (Pixel& p : pts)
      p = {c(rng), c(rng)};
    const Pixels hull = run(pts);
    ASSERT_FALSE(hull.empty());
    const std::size_t h = hull.size();
    if (h < 3) continue;
    for (std::size_t i = 0; i < h; ++i) {
      const Pixel& a = hull[i];
      const Pixel& b = hull[(i + 1) % h];
      const Pixel& d = hull[(i + 2) % h];
      const long long turn = static_cast<long long>(b.x - a.x) * (d.y - a.y) -
                             static_cast<long long>(b.y - a.y) * (d.x - a.x);
      EXPECT_GT(turn, 0);
      for (const Pixel& p : pts) {
        const long long side = static_cast<long long>(b.x - a.x) * (p.y - a.y) -
                               static_cast<long long>(b.y - a.y) * (p.x - a.x);
        EXPECT_GE(side, 0);
      }
    }
  }
}

}  // namespace
}  // namespace vigil::geo
