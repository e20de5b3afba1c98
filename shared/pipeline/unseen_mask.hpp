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
//
// The ring does not enter pixels that B.a classified kRobot (the robot's own pixels, at or
// behind its rendered surface, and its invalid pixels inside its rendered silhouette): without
// that, an invalid background pixel beside the robot's silhouette turned a robot pixel into an
// unseen whole cone through the robot, and two depth cameras' such cones crossing at the robot's
// surface made every fused distance ~0 (gateway/fusion/FUSION.md, principle 2). Such a pixel
// stays in the robot's shadow cone (from the robot part's nearest surface). Residual risk: the
// part of the invalid ray's surface that reaches into the robot pixel's footprint in front of
// the robot is not unseen in this camera; it lies within one pixel footprint of the invalid
// ray's own (whole, unseen) cone, so a distance to it is over-reported by at most that
// footprint's width (about 1 cm at 2.5 m on a PMD), and the other cameras still see it.
#include <cstdint>

#include "shared/pipeline/image.hpp"

namespace vigil::pipeline {

// Writes kForeground into `mask` where a pixel of `classes` is kInvalid, or is not kRobot and one
// of its 8 neighbours is kInvalid; kBackground elsewhere; returns the number of unseen pixels.
// Returns 0 and leaves mask untouched when the shapes differ or are not well formed. O(pixels + 9 x
// invalid pixels), no heap.
std::uint32_t unseen_mask(ImageView<const std::uint8_t> classes, ImageView<std::uint8_t> mask);

}  // namespace vigil::pipeline
