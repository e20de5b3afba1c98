#include "gateway/fusion/fusion.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "gateway/fusion/grow.hpp"
#include "shared/geometry/clip.hpp"
#include "shared/pipeline/guarded_distance.hpp"

namespace vigil::fusion {

const char* to_string(CameraUse use) {
  switch (use) {
    case CameraUse::kFused:
      return "fused";
    case CameraUse::kChosen:
      return "chosen";
    case CameraUse::kPlausible:
      return "plausible";
    case CameraUse::kImplausible:
      return "implausible (its shadow or blind space holds another camera's closest point)";
    case CameraUse::kNoOccupancy:
      return "excluded (no virtual occupancy to check plausibility)";
    case CameraUse::kInvalid:
      return "excluded (invalid input)";
    case CameraUse::kOverflow:
      return "excluded (too many pieces)";
    case CameraUse::kDuplicate:
      return "ignored (duplicate camera id)";
    case CameraUse::kAbsent:
      return "absent (not given to the fusion this cycle: silent, waiting or unusable)";
    case CameraUse::kOverCapacity:
      return "ignored (more cameras than max_cameras)";
  }
  return "?";
}

bool robot_tuple(std::span<const PieceKind> kinds) {
  bool shadow = false;
  for (const PieceKind k : kinds) {
    if (k == PieceKind::kUnknown) return false;
    shadow = shadow || k == PieceKind::kRobotShadow;
  }
  return shadow;
}

namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t since(Clock::time_point t0) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
}

// The robot's own volume from the zone's primitives without the margin (overlaps counted twice:
// an upper bound of the robot's volume).
double robot_volume(const pipeline::SafetyZone& zone) {
  double v = 0.0;
  constexpr double kPi = std::numbers::pi;
  for (int i = 0; i < zone.count; ++i) {
    const pipeline::ZonePrimitive& p = zone.primitives[static_cast<std::size_t>(i)];
    switch (p.kind) {
      case robot::PrimitiveKind::kCapsule: {
        const double r = std::max(0.0, p.capsule.radius - zone.margin_m);
        v += kPi * r * r * (p.capsule.b - p.capsule.a).norm() + 4.0 / 3.0 * kPi * r * r * r;
        break;
      }
      case robot::PrimitiveKind::kSphere: {
        const double r = std::max(0.0, p.sphere.radius - zone.margin_m);
        v += 4.0 / 3.0 * kPi * r * r * r;
        break;
      }
      case robot::PrimitiveKind::kBox:
        v += 8.0 * p.box.half_extents.prod();
        break;
    }
  }
  return v;
}

bool finite_box(const geo::Aabb& b) {
  return b.min.allFinite() && b.max.allFinite();
}

// A polytope with its own storage, sized at construction.
struct Storage {
  Storage(std::size_t planes, std::size_t vertices)
      : v(vertices), p(planes), poly(std::make_unique<geo::SpanPolytope>(v, p)) {}
  std::vector<geo::Vec3> v;
  std::vector<geo::Plane> p;
  std::unique_ptr<geo::SpanPolytope> poly;
};

// A piece as the search sees it: inside the monitored volume, grown to t_ref.
struct Entry {
  const geo::Polytope* poly = nullptr;
  PieceKind kind = PieceKind::kUnknown;
  geo::Aabb bounds;
  double bound = 0.0;  // lower bound of its distance to the zone (boxes)
  int index = 0;       // in the camera's occupancy
};

// One camera of levels 0..4 in the fused group.
struct Slot {
  const CameraOccupancy* occ = nullptr;
  std::size_t report = 0;
  std::vector<Entry> entries;  // capacity max_pieces_per_camera
  std::size_t count = 0;
  std::vector<Storage> grown;  // one per piece
};

struct Candidate {
  double distance = 0.0;
  geo::Vec3 robot_point = geo::Vec3::Zero();
  geo::Vec3 object_point = geo::Vec3::Zero();
  bool unseen = false;
  // The closest *detected* object (unseen space left out): the evidence this candidate gives
  // against another's shadow in the plausibility check.
  bool has_detected = false;
  double detected_distance = 0.0;
  geo::Vec3 detected_point = geo::Vec3::Zero();
  double tol = 0.0;                      // growth of its age (plausibility tolerance)
  std::uint16_t id = kFusedGroup;        // camera id or kFusedGroup
  std::size_t report = 0;                // level 5: its camera report
  const CameraOccupancy* occ = nullptr;  // level 5: its virtual occupancy
  bool plausible = true;
};

// True when a distance before index i has the same camera id. O(i).
bool earlier_distance(std::span<const CameraDistance> d, std::size_t i) {
  for (std::size_t j = 0; j < i; ++j) {
    if (d[j].camera_id == d[i].camera_id) return true;
  }
  return false;
}

constexpr double kContainTol = 1e-6;  // metres: numerical slack of point-in-piece tests

// Planes of a leaf piece: fused, or one camera's grown piece (the guards' clips add 6).
std::size_t leaf_planes(const FusionConfig& c) {
  return std::max(c.max_fused_planes, c.max_piece_planes + 6);
}

}  // namespace

struct Fusion::Impl {
  explicit Impl(const FusionConfig& c);

  const FusionReport& run(const FusionInput& in);

  // Step 1 for slot s; false: the camera cannot be used (invalid piece).
  bool prepare(Slot& s, double r, CameraReport& rep);
  // Step 2, depth-first from camera order[k].
  void search(std::size_t k, const geo::Polytope* node, const geo::Aabb& nb);
  void leaf(const geo::Polytope& piece, const pipeline::ZoneDistance& zd, double d);
  // The bound of the partial tuple of the first k cameras becomes the best (budget exhausted,
  // failed clip): its cameras name their pieces, the others none.
  void take_partial(std::size_t k);
  // Step 3.
  void shadow(std::size_t k, const geo::Polytope* node, const geo::Aabb& nb, bool any_shadow);
  // Principle-2 tests for C.c.
  bool group_hides(const geo::Vec3& p, double tol) const;
  static bool camera_hides(const CameraOccupancy& occ, const geo::Vec3& p, double tol);
  void distance_fusion(const FusionInput& in);
  CameraReport* find_report(std::uint16_t id, std::size_t n);

  FusionConfig cfg;
  geo::ClipScratch scratch;
  std::vector<geo::Plane> plane_buffer;
  std::vector<Slot> slots;
  std::vector<std::size_t> order;  // search order of the used slots
  std::size_t used = 0;            // slots in the search
  std::vector<Storage> stack;      // partial intersection per search depth
  std::vector<double> level_distance;
  std::vector<geo::Vec3> level_robot_point, level_object_point;
  std::vector<const Entry*> tuple;
  std::vector<int> best_tuple;
  Storage best_piece;
  pipeline::GuardedDistance guards;
  std::vector<CameraReport> reports;
  std::vector<Candidate> candidates;
  const pipeline::SafetyZone* zone = nullptr;
  std::size_t budget_used = 0;
  double best = 0.0;
  bool best_found = false;
  bool best_unseen = false;
  geo::Vec3 best_robot = geo::Vec3::Zero(), best_object = geo::Vec3::Zero();
  double shadow_volume = 0.0;
  bool shadow_complete = true;
  FusionReport report;
};

Fusion::Impl::Impl(const FusionConfig& c)
    : cfg(c),
      scratch(2 * (c.max_fused_planes + c.max_piece_planes + 12) + 8,
              c.max_fused_planes + c.max_piece_planes + 12),
      plane_buffer(c.max_piece_planes),
      best_piece(c.max_fused_planes + 6, 2 * (c.max_fused_planes + 6) + 8),
      guards(c.monitored_volume, c.guarded_volumes, leaf_planes(c)) {
  const std::size_t piece_planes = c.max_piece_planes + 6;
  slots.resize(c.max_cameras);
  for (Slot& s : slots) {
    s.entries.resize(c.max_pieces_per_camera);
    s.grown.reserve(c.max_pieces_per_camera);
    for (std::size_t i = 0; i < c.max_pieces_per_camera; ++i)
      s.grown.emplace_back(piece_planes, 2 * piece_planes + 8);
  }
  order.resize(c.max_cameras);
  stack.reserve(c.max_cameras);
  for (std::size_t i = 0; i < c.max_cameras; ++i)
    stack.emplace_back(c.max_fused_planes, 2 * c.max_fused_planes + 8);
  level_distance.resize(c.max_cameras);
  level_robot_point.resize(c.max_cameras);
  level_object_point.resize(c.max_cameras);
  tuple.resize(c.max_cameras);
  best_tuple.resize(c.max_cameras);
  reports.resize(2 * c.max_cameras);
  candidates.resize(c.max_cameras + 1);
}

Fusion::Fusion(const FusionConfig& config) {
  const auto bad = [](const char* what) {
    throw std::invalid_argument(std::string("Fusion: ") + what);
  };
  if (config.monitored_volume.empty() || !finite_box(config.monitored_volume))
    bad("monitored_volume must be a finite, non-empty box");
  if (!std::isfinite(config.human_speed_mps) || config.human_speed_mps < 0.0)
    bad("human_speed_mps must be finite and >= 0");
  if (!std::isfinite(config.shadow_contact_m) || config.shadow_contact_m < 0.0)
    bad("shadow_contact_m must be finite and >= 0");
  static_assert(kMaxGuardedVolumes == 8, "the message below names it");
  if (config.guarded_volumes.size() > kMaxGuardedVolumes) bad("more than 8 guarded_volumes");
  for (const geo::Aabb& g : config.guarded_volumes) {
    if (g.empty() || !finite_box(g) || !config.monitored_volume.intersects(g))
      bad("guarded_volumes must be finite, non-empty boxes that meet the monitored volume");
  }
  if (config.max_cameras == 0 || config.max_pieces_per_camera == 0 || config.max_piece_planes < 4 ||
      config.max_fused_planes < 6 || config.max_fused_pieces == 0)
    bad("capacities must be >= 1 (planes: piece >= 4, fused >= 6)");
  impl_ = std::make_unique<Impl>(config);
}

Fusion::~Fusion() = default;

const FusionReport& Fusion::run(const FusionInput& input) {
  return impl_->run(input);
}

const FusionConfig& Fusion::config() const {
  return impl_->cfg;
}

CameraReport* Fusion::Impl::find_report(std::uint16_t id, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (reports[i].camera_id == id) return &reports[i];
  }
  return nullptr;
}

bool Fusion::Impl::prepare(Slot& s, double r, CameraReport& rep) {
  const CameraOccupancy& occ = *s.occ;
  s.count = 0;
  for (std::size_t i = 0; i < occ.pieces.size(); ++i) {
    const Piece& pc = occ.pieces[i];
    if (pc.hull == nullptr) return false;
    if (pc.hull->empty()) continue;  // the empty set: nothing can be there
    const geo::Aabb b = pc.hull->bounds();
    if (!finite_box(b)) return false;
    Entry& e = s.entries[s.count];
    e.kind = pc.kind;
    e.index = static_cast<int>(i);
    const bool too_many = pc.hull->planes().size() > cfg.max_piece_planes;
    if (r == 0.0 && !too_many && cfg.monitored_volume.contains(b)) {
      e.poly = pc.hull;
      e.bounds = b;
    } else {
      geo::Polytope& out = *s.grown[i].poly;
      const geo::ClipStatus st = grow_polytope(
          *pc.hull, r, cfg.monitored_volume,
          std::span<geo::Plane>(plane_buffer.data(), too_many ? 0 : plane_buffer.size()), scratch,
          out);
      if (st == geo::ClipStatus::kEmpty) continue;  // outside the monitored volume
      if (st == geo::ClipStatus::kInvalidInput || out.empty()) return false;
      if (too_many || st != geo::ClipStatus::kNonEmpty) ++rep.pieces_boxed;
      e.poly = &out;
      e.bounds = out.bounds();
    }
    e.bound = pipeline::zone_lower_bound(*zone, e.bounds);
    ++s.count;
  }
  // Closest first: the first complete tuples are small and bound the rest.
  std::sort(s.entries.begin(), s.entries.begin() + static_cast<std::ptrdiff_t>(s.count),
            [](const Entry& a, const Entry& b) { return a.bound < b.bound; });
  rep.pieces_used = static_cast<int>(s.count);
  return true;
}

void Fusion::Impl::search(std::size_t k, const geo::Polytope* node, const geo::Aabb& nb) {
  Slot& s = slots[order[k]];
  FusionCounters& n = report.counters;
  for (std::size_t i = 0; i < s.count; ++i) {
    const Entry& e = s.entries[i];
    if (e.bound >= best) {  // sorted: no later piece can be closer either
      ++n.bound_pruned;
      break;
    }
    const geo::Polytope* cur = e.poly;
    if (k > 0) {
      ++n.bbox_tests;
      if (!e.bounds.intersects(nb)) {
        ++n.bbox_pruned;
        continue;
      }
      if (budget_used >= cfg.max_fused_pieces) {
        // Out of budget: what is left of this subtree is no closer than its root.
        report.fused_budget_exhausted = true;
        if (level_distance[k - 1] < best) take_partial(k);
        return;
      }
      ++n.clips;
      const geo::ClipStatus st = geo::intersect_polytopes(*node, *e.poly, scratch, *stack[k].poly);
      if (st == geo::ClipStatus::kEmpty) {
        ++n.clips_empty;
        continue;
      }
      ++budget_used;
      if (st == geo::ClipStatus::kInvalidInput || stack[k].poly->empty()) {
        // Cannot happen for valid pieces; if it does, the subtree's root bound is all we know.
        report.degraded = true;
        if (level_distance[k - 1] < best) take_partial(k);
        continue;
      }
      cur = stack[k].poly.get();
    }
    const geo::Aabb cb = k > 0 ? cur->bounds() : e.bounds;
    if (k > 0 && pipeline::zone_lower_bound(*zone, cb) >= best) {
      ++n.bound_pruned;
      continue;
    }
    ++n.distance_queries;
    const geo::Polytope* one[] = {cur};
    const pipeline::ZoneDistance zd = pipeline::minimum_distance(*zone, one);
    const double d = zd.valid ? zd.distance : 0.0;
    if (d >= best) {
      ++n.bound_pruned;
      continue;
    }
    tuple[k] = &e;
    level_distance[k] = d;
    level_robot_point[k] = zd.robot_point;
    level_object_point[k] = zd.object_point;
    if (k + 1 == used) {
      leaf(*cur, zd, d);
    } else {
      search(k + 1, cur, cb);
    }
  }
}

void Fusion::Impl::take_partial(std::size_t k) {
  best = level_distance[k - 1];
  best_robot = level_robot_point[k - 1];
  best_object = level_object_point[k - 1];
  best_found = true;
  best_unseen = false;
  best_piece.poly->clear();
  for (std::size_t j = 0; j < used; ++j)
    best_tuple[order[j]] = j < k ? tuple[j]->index : -1;
}

void Fusion::Impl::leaf(const geo::Polytope& piece, const pipeline::ZoneDistance& zd, double d) {
  FusionCounters& n = report.counters;
  bool shadow = false, unseen_only = true, unknown = false;
  for (std::size_t k = 0; k < used; ++k) {
    shadow = shadow || tuple[k]->kind == PieceKind::kRobotShadow;
    unknown = unknown || tuple[k]->kind == PieceKind::kUnknown;
    unseen_only = unseen_only && tuple[k]->kind == PieceKind::kUnseen;
  }
  if (shadow && !unknown) {
    if (d <= cfg.shadow_contact_m) {
      ++n.robot_pieces;
      return;
    }
    ++n.detached_shadow;  // shadows that do not touch the robot hide what they hide: unknown
  }
  // Guarded volumes (FUSION.md, shared/pipeline/guarded_distance.hpp): only the part of the
  // piece outside them counts.
  const geo::Polytope* counted = &piece;
  pipeline::ZoneDistance z = zd;
  if (!guards.empty()) {
    const pipeline::GuardedDistance::Result& g = guards.distance(*zone, piece, zd);
    n.clips += g.clips;
    n.clips_empty += g.clips_empty;
    n.distance_queries += g.queries;
    budget_used += g.clips;  // the guard's clips count like the search's
    report.degraded = report.degraded || g.degraded;
    if (g.outcome == pipeline::GuardedDistance::Outcome::kInside) {
      ++n.guarded;
      return;
    }
    if (g.outcome == pipeline::GuardedDistance::Outcome::kClipped) {
      z = g.zd;
      d = g.zd.valid ? g.zd.distance : 0.0;
      counted = g.part;
    }
  }
  if (d >= best) return;
  ++n.unknown_pieces;
  best = d;
  best_found = true;
  best_unseen = unseen_only;
  best_robot = z.robot_point;
  best_object = z.object_point;
  *best_piece.poly = *counted;
  for (std::size_t k = 0; k < used; ++k)
    best_tuple[order[k]] = tuple[k]->index;
}

void Fusion::Impl::shadow(std::size_t k, const geo::Polytope* node, const geo::Aabb& nb,
                          bool any_shadow) {
  Slot& s = slots[order[k]];
  for (std::size_t i = 0; i < s.count && shadow_complete; ++i) {
    const Entry& e = s.entries[i];
    if (e.kind == PieceKind::kUnknown) continue;
    const bool sh = any_shadow || e.kind == PieceKind::kRobotShadow;
    if (k + 1 == used && !sh) continue;  // unseen in every camera: unknown, not robot
    const geo::Polytope* cur = e.poly;
    if (k > 0) {
      if (!e.bounds.intersects(nb)) continue;
      // Every completion lies inside both boxes: if their overlap is farther from the zone than
      // the contact, each one is detached (unknown) and adds nothing. Exact; saves the clips.
      if (zone->valid &&
          pipeline::zone_lower_bound(*zone, intersect_boxes(e.bounds, nb)) > cfg.shadow_contact_m) {
        continue;
      }
      if (budget_used >= cfg.max_fused_pieces) {
        shadow_complete = false;
        return;
      }
      const geo::ClipStatus st = geo::intersect_polytopes(*node, *e.poly, scratch, *stack[k].poly);
      if (st == geo::ClipStatus::kEmpty) continue;
      ++budget_used;
      if (stack[k].poly->empty()) {
        shadow_complete = false;
        return;
      }
      cur = stack[k].poly.get();
    }
    const geo::Aabb cb = k > 0 ? cur->bounds() : e.bounds;
    if (zone->valid && pipeline::zone_lower_bound(*zone, cb) > cfg.shadow_contact_m) continue;
    if (k + 1 < used) {
      if (k > 0 && zone->valid) {
        const geo::Polytope* part[] = {cur};
        const pipeline::ZoneDistance pd = pipeline::minimum_distance(*zone, part);
        if (pd.valid && pd.distance > cfg.shadow_contact_m) continue;
      }
      shadow(k + 1, cur, cb, sh);
      continue;
    }
    const geo::Polytope* one[] = {cur};
    const pipeline::ZoneDistance zd = pipeline::minimum_distance(*zone, one);
    if (zd.valid && zd.distance > cfg.shadow_contact_m) continue;  // detached: unknown
    shadow_volume += geo::volume(*cur);
  }
}

bool Fusion::Impl::group_hides(const geo::Vec3& p, double tol) const {
  if (used == 0) return false;
  bool any_shadow = false;
  for (std::size_t k = 0; k < used; ++k) {
    const Slot& s = slots[order[k]];
    bool in_shadow = false, in_unseen = false;
    for (std::size_t i = 0; i < s.count; ++i) {
      const Entry& e = s.entries[i];
      if (e.kind == PieceKind::kUnknown) continue;
      if (!grow_box(e.bounds, tol).contains(p) || !e.poly->contains(p, tol)) continue;
      (e.kind == PieceKind::kRobotShadow ? in_shadow : in_unseen) = true;
      if (in_shadow) break;
    }
    if (!in_shadow && !in_unseen) return false;
    any_shadow = any_shadow || in_shadow;
  }
  return any_shadow;
}

bool Fusion::Impl::camera_hides(const CameraOccupancy& occ, const geo::Vec3& p, double tol) {
  for (const Piece& pc : occ.pieces) {
    if (pc.hull == nullptr) return true;  // corrupt: it may hide anything
    if (pc.hull->empty()) continue;
    if (grow_box(pc.hull->bounds(), tol).contains(p) && pc.hull->contains(p, tol)) return true;
  }
  return false;
}

const FusionReport& Fusion::Impl::run(const FusionInput& in) {
  const Clock::time_point t_start = Clock::now();
  report = FusionReport{};
  zone = in.zone;
  used = 0;
  budget_used = 0;
  best = std::numeric_limits<double>::infinity();
  best_found = false;
  best_unseen = false;
  shadow_volume = 0.0;
  shadow_complete = true;
  std::fill(best_tuple.begin(), best_tuple.end(), -1);
  best_piece.poly->clear();

  // Camera reports and t_ref (the newest capture of any camera used).
  std::size_t nrep = 0;
  std::uint64_t t_ref = 0;
  std::size_t cameras = 0;
  const auto add_report = [&](std::uint16_t id, int level, bool& duplicate) -> CameraReport* {
    duplicate = false;
    if (CameraReport* r = find_report(id, nrep)) {
      duplicate = true;
      return r;
    }
    if (nrep == reports.size()) {
      report.overflow = true;
      return nullptr;
    }
    CameraReport& r = reports[nrep++];
    r = CameraReport{};
    r.camera_id = id;
    r.level = level;
    return &r;
  };
  for (const CameraOccupancy& occ : in.occupancies) {
    bool dup = false;
    CameraReport* r = add_report(occ.camera_id, occ.level, dup);
    if (r == nullptr) continue;
    if (dup) {
      if (occ.level == 5 && r->level == 5) continue;  // checked below: one occupancy per id
      report.degraded = true;
      continue;
    }
    r->pieces_in = static_cast<int>(occ.pieces.size());
    if (cameras == cfg.max_cameras) {
      r->use = CameraUse::kOverCapacity;
      report.overflow = true;
      continue;
    }
    ++cameras;
    if (!occ.valid || occ.level < 0 || occ.level > 5) {
      r->use = CameraUse::kInvalid;
      report.degraded = true;
      continue;
    }
    if (occ.level == 5) {
      r->use = CameraUse::kNoOccupancy;  // until its distance is found
      continue;
    }
    if (occ.pieces.size() > cfg.max_pieces_per_camera) {
      r->use = CameraUse::kOverflow;
      report.overflow = true;
      report.degraded = true;
      continue;
    }
    r->use = CameraUse::kFused;
    slots[used].occ = &occ;
    slots[used].report = static_cast<std::size_t>(r - reports.data());
    ++used;
    t_ref = std::max(t_ref, occ.capture_ns);
  }
  for (std::size_t i = 0; i < in.distances.size(); ++i) {
    const CameraDistance& cd = in.distances[i];
    if (earlier_distance(in.distances, i)) {
      report.degraded = true;  // a second distance of one camera: only the first counts
      continue;
    }
    bool dup = false;
    CameraReport* r = add_report(cd.camera_id, 5, dup);
    if (r == nullptr) continue;
    if (dup && r->level != 5) {
      report.degraded = true;  // the id is a camera of another level: the distance is ignored
      continue;
    }
    if (!dup) {
      if (cameras == cfg.max_cameras) {
        r->use = CameraUse::kOverCapacity;
        report.overflow = true;
        continue;
      }
      ++cameras;
      r->use = CameraUse::kNoOccupancy;
    }
    if (r->use != CameraUse::kNoOccupancy) continue;  // its occupancy is invalid or ignored
    t_ref = std::max(t_ref, cd.capture_ns);
  }
  report.t_ref_ns = t_ref;
  report.cameras = std::span<const CameraReport>(reports.data(), nrep);

  if (zone == nullptr || !zone->valid || zone->count <= 0) {
    // The robot's place is unknown: nothing is known to be safe.
    report.distance = 0.0;
    report.degraded = true;
    report.total_ns = since(t_start);
    return report;
  }
  report.robot_volume_m3 = robot_volume(*zone);

  // Step 1: growth to t_ref and the monitored volume.
  Clock::time_point t0 = Clock::now();
  std::size_t kept = 0;
  for (std::size_t k = 0; k < used; ++k) {
    Slot& s = slots[k];
    CameraReport& rep = reports[s.report];
    rep.age_ns = t_ref - s.occ->capture_ns;
    rep.growth_m = cfg.human_speed_mps * static_cast<double>(rep.age_ns) * 1e-9;
    if (!prepare(s, rep.growth_m, rep)) {
      rep.use = CameraUse::kInvalid;  // left out: the intersection over the others is a superset
      report.degraded = true;
      continue;
    }
    if (rep.pieces_boxed > 0) report.degraded = true;
    if (kept != k) std::swap(slots[kept], slots[k]);
    ++kept;
  }
  used = kept;
  // Fewest pieces first: the branching is smallest near the root.
  for (std::size_t k = 0; k < used; ++k)
    order[k] = k;
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(used),
            [&](std::size_t a, std::size_t b) { return slots[a].count < slots[b].count; });
  report.fused_cameras = static_cast<int>(used);
  report.step_ns[static_cast<std::size_t>(Step::kPrepare)] = since(t0);

  // Step 2: A.e/B.b and C.b by branch and bound.
  t0 = Clock::now();
  if (used > 0) {
    search(0, nullptr, cfg.monitored_volume);
    report.fused_distance = best;
    report.fused_robot_point = best_robot;
    report.fused_object_point = best_object;
    report.fused_unseen_only = best_found && best_unseen;
    report.closest_piece = best_piece.poly->empty() ? nullptr : best_piece.poly.get();
    if (report.fused_budget_exhausted) report.overflow = true;
    for (std::size_t k = 0; k < used; ++k) {
      CameraReport& rep = reports[slots[k].report];
      rep.closest_piece = best_tuple[k];
      const std::span<const Piece> pieces = slots[k].occ->pieces;
      if (best_tuple[k] >= 0 && static_cast<std::size_t>(best_tuple[k]) < pieces.size()) {
        rep.has_closest = true;
        rep.closest_kind = pieces[static_cast<std::size_t>(best_tuple[k])].kind;
      }
    }
  }
  report.step_ns[static_cast<std::size_t>(Step::kFuseDistance)] = since(t0);

  // Step 3: the fused robot shadow.
  t0 = Clock::now();
  if (used > 0 && cfg.measure_shadow_volume) {
    budget_used = 0;
    shadow(0, nullptr, cfg.monitored_volume, false);
    report.shadow_volume_complete = shadow_complete;
    if (!shadow_complete) {
      report.overflow = true;
      shadow_volume = std::numeric_limits<double>::infinity();
    }
    report.shadow_volume_m3 = shadow_volume;
    report.shadow_beyond_robot_m3 = std::max(0.0, shadow_volume - report.robot_volume_m3);
  }
  report.step_ns[static_cast<std::size_t>(Step::kShadowVolume)] = since(t0);

  // Step 4: C.c.
  t0 = Clock::now();
  distance_fusion(in);
  report.step_ns[static_cast<std::size_t>(Step::kDistanceFusion)] = since(t0);
  report.total_ns = since(t_start);
  return report;
}

void Fusion::Impl::distance_fusion(const FusionInput& in) {
  std::size_t nc = 0;
  if (used > 0) {
    Candidate& c = candidates[nc++];
    c = Candidate{};
    c.distance = report.fused_distance;
    c.robot_point = report.fused_robot_point;
    c.object_point = report.fused_object_point;
    c.unseen = report.fused_unseen_only;
    // Only the overall closest fused piece is known: it is evidence when something detected it.
    c.has_detected = std::isfinite(report.fused_distance) && !c.unseen;
    c.detected_distance = c.distance;
    c.detected_point = c.object_point;
    c.id = kFusedGroup;
  }
  const std::size_t nrep = report.cameras.size();
  for (std::size_t i = 0; i < in.distances.size(); ++i) {
    const CameraDistance& cd = in.distances[i];
    if (earlier_distance(in.distances, i)) continue;
    CameraReport* r = find_report(cd.camera_id, nrep);
    if (r == nullptr || r->level != 5 || r->use != CameraUse::kNoOccupancy) continue;
    const CameraOccupancy* occ = nullptr;
    for (const CameraOccupancy& o : in.occupancies) {
      if (o.camera_id == cd.camera_id && o.level == 5 && o.valid) {
        occ = &o;
        break;
      }
    }
    r->age_ns = report.t_ref_ns - cd.capture_ns;
    const double age_s = static_cast<double>(r->age_ns) * 1e-9;
    // A negative or NaN robot speed is no bound at all: +inf.
    const double v_robot =
        in.robot_speed_mps >= 0.0 ? in.robot_speed_mps : std::numeric_limits<double>::infinity();
    r->growth_m = r->age_ns == 0 ? 0.0 : (cfg.human_speed_mps + v_robot) * age_s;
    if (std::isnan(r->growth_m)) r->growth_m = std::numeric_limits<double>::infinity();
    const wire::MinimumDistance& md = cd.distance;
    const bool no_object = (md.flags & wire::distance_flag::kNoObject) != 0;
    double d =
        no_object ? std::numeric_limits<double>::infinity() : static_cast<double>(md.distance);
    if (!(d >= 0.0)) d = 0.0;  // NaN or negative: nothing known
    if (std::isfinite(d)) d = std::max(0.0, d - r->growth_m);
    r->distance = d;
    if (occ == nullptr) {
      report.degraded = true;
      continue;  // stays kNoOccupancy: not a candidate
    }
    if (nc == candidates.size()) {
      report.overflow = true;
      continue;
    }
    Candidate& c = candidates[nc++];
    c = Candidate{};
    c.distance = d;
    c.robot_point = {md.robot_point.x, md.robot_point.y, md.robot_point.z};
    c.object_point = {md.object_point.x, md.object_point.y, md.object_point.z};
    c.unseen = (md.flags & wire::distance_flag::kUnseenSpaceClosest) != 0;
    r->has_closest = !no_object;
    r->closest_kind = c.unseen ? PieceKind::kUnseen : PieceKind::kUnknown;
    c.detected_point = {md.detected_point.x, md.detected_point.y, md.detected_point.z};
    c.has_detected = !no_object && (md.flags & wire::distance_flag::kNoDetectedObject) == 0 &&
                     c.detected_point.allFinite();
    // Aged like the distance; never below it (a NaN reads as 0: the strongest evidence).
    double dd = static_cast<double>(md.detected_distance);
    if (!(dd >= 0.0)) dd = 0.0;
    if (std::isfinite(dd)) dd = std::max(0.0, dd - r->growth_m);
    c.detected_distance = dd;
    c.tol = r->growth_m;
    c.id = cd.camera_id;
    c.report = static_cast<std::size_t>(r - reports.data());
    c.occ = occ;
    r->use = CameraUse::kPlausible;
  }

  // Principle 2: a candidate whose shadow or blind space holds another's closest detected
  // point, where that point is closer than the candidate's own distance. Unseen space is no
  // evidence: what j cannot see in i's shadow nobody sees (FUSION.md, "Plausibility").
  for (std::size_t i = 0; i < nc; ++i) {
    Candidate& ci = candidates[i];
    for (std::size_t j = 0; j < nc && ci.plausible; ++j) {
      const Candidate& cj = candidates[j];
      // Only a closer claim matters: if j's point is no closer than i's distance, i's missing
      // it does not make i's distance too large for it.
      if (i == j || !cj.has_detected || !(cj.detected_distance < ci.distance)) continue;
      const double tol = ci.tol + cj.tol + kContainTol;
      const bool hides = ci.occ == nullptr ? group_hides(cj.detected_point, tol)
                                           : camera_hides(*ci.occ, cj.detected_point, tol);
      if (hides) {
        ci.plausible = false;
        if (ci.occ != nullptr) {
          reports[ci.report].use = CameraUse::kImplausible;
          reports[ci.report].implausible_by = cj.id;
        }
      }
    }
  }

  if (nc == 0) {
    report.no_candidate = true;
    report.distance = 0.0;
    return;
  }
  // The largest plausible candidate; with none plausible, the smallest of all.
  std::size_t pick = nc;
  for (std::size_t i = 0; i < nc; ++i) {
    if (candidates[i].plausible &&
        (pick == nc || candidates[i].distance > candidates[pick].distance))
      pick = i;
  }
  if (pick == nc) {
    pick = 0;
    for (std::size_t i = 1; i < nc; ++i) {
      if (candidates[i].distance < candidates[pick].distance) pick = i;
    }
  }
  const Candidate& c = candidates[pick];
  report.distance = c.distance;
  report.robot_point = c.robot_point;
  report.object_point = c.object_point;
  report.unseen_only = c.unseen;
  report.camera_id = c.id;
  report.source = c.occ == nullptr ? Source::kFused : Source::kLevel5;
  if (c.occ != nullptr) reports[c.report].use = CameraUse::kChosen;
}

}  // namespace vigil::fusion
