#pragma once
// 2D convex hull of integer pixel coordinates (silhouettes). Monotone chain, no heap.
#include <cstddef>
#include <cstdint>
#include <span>

namespace vigil::geo {

struct Pixel {
  std::int32_t x = 0;
  std::int32_t y = 0;
  friend bool operator==(const Pixel&, const Pixel&) = default;
};

// Writes the hull's corner pixels in counter-clockwise order (image coordinates, y down: the
// order is counter-clockwise as seen with y up), starting at the corner with the smallest
// (x, y), into out and returns their count; collinear points on edges are dropped. points keeps
// every input pixel: left as given when already sorted by (x, y) or by (y, x) (a silhouette's
// row extremes, row by row), otherwise sorted by (x, y) in place. out.size() must be at least
// points.size() + 1. Degenerate input: 1 point -> 1, collinear -> its 2 end points, duplicates
// count once. Returns 0 for no points, or when out is too small (a caller error: a non-empty
// input never has 0 corners). Exact integer arithmetic for any int32 coordinates.
// O(n) for sorted input, else O(n log n); no heap.
std::size_t hull2d(std::span<Pixel> points, std::span<Pixel> out);

}  // namespace vigil::geo
