#pragma once
// Per-object summaries and pixel lists for the levels that send pixels or points (2, 3): what
// the glue between A.b and A.c/A.d needs per component, computed from the component's runs (which
// A.b keeps complete also when its pixel list is truncated), so that no overflow loses pixels.
//
// The pixel list of an object that does not fit its capacity is reduced to its silhouette corner
// pixels (reduce_to_silhouette), flagged wire::object_flag::kMerged. A.d computes the cone of a
// pixel set from its silhouette and the minimum over its pixels of range - margin (cone_hull.hpp:
// the margin follows each pixel's amplitude), so every corner carries one range, the object's
// ObjectSummary::reduced_range_m: its minimum start plus the fixed-sigma margin. A receiver that
// reads the corners, and the pixels it fills in between (gateway/completion: amplitude 1, the
// fixed sigma), as pixels with that range starts the cone no later than the camera's whole-object
// start: exactly there for fill pixels and corners sent with amplitude 1, earlier for a corner
// whose own amplitude is lower (a larger margin), never later. Without an amplitude image
// reduced_range_m is the object's minimum range and the reduced list gives the very same cone as
// all pixels would. Level 3 lifts the reduced list like any other (A.c), the same on the gateway.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/image.hpp"
#include "shared/pipeline/labelling.hpp"
#include "shared/wire/payload_common.hpp"

namespace vigil::pipeline {

struct ObjectSummary {
  std::uint32_t pixel_count = 0;  // every pixel of the component (also when its list is cut)
  // Depth: the smallest range over all its pixels; 0 when one of them has no usable range
  // (non-finite or <= 0: unknown depth, the cone starts at the camera); +infinity without a
  // range image (colour).
  float min_range_m = 0.0f;
  // Depth: the minimum over its pixels of pixel_start_range(range, margin) (cone_hull.hpp: the
  // object's one cone starts at cone_start_of() it); 0 when one has no usable range; +infinity
  // without a range image.
  double min_start_m = 0.0;
  // Depth: the range reduce_to_silhouette() gives its corners (file comment): the largest float R
  // with R - margin.fixed() <= min_start_m, 0 when min_start_m <= 0 (start 0: unknown depth, the
  // whole ray); min_range_m without an amplitude image; +infinity without a range image.
  float reduced_range_m = 0.0f;
  // wire::object_flag::kMerged when a capacity overflow enlarged the object: merged components
  // (A.b's overflow object), a bounding-box silhouette, or a truncated pixel list.
  std::uint8_t flags = 0;
  bool pixels_truncated = false;  // A.b's pixel list is incomplete: use the runs or the reduction
};

// Summary of component c. range: the frame's range image the pipeline measured with (same size
// as the labelled mask), or an empty view for colour cameras. Runs outside the range image make
// min_range 0 (unknown: the conservative side). amplitude: the frame's amplitude image (each
// pixel's margin margin.at(amplitude)), or empty (margin.fixed() for every pixel); of another
// shape than range: every pixel gets the widest margin, at(0). O(pixels of c), no heap.
ObjectSummary summarize(const Component& c, ImageView<const float> range,
                        ImageView<const float> amplitude = {}, const SurfaceMargin& margin = {});

// Writes c's silhouette corners, each with range min_range_m (colour: 0), into out and returns
// their count; 0 when out is smaller than the silhouette (or it is empty). The caller flags the
// object wire::object_flag::kMerged. O(corners), no heap.
std::size_t reduce_to_silhouette(const Component& c, float min_range_m,
                                 std::span<wire::PixelSample> out);

struct PixelListResult {
  std::size_t count = 0;  // samples written
  bool reduced = false;   // the list did not fit: silhouette corners (flag kMerged)
};

// Level-2 pixel list of component c: every pixel (from its runs, raster order) with its range
// (an empty range view: 0, colour; a non-finite or non-positive range: 0, unknown), or, when
// c.pixel_count exceeds out.size(), the reduction above with summary.reduced_range_m. count 0: out
// cannot hold even the silhouette (a caller error: out must hold max_hull_vertices samples).
// O(pixels of c), no heap.
PixelListResult object_pixel_samples(const Component& c, const ObjectSummary& summary,
                                     ImageView<const float> range,
                                     std::span<wire::PixelSample> out);

}  // namespace vigil::pipeline
