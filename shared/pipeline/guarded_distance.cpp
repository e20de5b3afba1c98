// Distance to occupied space outside the guarded volumes (see guarded_distance.hpp).
#include "shared/pipeline/guarded_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vigil::pipeline {

// A polytope with its own storage: planes of the piece plus the 6 of a box beyond a face.
struct GuardedDistance::Storage {
  Storage(std::size_t planes, std::size_t vertices)
      : v(vertices), p(planes), poly(std::span<geo::Vec3>(v), std::span<geo::Plane>(p)) {}
  std::vector<geo::Vec3> v;
  std::vector<geo::Plane> p;
  geo::SpanPolytope poly;
};

GuardedDistance::GuardedDistance(const geo::Aabb& monitored, std::span<const geo::Aabb> guards,
                                 std::size_t max_piece_planes)
    : monitored_(monitored), scratch_(2 * (max_piece_planes + 12) + 8, max_piece_planes + 12) {
  const std::size_t planes = max_piece_planes + 6;
  clip_ = std::make_unique<Storage>(planes, 2 * planes + 8);
  part_ = std::make_unique<Storage>(planes, 2 * planes + 8);
  best_ = std::make_unique<Storage>(planes, 2 * planes + 8);
  for (const geo::Aabb& g : guards) {
    if (!g.min.allFinite() || !g.max.allFinite() || (g.max.array() <= g.min.array()).any() ||
        !g.intersects(monitored)) {
      throw std::invalid_argument(
          "guarded volumes must be finite, non-empty boxes that meet the monitored volume");
    }
    Guard& gd = guards_.emplace_back();
    gd.box = g;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        geo::Aabb o = monitored;
        if (side == 0) {
          o.max[axis] = std::min(o.max[axis], g.min[axis]);
        } else {
          o.min[axis] = std::max(o.min[axis], g.max[axis]);
        }
        // The guard reaches the boundary of M on this side: nothing (or a flat box) beyond it.
        if ((o.max.array() <= o.min.array()).any()) continue;
        gd.outside.push_back(std::make_unique<geo::FixedPolytope<8, 6>>());
        gd.outside.back()->set_aabb(o);
      }
    }
  }
}

GuardedDistance::~GuardedDistance() = default;

bool GuardedDistance::meets(const geo::Aabb& b) const {
  for (const Guard& g : guards_) {
    if (g.box.intersects(b)) return true;
  }
  return false;
}

const GuardedDistance::Result& GuardedDistance::distance(const SafetyZone& zone,
                                                         const geo::Polytope& piece,
                                                         const ZoneDistance& whole) {
  Result& r = result_;
  r = Result{};
  r.zd = whole;
  const geo::Aabb pb = piece.bounds();
  // Inside a guard: exact for the piece's part in the volume, since a polytope is inside a box
  // iff its bounding box is (and the part of a piece in the volume lies in pb n M).
  geo::Aabb in_volume = pb;
  in_volume.min = in_volume.min.cwiseMax(monitored_.min);
  in_volume.max = in_volume.max.cwiseMin(monitored_.max);
  const bool meets_volume = (in_volume.min.array() <= in_volume.max.array()).all();
  for (const Guard& g : guards_) {
    if (meets_volume && g.box.contains(in_volume)) {
      r.outcome = Outcome::kInside;
      return r;
    }
  }
  double d = whole.valid ? whole.distance : 0.0;
  for (const Guard& g : guards_) {
    if (!g.box.intersects(pb)) continue;
    double dg = std::numeric_limits<double>::infinity();
    ZoneDistance zg = whole;
    bool clipped = true;
    for (const auto& o : g.outside) {
      if (!o->bounds().intersects(pb)) continue;
      ++r.clips;
      const geo::ClipStatus st = geo::intersect_polytopes(piece, *o, scratch_, clip_->poly);
      if (st == geo::ClipStatus::kEmpty) {
        ++r.clips_empty;
        continue;
      }
      if (st != geo::ClipStatus::kNonEmpty || clip_->poly.empty()) {
        // Overflow gives a bounding box (a superset: sound); invalid cannot happen for valid
        // pieces, and then this guard removes nothing. Either way: flagged.
        r.degraded = true;
        if (st == geo::ClipStatus::kInvalidInput || clip_->poly.empty()) {
          clipped = false;
          break;
        }
      }
      const geo::Polytope* one[] = {&clip_->poly};
      ++r.queries;
      const ZoneDistance zo = minimum_distance(zone, one);
      const double dz = zo.valid ? zo.distance : 0.0;
      if (dz < dg) {
        dg = dz;
        zg = zo;
        part_->poly = clip_->poly;
      }
    }
    // Every part outside this guard empty yet the piece not inside it: a flat piece on the
    // guard's boundary, or a failed clip. This guard removes nothing.
    if (!clipped || dg == std::numeric_limits<double>::infinity()) continue;
    // Not larger than the bound held (e.g. both 0): the part still counts, so that the closest
    // point lies outside this guard; below it only by rounding: the larger bound stays.
    if (dg < d - 1e-9) continue;
    d = std::max(d, dg);
    r.zd = zg;
    r.zd.object = whole.object;  // the caller's piece, of the caller's kind
    r.zd.unseen = whole.unseen;
    r.zd.objects = whole.objects;
    best_->poly = part_->poly;
    r.part = &best_->poly;
    r.outcome = Outcome::kClipped;
  }
  return r;
}

}  // namespace vigil::pipeline
