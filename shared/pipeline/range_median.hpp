#pragma once
// 3x3 median filter of a depth image that respects invalid pixels (the paper smooths its depth
// images with median filters). Only usable neighbours vote; an unusable pixel stays unusable.
//
// Safety: a median removes isolated range outliers, but it also pulls the corners of a small
// object towards the background (a 3x3 object's corner pixel has 4 object and 5 background
// neighbours). DepthSegmentParams therefore leaves it off by default.
#include <cstdint>

#include "shared/pipeline/image.hpp"

namespace vigil::pipeline {

// A range sample the pipeline can use: the sensor flagged it valid and it is finite and > 0.
inline bool usable_range(float range_m, std::uint8_t valid) {
  return valid != 0 && range_m > 0.0f && range_m <= 3.4e38f;  // false for NaN and +inf
}

// out(x, y) = median of the usable samples among the 3x3 neighbours of (x, y) inside the image,
// for every usable (x, y); with an even number of votes the lower middle one (the nearer range:
// an object's rather than the background's). Unusable pixels get 0. Returns false (out
// untouched) unless range, valid and out have the same well-formed shape; out must not overlap
// range_m. O(pixels), no heap.
bool median3x3_usable(ImageView<const float> range_m, ImageView<const std::uint8_t> valid,
                      ImageView<float> out);

}  // namespace vigil::pipeline
