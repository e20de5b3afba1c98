#pragma once
// Guarded volumes (gateway/fusion/FUSION.md "Guarded volumes"): boxes of the workcell that no
// part of a person can enter (a solid pedestal, a space enclosed with ISO 13857 reach
// distances), an assumption the integrator certifies. Occupied space then counts only by its
// part outside them: P \ int(G) = U_f (P n B_f), with B_f the box of the monitored volume beyond
// face f of G, so dist(zone, P \ G) = min_f dist(zone, P n B_f). With several guards, P minus
// all of them lies in P minus each one, so the largest per-guard distance is still a lower
// bound. One body of code for the gateway's fusion (each fused unknown piece) and a level-5
// camera (each of its occupied pieces).
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "shared/geometry/clip.hpp"
#include "shared/geometry/polytope.hpp"
#include "shared/pipeline/safety_distance.hpp"

namespace vigil::pipeline {

class GuardedDistance {
 public:
  // guards: boxes that meet the monitored volume (the workcell's parser checks them and their
  // count). max_piece_planes: the most planes of a piece given to distance(); it sizes the clip
  // storage (a larger piece overflows: flagged, and a bounding box is used, which is sound).
  // Throws std::invalid_argument for a non-finite or empty box, or one outside the volume.
  // Start-up: allocates here only.
  GuardedDistance(const geo::Aabb& monitored, std::span<const geo::Aabb> guards,
                  std::size_t max_piece_planes);
  ~GuardedDistance();
  GuardedDistance(const GuardedDistance&) = delete;
  GuardedDistance& operator=(const GuardedDistance&) = delete;

  bool empty() const { return guards_.empty(); }
  std::size_t size() const { return guards_.size(); }
  // Whether a box (a piece's bounds) meets a guard: only such a piece's distance can change.
  bool meets(const geo::Aabb& b) const;

  enum class Outcome : std::uint8_t {
    kWhole,    // no guard removed anything: the whole piece counts (zd = the caller's)
    kInside,   // wholly inside a guard (exact: a polytope is inside a box iff its box is)
    kClipped,  // zd is the distance to part, the piece outside the guards (a lower bound)
  };
  struct Result {
    Outcome outcome = Outcome::kWhole;
    ZoneDistance zd;  // kClipped: object, unseen and objects as the caller's whole
    const geo::Polytope* part = nullptr;  // kClipped: the counted part, valid until the next call
    std::size_t clips = 0;                // clips done (for a caller's budget)
    std::size_t clips_empty = 0;
    std::size_t queries = 0;  // distance queries on clipped parts
    bool degraded = false;    // a clip overflowed (its bounding box was used) or failed
  };

  // The distance from zone to piece minus the guards, within the monitored volume (a piece may
  // reach beyond it, e.g. a camera's cone below the floor: that part does not count, as in the
  // fusion, whose pieces are cut to the volume). whole: the distance to the whole piece (a lower
  // bound for every part). A flat piece on a guard's boundary, or a failed clip, keeps the whole
  // piece for that guard. O(guards x 6) clips and GJK queries at most. No heap.
  const Result& distance(const SafetyZone& zone, const geo::Polytope& piece,
                         const ZoneDistance& whole);

 private:
  struct Guard {
    geo::Aabb box;
    std::vector<std::unique_ptr<geo::FixedPolytope<8, 6>>> outside;  // M beyond each face
  };
  struct Storage;
  std::vector<Guard> guards_;
  geo::Aabb monitored_;
  geo::ClipScratch scratch_;
  std::unique_ptr<Storage> clip_, part_, best_;  // a clip; this guard's closest; the counted
  Result result_;
};

}  // namespace vigil::pipeline
