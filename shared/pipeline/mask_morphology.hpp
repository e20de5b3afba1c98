#pragma once
// 3x3 morphology of the foreground class of a segmentation image, on bit-packed rows (64 pixels
// per word), so that a 640x480 closing costs a few thousand word operations.
//
// Safety: closing (dilate, then erode) and dilation only ever ADD foreground, so they are
// conservative. Opening (erode, then dilate) REMOVES every foreground part that no 3x3 square of
// foreground covers: an object seen as a thin line, a partially detected small object, or a
// 3x3 object with one missed pixel vanishes. The paper uses open/close against sensor noise; here
// opening is off by default and a board must only enable it if its smallest guaranteed object
// is detected with a solid core of 3x3 pixels. Prefer the labelling's minimum component size,
// which removes isolated noise without eroding the objects that stay.
#include <cstdint>
#include <vector>

#include "shared/pipeline/image.hpp"

namespace vigil::pipeline {

struct MorphologyOptions {
  bool opening = false;  // see above: may erase small true objects
  bool closing = true;   // fills gaps and holes up to 2 px, joins fragments 1 px apart
  int dilate_px = 0;     // extra growth (Chebyshev pixels, 0..8) after closing: edge margin
};

struct MorphologyResult {
  std::uint32_t added = 0;    // background pixels turned foreground (closing, dilation)
  std::uint32_t removed = 0;  // foreground pixels turned background (opening)
};

class MaskMorphology {
 public:
  // Sizes the bit planes for width x height images (start-up). Throws std::invalid_argument for
  // non-positive sizes.
  MaskMorphology(int width, int height);

  // Applies opening (if set), closing (if set), then dilate_px dilations, to the foreground of
  // `classes` in place. The image border counts as background for dilation and as foreground
  // for erosion (as OpenCV's default), so that closing never removes a pixel at the border.
  // Added pixels become kForeground only where they were kBackground: kInvalid stays invalid
  // (already treated as occupied downstream) and takes part as background. Returns {0, 0} and
  // changes nothing when `classes` is not width x height, or dilate_px is outside 0..8.
  // O(pixels / 64 + changed pixels), no heap.
  MorphologyResult apply(ImageView<std::uint8_t> classes, const MorphologyOptions& options);

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void pack(ImageView<const std::uint8_t> classes);
  // One 3x3 dilation (erode = false) or erosion (erode = true) from src to dst.
  void step(const std::vector<std::uint64_t>& src, std::vector<std::uint64_t>& dst, bool erode);

  int width_ = 0;
  int height_ = 0;
  int words_ = 0;                 // words per row
  std::uint64_t last_valid_ = 0;  // bits of the last word of a row that are inside the image
  std::vector<std::uint64_t> original_, a_, b_, horizontal_;
};

}  // namespace vigil::pipeline
