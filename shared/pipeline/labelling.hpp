#pragma once
// A.b labelling: connected components of the foreground (8-connectivity) with their statistics,
// pixel lists and silhouettes (the 2D convex hull of the component's pixel centres), into pools
// sized once from the board's capacities.
//
// Algorithm: run-length two-pass labelling. Pass 1 extracts the runs of each row (skipping
// 8 background bytes at a time) and unites every run with the runs of the row above that touch
// it (8-connectivity: overlapping or diagonally adjacent columns), in a union-find over runs
// (union to the smaller index, path halving). Pass 2 resolves the roots in raster order. Every
// per-component result is then computed from the runs: O(pixels / 8 + runs + reported pixels).
//
// Degradation (never a silent loss of foreground):
//  - min_pixels: components smaller than this are removed as noise and counted. Allowed only
//    for noise below the smallest object the product guarantees to detect (issue 3: 3x3 = 9
//    pixels), with margin for partial detection: keep min_pixels well below 9 (default 1: none).
//  - more components than max_objects: the max_objects - 1 largest are kept, all others are
//    merged into one overflow object (last slot) whose runs, pixel count, box and silhouette
//    cover every one of them; flagged and counted.
//  - a component with more than max_pixels_per_object pixels: its pixel list holds the first
//    max_pixels_per_object in raster order and is flagged; count, box, runs and silhouette still
//    describe all its pixels, so a consumer can stay conservative (e.g. use the runs).
//  - a silhouette with more than max_hull_vertices corners: the bounding box corners instead
//    (a superset), flagged.
#include <cstdint>
#include <span>
#include <vector>

#include "shared/geometry/hull2d.hpp"
#include "shared/pipeline/image.hpp"

namespace vigil::pipeline {

struct LabellingCapacity {
  int width = 0;
  int height = 0;
  int max_objects = 32;              // >= 1; the last slot takes an overflow
  int max_pixels_per_object = 4096;  // >= 1
  int max_hull_vertices = 64;        // >= 4 (a bounding box)
};

struct LabellingParams {
  int min_pixels = 1;                     // components smaller are noise (see above); >= 1
  std::uint8_t foreground = kForeground;  // the mask value that is foreground
};

// One row segment of foreground, x0..x1 inclusive.
struct Run {
  std::uint16_t y = 0;
  std::uint16_t x0 = 0;
  std::uint16_t x1 = 0;
};

// Inclusive pixel rectangle.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
};

struct Component {
  std::uint32_t pixel_count = 0;  // all its foreground pixels (also when the list is truncated)
  PixelBox box;
  std::span<const Run> runs;               // every run, raster order
  std::span<const geo::Pixel> pixels;      // raster order; see pixels_truncated
  std::span<const geo::Pixel> silhouette;  // convex hull corners of the pixel centres, CCW
  std::uint32_t merged = 1;  // connected components it stands for (> 1: overflow object)
  bool overflow = false;     // the overflow object
  bool pixels_truncated = false;
  bool silhouette_is_box = false;  // hull too large for max_hull_vertices: the box corners
};

struct LabellingResult {
  bool ok = false;  // false: mask of the wrong shape; nothing labelled
  std::span<const Component> components;
  std::uint32_t foreground_pixels = 0;  // in the mask
  std::uint32_t raw_components = 0;     // before noise removal and overflow merging
  std::uint32_t noise_components = 0;   // removed by min_pixels
  std::uint32_t noise_pixels = 0;
  bool object_overflow = false;  // some components merged into the overflow object
  std::uint32_t merged_components = 0;
  bool pixel_overflow = false;  // some pixel list truncated
  bool hull_overflow = false;   // some silhouette replaced by its box
};

struct LabellingCounters {
  std::uint64_t frames = 0;
  std::uint64_t rejected_frames = 0;
  std::uint64_t object_overflow_frames = 0;
  std::uint64_t merged_components = 0;
  std::uint64_t truncated_pixel_lists = 0;
  std::uint64_t box_silhouettes = 0;
  std::uint64_t noise_components = 0;
  std::uint64_t noise_pixels = 0;
};

class Labeller {
 public:
  // Allocates every pool from the capacities (start-up): runs and union-find for the worst case
  // (a checkerboard: height x ceil(width / 2) runs), so the foreground is always labelled
  // completely: 20 bytes per run and 28 per possible component (0.3 MiB for 160x120, 5.0 MiB
  // for 640x480), plus 8 bytes per pooled pixel (min(width x height, max_objects x
  // max_pixels_per_object)) and per hull corner. Throws std::invalid_argument for sizes outside
  // 1..65535 or capacities below their minimum.
  explicit Labeller(const LabellingCapacity& capacity);

  // Labels `mask`. The result and the spans in it stay valid until the next call. No heap;
  // deterministic (components in raster order of their first pixel, overflow object last).
  const LabellingResult& label(ImageView<const std::uint8_t> mask,
                               const LabellingParams& params = {});

  const LabellingCapacity& capacity() const { return cap_; }
  const LabellingCounters& counters() const { return counters_; }

 private:
  std::uint32_t find(std::uint32_t i);
  void unite(std::uint32_t a, std::uint32_t b);
  void extract_runs(ImageView<const std::uint8_t> mask, std::uint8_t fg);
  void finish_component(std::size_t slot);

  LabellingCapacity cap_;
  LabellingCounters counters_;
  LabellingResult result_;

  // Pass 1-2 scratch, one entry per run.
  std::vector<Run> runs_;
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> label_;  // run -> raw component
  std::size_t run_count_ = 0;
  // Per raw component.
  std::vector<std::uint32_t> count_;
  std::vector<PixelBox> box_;
  std::vector<std::uint32_t> slot_;   // raw component -> output slot (kNoSlot: noise)
  std::vector<std::uint32_t> order_;  // candidates for the overflow selection
  // Output pools.
  std::vector<Component> components_;
  std::vector<std::uint32_t> slot_runs_;  // runs per slot, then offsets
  std::vector<Run> out_runs_;
  std::vector<geo::Pixel> pixels_;
  std::vector<geo::Pixel> hulls_;
  std::vector<geo::Pixel> hull_points_;  // row extremes of one component
  std::vector<geo::Pixel> hull_out_;
};

// Paints component index + 1 into `labels` (same size as the labelled mask; 0 elsewhere,
// including removed noise). Returns false (labels untouched) on a shape mismatch or when the
// result is not ok. O(pixels).
bool paint_labels(const LabellingResult& result, ImageView<std::int32_t> labels);

// True when pixel centre (x, y) lies inside or on the convex polygon `corners` (CCW as
// hull2d gives them; 1 or 2 corners: the point or the segment). Exact integer arithmetic.
bool inside_silhouette(std::span<const geo::Pixel> corners, int x, int y);

}  // namespace vigil::pipeline
