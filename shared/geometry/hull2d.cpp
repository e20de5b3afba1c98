// Andrew's monotone chain over integer pixels: exact integer orientation tests, no heap.
#include "shared/geometry/hull2d.hpp"

#include <algorithm>

namespace vigil::geo {

namespace {

// Differences of int32 need 33 bits and their products 66: use 128-bit so that no input
// overflows (exact, never undefined behaviour).
__extension__ using Wide = __int128;

// > 0 when o -> a -> b turns counter-clockwise (y up).
Wide cross(const Pixel& o, const Pixel& a, const Pixel& b) {
  const Wide ax = Wide{a.x} - o.x, ay = Wide{a.y} - o.y;
  const Wide bx = Wide{b.x} - o.x, by = Wide{b.y} - o.y;
  return ax * by - ay * bx;
}

}  // namespace

std::size_t hull2d(std::span<Pixel> points, std::span<Pixel> out) {
  const std::size_t n = points.size();
  if (n == 0 || out.size() < n + 1) return 0;
  std::sort(points.begin(), points.end(),
            [](const Pixel& a, const Pixel& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  // Duplicates are skipped rather than removed, so points keeps every input pixel.
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // lower chain, left to right
    if (i > 0 && points[i] == points[i - 1]) continue;
    while (k >= 2 && cross(out[k - 2], out[k - 1], points[i]) <= 0)
      --k;
    out[k++] = points[i];
  }
  if (k == 1) return 1;  // all pixels equal
  const std::size_t lower = k + 1;
  for (std::size_t i = n - 1; i-- > 0;) {  // upper chain, right to left
    if (points[i] == points[i + 1]) continue;
    while (k >= lower && cross(out[k - 2], out[k - 1], points[i]) <= 0)
      --k;
    out[k++] = points[i];
  }
  return k - 1;  // the last corner repeats the first
}

}  // namespace vigil::geo
