#pragma once
// The unseen regions of a depth frame for A.b: the rays with invalid depth (kInvalid), grown by
// one pixel (8-neighbourhood).
//
// Why grow: an invalid pixel is a footprint the sensor could not measure (nothing returned,
// grazing incidence, too dark), so whatever stands there counts as occupied along the whole ray.
// That surface does not stop at the footprint's border: it reaches into the footprints of the
// valid neighbours, whose returns are then a mixture dominated by what lies behind it (a dark
// or grazing edge returns little light). Such a neighbour may even be foreground (its amplitude
// changed) with the background's range, so its cone would start behind the surface that made it
// change. Found on the demo: a person 5 m from pmd1 is all invalid, and the valid wall pixels
// beside it hold parts of the person 0.2-0.5 m in front of their measured range
// (tests/shared/pipeline/test_cone_hull_sim.cpp). The grown ring is one pixel of whole cones
// around regions that are whole cones already.
#include <cstdint>

#include "shared/pipeline/image.hpp"

namespace vigil::pipeline {

// Writes kForeground into `mask` where a pixel of `classes` or one of its 8 neighbours is
// kInvalid, kBackground elsewhere; returns the number of unseen pixels. Returns 0 and leaves mask
// untouched when the shapes differ or are not well formed. O(pixels + 9 x invalid pixels), no
// heap.
std::uint32_t unseen_mask(ImageView<const std::uint8_t> classes, ImageView<std::uint8_t> mask);

}  // namespace vigil::pipeline
