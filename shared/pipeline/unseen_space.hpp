#pragma once
// The space a camera cannot see because it lies outside its view volume: the monitored volume
// minus cam::CameraModel::view_volume(), as at most 6 disjoint convex pieces, computed once at
// start-up. Principle 1 of ARCHITECTURE.md: unseen space counts as occupied for this camera, so
// the level-5 distance includes it and the gateway's fusion keeps it.
//
// Piece i (i = 0..5, one per view-volume plane P_i) = box ∩ (outer side of P_i) ∩ (inner sides of
// P_0..P_{i-1}). The pieces are disjoint (up to their shared faces) and their union is exactly
// box \ view volume. Empty pieces (and pieces thinner than the clipping tolerance, 1 nm: no
// object fits there) are dropped. The view volume lies inside what the camera really sees (also
// with distortion: view_volume.cpp), so the pieces are a superset of the truly unseen space.
// A camera whose view volume is empty (broken calibration) sees nothing: one piece, the whole box.
// Space behind objects and along invalid rays is not here: that is A.d's (cone_hull.hpp).
#include <array>
#include <cstddef>
#include <span>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::pipeline {

inline constexpr std::size_t kMaxUnseenPieces = 6;
// A piece has at most 6 box planes + 6 view-volume planes, so at most 2 x 12 - 4 = 20 vertices.
using UnseenPiece = geo::FixedPolytope<24, 12>;

class UnseenSpace {
 public:
  // Clips the monitored box (start-up: allocates the clipping scratch, freed on return).
  // Throws std::invalid_argument for an empty or non-finite monitored volume.
  UnseenSpace(const cam::CameraModel& camera, const geo::Aabb& monitored_volume);
  UnseenSpace(const UnseenSpace&) = delete;  // pieces() points into this object
  UnseenSpace& operator=(const UnseenSpace&) = delete;

  std::span<const geo::Polytope* const> pieces() const { return {pointers_.data(), count_}; }
  const geo::Polytope& view_volume() const { return view_; }
  // True when p lies in some piece (within tol metres).
  bool contains(const geo::Vec3& p, double tol = 1e-9) const;
  // False when a clip could only give a conservative superset (bounding box or a plane left
  // out): still safe, but larger than box \ view volume.
  bool exact() const { return exact_; }

 private:
  geo::FixedPolytope<8, 6> view_;
  std::array<UnseenPiece, kMaxUnseenPieces> pieces_;
  std::array<const geo::Polytope*, kMaxUnseenPieces> pointers_{};
  std::size_t count_ = 0;
  bool exact_ = true;
};

}  // namespace vigil::pipeline
