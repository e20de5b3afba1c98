// Andrew's monotone chain over integer pixels: exact integer orientation tests, no heap. Input
// already in (x, y) or (y, x) order (a silhouette's row extremes come in (y, x) order) skips the
// sort: O(n) instead of O(n log n).
#include "shared/geometry/hull2d.hpp"

#include <algorithm>
#include <cstdint>

namespace vigil::geo {

namespace {

// Differences of int32 need 33 bits and their products 66: use 128-bit so that no input
// overflows (exact, never undefined behaviour).
__extension__ using Wide = __int128;

// > 0 when o -> a -> b turns counter-clockwise (y up). Exact for any int32 input.
Wide cross_wide(const Pixel& o, const Pixel& a, const Pixel& b) {
  const Wide ax = Wide{a.x} - o.x, ay = Wide{a.y} - o.y;
  const Wide bx = Wide{b.x} - o.x, by = Wide{b.y} - o.y;
  return ax * by - ay * bx;
}

// The same in 64 bits, exact while every coordinate is within +-kNarrowLimit (differences
// below 2^31, products below 2^62): every image's pixels.
constexpr std::int32_t kNarrowLimit = std::int32_t{1} << 30;
std::int64_t cross_narrow(const Pixel& o, const Pixel& a, const Pixel& b) {
  const std::int64_t ax = std::int64_t{a.x} - o.x, ay = std::int64_t{a.y} - o.y;
  const std::int64_t bx = std::int64_t{b.x} - o.x, by = std::int64_t{b.y} - o.y;
  return ax * by - ay * bx;
}

bool narrow(std::span<const Pixel> points) {
  bool ok = true;
  for (const Pixel& p : points)
    ok &= p.x > -kNarrowLimit && p.x < kNarrowLimit && p.y > -kNarrowLimit && p.y < kNarrowLimit;
  return ok;
}

bool x_major_less(const Pixel& a, const Pixel& b) {
  return a.x < b.x || (a.x == b.x && a.y < b.y);
}

bool y_major_less(const Pixel& a, const Pixel& b) {
  return a.y < b.y || (a.y == b.y && a.x < b.x);
}

// The monotone chain over points sorted by any lexicographic order (x-major or y-major): the
// orientation test does not depend on the sweep direction, so both give the counter-clockwise
// hull, starting at the first point of the order. Returns the corner count (out holds one more).
// kRows (y-major order): the forward chain is the right boundary, on which only a row's
// rightmost point can be a corner (and the first point); the backward chain the left boundary,
// only a row's leftmost: the other points of a row are skipped, halving the work on row extremes.
template <auto Cross, bool kRows>
std::size_t chain(std::span<const Pixel> points, std::span<Pixel> out) {
  const std::size_t n = points.size();
  // Duplicates are skipped rather than removed, so points keeps every input pixel.
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // first chain, forwards
    if (i > 0 && points[i] == points[i - 1]) continue;
    if (kRows && i > 0 && i + 1 < n && points[i + 1].y == points[i].y &&
        points[i + 1].x > points[i].x)
      continue;  // not its row's rightmost
    while (k >= 2 && Cross(out[k - 2], out[k - 1], points[i]) <= 0)
      --k;
    out[k++] = points[i];
  }
  if (k == 1) return 1;  // all pixels equal
  const std::size_t lower = k + 1;
  for (std::size_t i = n - 1; i-- > 0;) {  // second chain, backwards
    if (points[i] == points[i + 1]) continue;
    if (kRows && i > 0 && points[i - 1].y == points[i].y && points[i - 1].x < points[i].x)
      continue;  // not its row's leftmost
    while (k >= lower && Cross(out[k - 2], out[k - 1], points[i]) <= 0)
      --k;
    out[k++] = points[i];
  }
  return k - 1;  // the last corner repeats the first
}

template <bool kRows>
std::size_t chain_any(std::span<const Pixel> points, std::span<Pixel> out) {
  return narrow(points) ? chain<cross_narrow, kRows>(points, out)
                        : chain<cross_wide, kRows>(points, out);
}

}  // namespace

std::size_t hull2d(std::span<Pixel> points, std::span<Pixel> out) {
  const std::size_t n = points.size();
  if (n == 0 || out.size() < n + 1) return 0;
  if (std::is_sorted(points.begin(), points.end(), x_major_less))
    return chain_any<false>(points, out);
  if (std::is_sorted(points.begin(), points.end(), y_major_less)) {
    // The same corners in the same cyclic order (the hull's strictly convex corners and its
    // orientation are unique): rotated to start at the (x, y)-smallest, as the x-major sweep does.
    const std::size_t k = chain_any<true>(points, out);
    const auto first =
        std::min_element(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), x_major_less);
    std::rotate(out.begin(), first, out.begin() + static_cast<std::ptrdiff_t>(k));
    return k;
  }
  std::sort(points.begin(), points.end(), x_major_less);
  return chain_any<false>(points, out);
}

}  // namespace vigil::geo
