// Monitored volume minus the view volume, as disjoint convex pieces (see unseen_space.hpp).
#include "shared/pipeline/unseen_space.hpp"

#include <stdexcept>

#include "shared/geometry/clip.hpp"

namespace vigil::pipeline {

UnseenSpace::UnseenSpace(const cam::CameraModel& camera, const geo::Aabb& monitored_volume) {
  if (monitored_volume.empty() || !monitored_volume.min.allFinite() ||
      !monitored_volume.max.allFinite())
    throw std::invalid_argument("UnseenSpace: the monitored volume is empty or not finite");
  camera.view_volume(view_);
  if (view_.empty()) {  // nothing is seen: everything is unseen
    pieces_[0].set_aabb(monitored_volume);
    pointers_[0] = &pieces_[0];
    count_ = 1;
    return;
  }
  const std::span<const geo::Plane> vv = view_.planes();
  // Every intermediate body has at most 6 + 6 faces and twice as many vertices (clip.hpp).
  geo::ClipScratch scratch(24, 12);
  std::array<geo::Plane, kMaxUnseenPieces> planes;
  for (std::size_t i = 0; i < vv.size() && i < kMaxUnseenPieces; ++i) {
    // Outer side of plane i, inner sides of the planes before it.
    planes[0] = {-vv[i].normal, -vv[i].offset};
    for (std::size_t j = 0; j < i; ++j)
      planes[j + 1] = vv[j];
    UnseenPiece& piece = pieces_[count_];
    const geo::ClipStatus st = geo::polytope_from_planes(
        std::span<const geo::Plane>(planes.data(), i + 1), monitored_volume, scratch, piece);
    switch (st) {
      case geo::ClipStatus::kNonEmpty:
        break;
      case geo::ClipStatus::kEmpty:
        continue;
      case geo::ClipStatus::kOverflow:
      case geo::ClipStatus::kNumericalFailure:
        exact_ = false;  // a conservative superset
        break;
      case geo::ClipStatus::kInvalidInput:
        exact_ = false;
        piece.set_aabb(monitored_volume);  // unknown: the whole box
        break;
    }
    if (piece.empty()) continue;
    pointers_[count_] = &piece;
    ++count_;
  }
}

bool UnseenSpace::contains(const geo::Vec3& p, double tol) const {
  for (std::size_t i = 0; i < count_; ++i)
    if (pointers_[i]->contains(p, tol)) return true;
  return false;
}

}  // namespace vigil::pipeline
