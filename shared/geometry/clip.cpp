#include "shared/geometry/clip.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace vigil::geo {

namespace {

constexpr std::int8_t kIn = -1;
constexpr std::int8_t kOn = 0;
constexpr std::int8_t kOut = 1;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Unit-normal copy of p; false when p is not finite or its normal is zero.
bool normalise(const Plane& p, Plane& out) {
  if (!p.normal.allFinite() || !std::isfinite(p.offset)) return false;
  const double n = p.normal.norm();
  if (!(n > 0.0)) return false;
  out.normal = p.normal / n;
  out.offset = p.offset / n;
  return out.normal.allFinite() && std::isfinite(out.offset);
}

bool valid_planes(std::span<const Plane> planes) {
  Plane unused;
  for (const Plane& p : planes) {
    if (!normalise(p, unused)) return false;
  }
  return true;
}

bool valid_tol(double tol) {
  return std::isfinite(tol) && tol >= 0.0;
}

// A box thinner than tol on some axis holds no volume (see the header on touching contact).
bool thin(const Aabb& b, double tol) {
  return b.empty() || ((b.max - b.min).array() <= tol).any();
}

ClipStatus fail(Polytope& out, ClipStatus s) {
  out.clear();
  return s;
}

// Conservative answer when the exact one cannot be given: the box `b` (a superset of the result).
ClipStatus superset(Polytope& out, const Aabb& b, ClipStatus s) {
  if (!out.set_aabb(b)) out.clear();
  return s;
}

}  // namespace

ClipScratch::ClipScratch(std::size_t max_vertices, std::size_t max_planes)
    : max_vertices_(max_vertices), max_planes_(max_planes) {
  // Internal sizes leave room for one round's new vertices and rewritten faces on top of a body
  // at the declared limits (a round adds at most one cut per face and rewrites each face with one
  // extra vertex), and slack so that garbage collection is rare.
  const std::size_t v = std::max<std::size_t>(max_vertices, 8);
  const std::size_t f = std::max<std::size_t>(max_planes, 6);
  const std::size_t pool = 2 * (v + f) + 8;
  const std::size_t idx = 8 * (v + f) + 64;
  pos_.resize(pool);
  dist_.resize(pool);
  side_.resize(pool);
  live_.resize(pool);
  live_next_.resize(pool);
  link_.resize(pool);
  cut_head_.resize(pool);
  stamp_.resize(pool);
  remap_.resize(pool);
  faces_.resize(f + 2);
  faces_next_.resize(f + 2);
  idx_.resize(idx);
  spare_.resize(idx);
  cuts_.resize(v + f + 8);
}

namespace detail {

// One clipping session over a ClipScratch: the body is faces_ (index lists into pos_), its
// vertices live_. Each clip() is one Sutherland-Hodgman round. It writes the new faces to
// faces_next_, appends to the index buffer and the pool, and only commits (swaps faces, replaces
// live_) when the round succeeds: a failed round leaves the body as it was.
class Clipper {
 public:
  enum class Step { kUnchanged, kCut, kEmpty, kOverflow, kFailure };

  Clipper(ClipScratch& s, double tol) : s_(s), tol_(tol) {}

  // Body = box b, faces counter-clockwise seen from outside. False if the scratch is too small.
  bool start_box(const Aabb& b) {
    if (s_.max_vertices_ < 8 || s_.max_planes_ < 6) return false;
    for (std::uint32_t i = 0; i < 8; ++i) {
      s_.pos_[i] = Vec3((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(),
                        (i & 4) ? b.max.z() : b.min.z());
      s_.live_[i] = i;
      s_.stamp_[i] = 0;
    }
    static constexpr std::uint32_t kQuads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                                   {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (std::uint32_t f = 0; f < 6; ++f) {
      const int axis = static_cast<int>(f / 2);
      const bool upper = (f % 2) == 1;
      ClipScratch::Face& face = s_.faces_[f];
      face.plane.normal = Vec3::Zero();
      face.plane.normal[axis] = upper ? 1.0 : -1.0;
      face.plane.offset = upper ? b.max[axis] : -b.min[axis];
      face.begin = 4 * f;
      face.count = 4;
      face.from_bound = true;
      for (std::uint32_t k = 0; k < 4; ++k)
        s_.idx_[4 * f + k] = kQuads[f][k];
    }
    pool_ = 8;
    nlive_ = 8;
    nfaces_ = 6;
    nidx_ = 24;
    live_idx_ = 24;
    round_ = 0;
    return true;
  }

  // Box around the body's vertices: a superset of the body, hence of every later result.
  Aabb bounds() const {
    Aabb b;
    for (std::size_t k = 0; k < nlive_; ++k)
      b.extend(s_.pos_[s_.live_[k]]);
    return b;
  }

  // Clips the body by the half-space q (unit normal). The loops work on local copies of the
  // scratch pointers and counters: the int8 stores to side_ could alias anything else.
  Step clip(const Plane& q) {
    ++round_;
    const Vec3* const pos = s_.pos_.data();
    double* const dist = s_.dist_.data();
    std::int8_t* const side = s_.side_.data();
    const std::uint32_t* const live = s_.live_.data();
    const std::size_t nlive = nlive_;
    const double tol = tol_;
    std::size_t nin = 0;
    std::size_t nout = 0;
    for (std::size_t k = 0; k < nlive; ++k) {
      const std::uint32_t v = live[k];
      const double d = q.signed_distance(pos[v]);
      dist[v] = d;
      const bool out = d > tol;
      const bool in = d < -tol;
      side[v] = static_cast<std::int8_t>(out - in);  // kOut, kIn or kOn
      nin += in;
      nout += out;
    }
    if (nout == 0) {  // q does not cut (redundant, or touching the body)
      if (nlive - nin >= 3) adopt_coincident(q);
      return Step::kUnchanged;
    }
    if (nin == 0) return Step::kEmpty;  // what is left lies within tol of q: no volume
    if (!make_room()) return Step::kOverflow;

    const ClipScratch::Face* const faces = s_.faces_.data();
    ClipScratch::Face* const next_faces = s_.faces_next_.data();
    std::uint32_t* const idx = s_.idx_.data();  // after make_room: it may swap buffers
    const std::size_t nfaces = nfaces_;
    std::size_t nidx = nidx_;
    ncuts_ = 0;
    std::size_t ncap = 0;
    std::uint32_t cap_start = kNone;
    std::size_t kept_faces = 0;
    std::size_t kept_idx = 0;
    for (std::size_t f = 0; f < nfaces; ++f) {
      const ClipScratch::Face& face = faces[f];
      const std::uint32_t* const vs = idx + face.begin;
      const std::uint32_t n = face.count;
      bool any_out = false;
      for (std::uint32_t k = 0; k < n && !any_out; ++k)
        any_out = side[vs[k]] == kOut;
      if (!any_out) {  // untouched: keep as is
        next_faces[kept_faces++] = face;
        kept_idx += n;
        continue;
      }
      // Sutherland-Hodgman: keep the vertices not outside, add a cut where an edge crosses q
      // strictly (inside -> outside), so no new vertex is created within tol of an old one.
      const std::size_t begin = nidx;
      std::uint32_t entry = kNone;
      std::uint32_t exit = kNone;
      int leaves = 0;
      for (std::uint32_t k = 0; k < n; ++k) {
        const std::uint32_t p = vs[k];
        const std::uint32_t r = vs[k + 1 == n ? 0 : k + 1];
        const std::int8_t sp = side[p];
        const std::int8_t sr = side[r];
        if (sp != kOut) idx[nidx++] = p;
        if (sp != kOut && sr == kOut) {
          if (++leaves > 1) return Step::kFailure;  // a convex face crosses a plane once
          exit = p;
          if (sp == kIn) {
            exit = cut(p, r, face.plane, q);
            if (exit == kNone) return Step::kOverflow;
            idx[nidx++] = exit;
          }
        } else if (sp == kOut && sr != kOut) {
          entry = r;
          if (sr == kIn) {
            entry = cut(r, p, face.plane, q);
            if (entry == kNone) return Step::kOverflow;
            idx[nidx++] = entry;
          }
        }
      }
      const std::size_t emitted = nidx - begin;
      if (emitted == 0) continue;  // face entirely outside: gone
      if (leaves != 1) return Step::kFailure;
      // The removed part of the face is replaced by the edge exit -> entry; the cap traverses it
      // the other way round, so on the cap entry is followed by exit.
      if (entry != exit) {
        if (s_.stamp_[entry] == round_) return Step::kFailure;  // two cap edges leave entry
        s_.stamp_[entry] = round_;
        s_.link_[entry] = exit;
        cap_start = entry;
        ++ncap;
      }
      if (emitted < 3) {  // only a vertex or an edge on q is left: the cap covers it
        nidx = begin;
        continue;
      }
      ClipScratch::Face& kept = next_faces[kept_faces++];
      kept.plane = face.plane;
      kept.from_bound = face.from_bound;
      kept.begin = static_cast<std::uint32_t>(begin);
      kept.count = static_cast<std::uint32_t>(emitted);
      kept_idx += emitted;
    }

    // Cap polygon: follow the chain; it must be one cycle through every cap edge.
    if (ncap < 3) return Step::kFailure;
    const std::size_t cap_begin = nidx;
    std::uint32_t v = cap_start;
    std::size_t steps = 0;
    do {
      if (s_.stamp_[v] != round_ || steps == ncap) return Step::kFailure;
      idx[nidx++] = v;
      ++steps;
      v = s_.link_[v];
    } while (v != cap_start);
    if (steps != ncap) return Step::kFailure;
    if (kept_faces + 1 > s_.max_planes_) return Step::kOverflow;
    ClipScratch::Face& cap = next_faces[kept_faces++];
    cap.plane = q;
    cap.begin = static_cast<std::uint32_t>(cap_begin);
    cap.count = static_cast<std::uint32_t>(steps);
    cap.from_bound = false;
    kept_idx += steps;

    // Commit: the body's vertices are the kept old ones and the cuts.
    std::uint32_t* const next = s_.live_next_.data();
    std::size_t nl = 0;
    for (std::size_t k = 0; k < nlive; ++k) {
      const std::uint32_t u = live[k];
      next[nl] = u;
      nl += side[u] != kOut;
    }
    for (std::size_t k = 0; k < ncuts_; ++k)
      next[nl++] = s_.cuts_[k].vertex;
    s_.live_.swap(s_.live_next_);
    s_.faces_.swap(s_.faces_next_);
    nlive_ = nl;
    nfaces_ = kept_faces;
    nidx_ = nidx;
    live_idx_ = kept_idx;
    if (nlive_ > s_.max_vertices_) return Step::kOverflow;
    return Step::kCut;
  }

  // Writes the body to out: welded vertices, the planes of faces that keep 3 distinct corners.
  ClipStatus emit(Polytope& out) {
    if (nlive_ == 0 || nfaces_ == 0) return fail(out, ClipStatus::kEmpty);
    // Weld vertices joined by an edge shorter than tol (union-find over face edges).
    for (std::size_t k = 0; k < nlive_; ++k)
      s_.remap_[s_.live_[k]] = s_.live_[k];
    const double tol2 = tol_ * tol_;
    for (std::size_t f = 0; f < nfaces_; ++f) {
      const ClipScratch::Face& face = s_.faces_[f];
      for (std::uint32_t k = 0; k < face.count; ++k) {
        const std::uint32_t p = s_.idx_[face.begin + k];
        const std::uint32_t r = s_.idx_[face.begin + (k + 1 == face.count ? 0 : k + 1)];
        if ((s_.pos_[p] - s_.pos_[r]).squaredNorm() <= tol2) {
          const std::uint32_t a = root(p);
          const std::uint32_t b = root(r);
          if (a != b) s_.remap_[std::max(a, b)] = std::min(a, b);
        }
      }
    }
    // Distinct corners, collected from the faces (so no vertex that no face uses).
    ++round_;
    std::size_t nv = 0;
    for (std::size_t f = 0; f < nfaces_; ++f) {
      const ClipScratch::Face& face = s_.faces_[f];
      for (std::uint32_t k = 0; k < face.count; ++k) {
        const std::uint32_t r = root(s_.idx_[face.begin + k]);
        if (s_.stamp_[r] != round_) {
          s_.stamp_[r] = round_;
          s_.live_next_[nv++] = r;
        }
      }
    }
    // Faces that still have 3 corners after welding, and the thickness test (kEmpty if the body
    // lies within tol of one of its own face planes).
    std::size_t np = 0;
    for (std::size_t f = 0; f < nfaces_; ++f) {
      const ClipScratch::Face& face = s_.faces_[f];
      int changes = 0;
      for (std::uint32_t k = 0; k < face.count && changes < 3; ++k) {
        const std::uint32_t p = root(s_.idx_[face.begin + k]);
        const std::uint32_t r = root(s_.idx_[face.begin + (k + 1 == face.count ? 0 : k + 1)]);
        changes += p != r;
      }
      s_.faces_[f].count = changes >= 3 ? face.count : 0;  // 0: no plane in the result
      if (changes < 3) continue;
      ++np;
      bool deep = false;
      for (std::size_t k = 0; k < nv && !deep; ++k) {
        deep = face.plane.signed_distance(s_.pos_[s_.live_next_[k]]) < -tol_;
      }
      if (!deep) return fail(out, ClipStatus::kEmpty);
    }
    if (np < 4) return fail(out, ClipStatus::kEmpty);
    if (nv > out.vertex_capacity() || np > out.plane_capacity()) {
      Aabb b;
      for (std::size_t k = 0; k < nv; ++k)
        b.extend(s_.pos_[s_.live_next_[k]]);
      return superset(out, b, ClipStatus::kOverflow);
    }
    out.clear();
    for (std::size_t k = 0; k < nv; ++k)
      out.push_vertex(s_.pos_[s_.live_next_[k]]);
    for (std::size_t f = 0; f < nfaces_; ++f) {
      if (s_.faces_[f].count > 0) out.push_plane(s_.faces_[f].plane);
    }
    return ClipStatus::kNonEmpty;
  }

 private:
  std::uint32_t root(std::uint32_t v) {
    while (s_.remap_[v] != v) {
      s_.remap_[v] = s_.remap_[s_.remap_[v]];  // path halving
      v = s_.remap_[v];
    }
    return v;
  }

  // q touches the body without cutting it: where it coincides with a face of the starting box,
  // the face takes q's plane, so the result names the input's planes rather than the box's.
  void adopt_coincident(const Plane& q) {
    for (std::size_t f = 0; f < nfaces_; ++f) {
      ClipScratch::Face& face = s_.faces_[f];
      if (!face.from_bound || face.plane.normal.dot(q.normal) <= 0.0) continue;
      bool on = true;
      for (std::uint32_t k = 0; k < face.count && on; ++k) {
        on = s_.side_[s_.idx_[face.begin + k]] == kOn;
      }
      if (on) {
        face.plane = q;
        face.from_bound = false;
      }
    }
  }

  // The vertex where edge (in, out) of the face on plane `face` crosses q, shared by the edge's
  // two faces. First placed by interpolation along the edge; when the second face meets the edge,
  // moved to the intersection of the three planes, which depends on the input planes only, so the
  // errors of successive cuts do not add up.
  std::uint32_t cut(std::uint32_t in, std::uint32_t out, const Plane& face, const Plane& q) {
    // The cuts of this round are listed per outside vertex (a handful at most).
    const bool listed = s_.stamp_[out] == round_;
    for (std::uint32_t k = listed ? s_.cut_head_[out] : kNone; k != kNone; k = s_.cuts_[k].next) {
      ClipScratch::Cut& c = s_.cuts_[k];
      if (c.in != in) continue;
      refine(s_.pos_[c.vertex], c.face, face, q);
      return c.vertex;
    }
    if (ncuts_ == s_.cuts_.size() || pool_ == s_.pos_.size()) return kNone;
    // Interpolate from the inside end: the same edge always gives bit-identical points.
    const double di = s_.dist_[in];
    const double t = di / (di - s_.dist_[out]);
    const std::uint32_t v = static_cast<std::uint32_t>(pool_++);
    s_.pos_[v] = s_.pos_[in] + t * (s_.pos_[out] - s_.pos_[in]);
    s_.side_[v] = kOn;
    s_.stamp_[v] = 0;
    s_.cuts_[ncuts_] = {in, listed ? s_.cut_head_[out] : kNone, v, face};
    s_.cut_head_[out] = static_cast<std::uint32_t>(ncuts_++);
    s_.stamp_[out] = round_;
    return v;
  }

  // x := the point common to planes a, b, q if they are well conditioned (not nearly parallel)
  // and it agrees with x (a safeguard against inconsistent topology); else x stays.
  void refine(Vec3& x, const Plane& a, const Plane& b, const Plane& q) const {
    const Vec3 bq = b.normal.cross(q.normal);
    const double det = a.normal.dot(bq);
    if (std::abs(det) < 1e-2) return;
    const Vec3 p = (a.offset * bq + b.offset * q.normal.cross(a.normal) +
                    q.offset * a.normal.cross(b.normal)) /
                   det;
    if ((p - x).squaredNorm() <= tol_ * tol_) x = p;
  }

  // Room for one round: every face rewritten with one more vertex, a cap, a cut per face.
  bool make_room() {
    const std::size_t need_idx = live_idx_ + 2 * nfaces_ + 2;
    if (nidx_ + need_idx > s_.idx_.size()) {
      std::size_t w = 0;
      for (std::size_t f = 0; f < nfaces_; ++f) {
        ClipScratch::Face& face = s_.faces_[f];
        std::copy_n(&s_.idx_[face.begin], face.count, &s_.spare_[w]);
        face.begin = static_cast<std::uint32_t>(w);
        w += face.count;
      }
      s_.idx_.swap(s_.spare_);
      nidx_ = w;
      if (nidx_ + need_idx > s_.idx_.size()) return false;
    }
    if (pool_ + nfaces_ + 2 > s_.pos_.size()) {
      // live_ is ascending (kept vertices in order, then the new cuts), so moving vertex
      // live_[k] down to k never overwrites a vertex still to be moved.
      for (std::size_t k = 0; k < nlive_; ++k) {
        const std::uint32_t old = s_.live_[k];
        s_.pos_[k] = s_.pos_[old];
        s_.stamp_[k] = 0;
        s_.remap_[old] = static_cast<std::uint32_t>(k);
        s_.live_[k] = static_cast<std::uint32_t>(k);
      }
      for (std::size_t f = 0; f < nfaces_; ++f) {
        const ClipScratch::Face& face = s_.faces_[f];
        for (std::uint32_t k = 0; k < face.count; ++k) {
          s_.idx_[face.begin + k] = s_.remap_[s_.idx_[face.begin + k]];
        }
      }
      pool_ = nlive_;
      if (pool_ + nfaces_ + 2 > s_.pos_.size()) return false;
    }
    return true;
  }

  ClipScratch& s_;
  double tol_;
  std::size_t pool_ = 0;      // pool entries in use (live and dead)
  std::size_t nlive_ = 0;     // entries of live_
  std::size_t nfaces_ = 0;    // faces of the body
  std::size_t nidx_ = 0;      // index buffer entries in use (live and garbage)
  std::size_t live_idx_ = 0;  // index entries of the body's faces
  std::size_t ncuts_ = 0;     // cuts of the current round
  std::uint32_t round_ = 0;
};

}  // namespace detail

namespace {

// Clips the box `start` by every plane of each span in turn and writes the result to out.
ClipStatus clip_box(const Aabb& start, std::span<const Plane> first, std::span<const Plane> second,
                    ClipScratch& scratch, Polytope& out, double tol) {
  if (thin(start, tol)) return fail(out, ClipStatus::kEmpty);
  detail::Clipper c(scratch, tol);
  if (!c.start_box(start)) return superset(out, start, ClipStatus::kOverflow);
  bool skipped = false;  // a plane was left out: the result is a superset
  for (std::span<const Plane> planes : {first, second}) {
    for (const Plane& p : planes) {
      Plane q;
      normalise(p, q);  // validated by the caller
      switch (c.clip(q)) {
        case detail::Clipper::Step::kUnchanged:
        case detail::Clipper::Step::kCut:
          break;
        case detail::Clipper::Step::kEmpty:
          return fail(out, ClipStatus::kEmpty);
        case detail::Clipper::Step::kOverflow:
          return superset(out, c.bounds(), ClipStatus::kOverflow);
        case detail::Clipper::Step::kFailure:
          skipped = true;  // the body is as before this plane: a superset of the result
          break;
      }
    }
  }
  const ClipStatus s = c.emit(out);
  return skipped && s == ClipStatus::kNonEmpty ? ClipStatus::kNumericalFailure : s;
}

bool finite_vertices(const Polytope& p) {
  for (const Vec3& v : p.vertices()) {
    if (!v.allFinite()) return false;
  }
  return true;
}

}  // namespace

ClipStatus intersect_polytopes(const Polytope& a, const Polytope& b, ClipScratch& scratch,
                               Polytope& out, double tol) {
  // Validate everything before writing out (out may alias a or b).
  if (!valid_tol(tol) || !finite_vertices(a) || !finite_vertices(b) || !valid_planes(a.planes()) ||
      !valid_planes(b.planes())) {
    return fail(out, ClipStatus::kInvalidInput);
  }
  if (a.empty() || b.empty()) return fail(out, ClipStatus::kEmpty);
  // Bounding-box pre-check: disjoint (or touching) boxes give kEmpty without clipping.
  const Aabb ba = a.bounds();
  const Aabb bb = b.bounds();
  Aabb start;
  start.min = ba.min.cwiseMax(bb.min);
  start.max = ba.max.cwiseMin(bb.max);
  return clip_box(start, a.planes(), b.planes(), scratch, out, tol);
}

ClipStatus polytope_from_planes(std::span<const Plane> planes, const Aabb& bound,
                                ClipScratch& scratch, Polytope& out, double tol) {
  if (!valid_tol(tol) || !valid_planes(planes)) return fail(out, ClipStatus::kInvalidInput);
  if (bound.empty()) return fail(out, ClipStatus::kEmpty);  // e.g. the default Aabb
  if (!bound.min.allFinite() || !bound.max.allFinite()) {
    return fail(out, ClipStatus::kInvalidInput);
  }
  return clip_box(bound, planes, {}, scratch, out, tol);
}

namespace {

// Area of the convex hull of the points that for_each(fn) visits (2D, about the origin), by
// gift wrapping: no buffer, correct also with duplicates and non-extreme points. O(h * k).
template <class ForEach>
double hull_area(const ForEach& for_each, std::size_t k) {
  Vec2 start;
  bool first = true;
  for_each([&](const Vec2& q) {
    if (first || q.x() < start.x() || (q.x() == start.x() && q.y() < start.y())) start = q;
    first = false;
  });
  double twice_area = 0.0;
  Vec2 cur = start;
  for (std::size_t step = 0; step <= k; ++step) {  // a hull has at most k corners
    Vec2 next = cur;
    for_each([&](const Vec2& q) {
      if (q == cur) return;
      if (next == cur) {
        next = q;
        return;
      }
      const Vec2 a = next - cur;
      const Vec2 b = q - cur;
      const double o = a.x() * b.y() - a.y() * b.x();
      if (o < 0.0 || (o == 0.0 && b.squaredNorm() > a.squaredNorm())) next = q;
    });
    twice_area += cur.x() * next.y() - cur.y() * next.x();
    cur = next;
    if (cur == start) break;
  }
  if (cur != start) twice_area += cur.x() * start.y() - cur.y() * start.x();  // not closed
  return 0.5 * twice_area;
}

}  // namespace

double volume(const Polytope& p, double tol) {
  const std::span<const Vec3> vs = p.vertices();
  const std::span<const Plane> planes = p.planes();
  if (vs.empty()) return 0.0;
  if (!valid_tol(tol) || !finite_vertices(p) || !valid_planes(planes)) {
    return std::numeric_limits<double>::infinity();
  }
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : vs)
    c += v;
  c /= static_cast<double>(vs.size());

  // Faces of up to kBuffered corners are gathered on the stack; larger ones are scanned again
  // per hull step (slower, but no capacity limit and no heap).
  constexpr std::size_t kBuffered = 128;
  std::array<Vec2, kBuffered> buf;
  double total = 0.0;
  for (std::size_t f = 0; f < planes.size(); ++f) {
    Plane pl;
    normalise(planes[f], pl);
    bool duplicate = false;
    for (std::size_t g = 0; g < f && !duplicate; ++g) {
      const double dot = planes[g].normal.dot(pl.normal);
      if (dot <= 0.0 || dot * dot <= 0.81 * planes[g].normal.squaredNorm()) continue;
      Plane o;
      normalise(planes[g], o);
      duplicate = o.normal.dot(pl.normal) > 1.0 - 1e-12 && std::abs(o.offset - pl.offset) <= tol;
    }
    if (duplicate) continue;
    // In-plane frame centred on the face's corners (precision far from the origin).
    Eigen::Index least = 0;
    pl.normal.cwiseAbs().minCoeff(&least);
    const Vec3 u = pl.normal.cross(Vec3::Unit(least)).normalized();
    const Vec3 w = pl.normal.cross(u);
    std::size_t k = 0;
    Vec3 centre = Vec3::Zero();
    for (const Vec3& v : vs) {
      if (std::abs(pl.signed_distance(v)) > tol) continue;
      centre += v;
      ++k;
    }
    if (k < 3) continue;  // plane touches in an edge or a vertex: no face
    centre /= static_cast<double>(k);
    const auto project = [&](const Vec3& v) {
      const Vec3 d = v - centre;
      return Vec2(d.dot(u), d.dot(w));
    };
    double area = 0.0;
    if (k <= kBuffered) {
      std::size_t n = 0;
      for (const Vec3& v : vs) {
        if (std::abs(pl.signed_distance(v)) <= tol) buf[n++] = project(v);
      }
      area = hull_area(
          [&](const auto& fn) {
            for (std::size_t i = 0; i < n; ++i)
              fn(buf[i]);
          },
          n);
    } else {
      area = hull_area(
          [&](const auto& fn) {
            for (const Vec3& v : vs) {
              if (std::abs(pl.signed_distance(v)) <= tol) fn(project(v));
            }
          },
          k);
    }
    total += (pl.offset - pl.normal.dot(c)) * std::abs(area) / 3.0;
  }
  return total;
}

}  // namespace vigil::geo
