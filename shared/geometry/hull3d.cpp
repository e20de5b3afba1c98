// Quickhull in 3D (Barber, Dobkin, Huhdanpaa 1996) on a half-edge mesh with polygonal faces.
// Robustness follows the merging scheme of J. E. Lloyd's QuickHull3D: after each point is added,
// a new face whose neighbour is coplanar or concave within the tolerance is merged with it, and
// vertices left with only two faces are removed, so every edge stays convex by more than the
// tolerance and rounding can never flip the topology. All memory lives in Hull3dScratch.
#include "shared/geometry/hull3d.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vigil::geo {

namespace {
constexpr std::size_t kMaxPoints = 100'000'000;  // keeps every index inside int32
// Depth (in tolerances) below the surface down to which a dropped point is still re-checked
// against the final planes once faces have been merged.
constexpr double kNearBand = 16.0;
// Thickness (in tolerances) up to which a cloud whose solid hull collapsed is output as flat.
constexpr double kFlatFallback = 100.0;

constexpr std::size_t face_capacity(std::size_t n) {
  return 2 * n + 8;
}
constexpr std::size_t edge_capacity(std::size_t n) {
  return 6 * n + 24;
}
}  // namespace

Hull3dScratch::Hull3dScratch(std::size_t max_points) : max_points_(max_points) {
  if (max_points > kMaxPoints) throw std::invalid_argument("Hull3dScratch: max_points too large");
  vertices_.resize(max_points);
  edges_.resize(edge_capacity(max_points));
  faces_.resize(face_capacity(max_points));
  horizon_.resize(3 * max_points + 8);
  // Two ints per search frame, or sort order plus 2D chain (2n + 2), or one degree per point.
  stack_.resize(std::max(2 * face_capacity(max_points), 2 * max_points + 2));
  new_faces_.resize(3 * max_points + 8);
  unclaimed_.resize(max_points + 1);
  visible_.resize(face_capacity(max_points));
  near_.resize(max_points + 8);
  planes_.resize(4 * face_capacity(max_points));
}

namespace detail {

class Hull3dBuilder {
 public:
  Hull3dBuilder(Hull3dScratch& s, std::span<const Vec3> pts)
      : in_(pts),
        n_(static_cast<std::int32_t>(pts.size())),
        V_(s.vertices_.data()),
        E_(s.edges_.data()),
        F_(s.faces_.data()),
        H_(s.horizon_.data()),
        stack_(s.stack_.data()),
        new_faces_(s.new_faces_.data()),
        unclaimed_(s.unclaimed_.data()),
        visible_(s.visible_.data()),
        near_(s.near_.data()),
        planes_(s.planes_.data()),
        edge_cap_(static_cast<std::int32_t>(s.edges_.size())),
        face_cap_(static_cast<std::int32_t>(s.faces_.size())),
        horizon_cap_(static_cast<std::int32_t>(s.horizon_.size())),
        stack_cap_(static_cast<std::int32_t>(s.stack_.size())),
        new_faces_cap_(static_cast<std::int32_t>(s.new_faces_.size())),
        near_cap_(static_cast<std::int32_t>(s.near_.size())) {}

  HullStatus run(double tol, Polytope& out);

 private:
  enum Mark : std::uint8_t { kFree = 0, kLive = 1, kNonConvex = 2, kDeleted = 3 };
  enum class MergeRule { kWrtLargerFace, kNonConvex };

  // --- mesh primitives -------------------------------------------------------------------
  std::int32_t tail(std::int32_t e) const { return E_[E_[e].prev].head; }
  std::int32_t opp_face(std::int32_t e) const { return E_[E_[e].twin].face; }
  double dist(std::int32_t f, const Vec3& p) const { return F_[f].normal.dot(p) - F_[f].offset; }
  // Distance of the centroid of the face across e above the plane of e's face.
  double opp_centroid_dist(std::int32_t e) const {
    return dist(E_[e].face, F_[opp_face(e)].centroid);
  }
  void link_twins(std::int32_t a, std::int32_t b) {
    E_[a].twin = b;
    E_[b].twin = a;
  }
  void fail() { ok_ = false; }

  std::int32_t alloc_edge();
  void free_edge(std::int32_t e);
  std::int32_t alloc_face();
  void free_face(std::int32_t f);
  std::int32_t make_triangle(std::int32_t a, std::int32_t b, std::int32_t c);
  void compute_face(std::int32_t f);

  // --- outside sets ------------------------------------------------------------------------
  void add_point_to_face(std::int32_t v, std::int32_t f);
  void unlink_point(std::int32_t v);
  void remove_point_from_face(std::int32_t v, std::int32_t f);
  void move_points_to_unclaimed(std::int32_t f);
  void assign_or_drop(std::int32_t v, std::int32_t best_f, double best_d);
  bool above_face_polygon(std::int32_t f, const Vec3& p) const;
  void add_near(std::int32_t v) {
    if (n_near_ < near_cap_)
      near_[n_near_++] = v;
    else
      fail();
  }

  // --- quickhull steps -------------------------------------------------------------------
  bool build_simplex(std::int32_t v[4]);
  std::int32_t next_eye();
  void reclaim_points(std::int32_t f);
  void add_point(std::int32_t eye);
  bool visit_edge(std::int32_t e, const Vec3& eye);
  void compute_horizon(std::int32_t f0, const Vec3& eye);
  void add_new_faces(std::int32_t eye);
  bool merge_step(std::int32_t f, MergeRule rule);
  void merge_faces(std::int32_t f, std::int32_t e);
  void remove_redundant_vertices(std::int32_t f);
  void remove_redundant_vertex(std::int32_t f, std::int32_t x, std::int32_t y);
  void resolve_unclaimed();
  void final_merge_pass();
  bool mesh_is_valid() const;

  // --- output ------------------------------------------------------------------------------
  HullStatus write_hull(Polytope& out);
  HullStatus write_point(Polytope& out);
  HullStatus write_segment(const Vec3& dir, Polytope& out);
  HullStatus write_polygon(const Vec3& normal, const Vec3& u, Polytope& out);
  HullStatus write_bounds(Polytope& out);
  HullStatus write_flat(const std::int32_t simplex[4], bool fallback, Polytope& out);

  std::span<const Vec3> in_;
  std::int32_t n_;
  HullVertex* V_;
  HullEdge* E_;
  HullFace* F_;
  HullHorizonEdge* H_;
  std::int32_t* stack_;
  std::int32_t* new_faces_;
  std::int32_t* unclaimed_;
  std::int32_t* visible_;
  std::int32_t* near_;
  double* planes_;
  std::int32_t edge_cap_, face_cap_, horizon_cap_, stack_cap_, new_faces_cap_, near_cap_;

  double tol_ = 0.0;
  Aabb bounds_;
  std::int32_t edge_top_ = 0, edge_free_ = -1;
  std::int32_t face_top_ = 0, face_free_ = -1;
  std::int32_t claimed_head_ = -1, claimed_tail_ = -1;
  std::int32_t n_horizon_ = 0, n_new_ = 0, n_unclaimed_ = 0, n_visible_ = 0;
  std::int32_t n_near_ = 0;
  double line_dist_ = 0.0;   // largest distance of a point from the simplex's first edge
  double plane_dist_ = 0.0;  // largest distance of a point from the simplex's first face
  bool merged_ = false;      // any face merge: the mesh may be non-convex within tol
  bool ok_ = true;
};

// ---------------------------------------------------------------------------------------------
// Allocation from the fixed pools. Exhaustion cannot happen for a valid hull (the pools hold
// the Euler bounds); if it does, ok_ turns false and the caller falls back to the bounding box.

std::int32_t Hull3dBuilder::alloc_edge() {
  std::int32_t e;
  if (edge_free_ >= 0) {
    e = edge_free_;
    edge_free_ = E_[e].next;
  } else if (edge_top_ < edge_cap_) {
    e = edge_top_++;
  } else {
    fail();
    return -1;
  }
  E_[e] = HullEdge{};
  return e;
}

void Hull3dBuilder::free_edge(std::int32_t e) {
  E_[e].face = -1;
  E_[e].next = edge_free_;
  edge_free_ = e;
}

std::int32_t Hull3dBuilder::alloc_face() {
  std::int32_t f;
  if (face_free_ >= 0) {
    f = face_free_;
    face_free_ = F_[f].edge;
  } else if (face_top_ < face_cap_) {
    f = face_top_++;
  } else {
    fail();
    return -1;
  }
  F_[f] = HullFace{};
  F_[f].mark = kLive;
  return f;
}

void Hull3dBuilder::free_face(std::int32_t f) {
  F_[f].mark = kFree;
  F_[f].outside = -1;
  F_[f].edge = face_free_;
  face_free_ = f;
}

// Triangle a -> b -> c (counter-clockwise seen from outside). Edge k has head k.
std::int32_t Hull3dBuilder::make_triangle(std::int32_t a, std::int32_t b, std::int32_t c) {
  const std::int32_t f = alloc_face();
  const std::int32_t e0 = alloc_edge();
  const std::int32_t e1 = alloc_edge();
  const std::int32_t e2 = alloc_edge();
  if (!ok_) return -1;
  const std::int32_t heads[3] = {a, b, c};
  const std::int32_t es[3] = {e0, e1, e2};
  for (int k = 0; k < 3; ++k) {
    HullEdge& e = E_[es[k]];
    e.head = heads[k];
    e.face = f;
    e.next = es[(k + 1) % 3];
    e.prev = es[(k + 2) % 3];
  }
  F_[f].edge = e0;
  return f;
}

// Normal by the fan of cross products (exact area vector for a planar polygon), centroid as the
// vertex mean. A face without area gets a zero normal: it is then never visible and is merged
// into a neighbour at once (every point is "coplanar" with it).
void Hull3dBuilder::compute_face(std::int32_t f) {
  HullFace& face = F_[f];
  const std::int32_t e0 = face.edge;
  const Vec3& p0 = V_[E_[e0].head].p;
  Vec3 sum = p0;
  std::int32_t e1 = E_[e0].next;
  Vec3 d2 = V_[E_[e1].head].p - p0;
  sum += V_[E_[e1].head].p;
  Vec3 nrm = Vec3::Zero();
  std::int32_t count = 2;
  for (std::int32_t e = E_[e1].next; e != e0; e = E_[e].next) {
    const Vec3& q = V_[E_[e].head].p;
    const Vec3 d1 = d2;
    d2 = q - p0;
    nrm += d1.cross(d2);
    sum += q;
    if (++count > edge_cap_) {  // a broken loop: never spin forever
      fail();
      return;
    }
  }
  if (count < 3) fail();
  const double len = nrm.norm();
  face.area = 0.5 * len;
  face.normal = len > 0.0 ? Vec3(nrm / len) : Vec3::Zero();
  face.centroid = sum / static_cast<double>(count);
  face.offset = face.normal.dot(face.centroid);
}

// ---------------------------------------------------------------------------------------------
// Outside sets: one doubly linked list of all points still outside; each face's outside set is a
// contiguous run starting at face.outside (QuickHull3D's "claimed" list).

void Hull3dBuilder::add_point_to_face(std::int32_t v, std::int32_t f) {
  V_[v].face = f;
  const std::int32_t head = F_[f].outside;
  if (head < 0) {  // append at the tail
    V_[v].prev = claimed_tail_;
    V_[v].next = -1;
    if (claimed_tail_ >= 0)
      V_[claimed_tail_].next = v;
    else
      claimed_head_ = v;
    claimed_tail_ = v;
  } else {  // insert before the face's run
    V_[v].prev = V_[head].prev;
    V_[v].next = head;
    if (V_[head].prev >= 0)
      V_[V_[head].prev].next = v;
    else
      claimed_head_ = v;
    V_[head].prev = v;
  }
  F_[f].outside = v;
}

void Hull3dBuilder::unlink_point(std::int32_t v) {
  HullVertex& x = V_[v];
  if (x.prev >= 0)
    V_[x.prev].next = x.next;
  else
    claimed_head_ = x.next;
  if (x.next >= 0)
    V_[x.next].prev = x.prev;
  else
    claimed_tail_ = x.prev;
  x.prev = x.next = x.face = -1;
}

void Hull3dBuilder::remove_point_from_face(std::int32_t v, std::int32_t f) {
  if (F_[f].outside == v) {
    const std::int32_t nx = V_[v].next;
    F_[f].outside = (nx >= 0 && V_[nx].face == f) ? nx : -1;
  }
  unlink_point(v);
}

void Hull3dBuilder::move_points_to_unclaimed(std::int32_t f) {
  std::int32_t v = F_[f].outside;
  while (v >= 0 && V_[v].face == f) {
    const std::int32_t nx = V_[v].next;
    unlink_point(v);
    unclaimed_[n_unclaimed_++] = v;  // a point is in at most one set: fits n_ slots
    v = nx;
  }
  F_[f].outside = -1;
}

// A point at most tol above every face that could see it is not outside. It is within tol of
// the hull (so simply dropped) when it lies above the polygon of its best face. Otherwise (beyond
// a sharp edge, where planes within tol reach far out, or above the exact hull at all) it is
// kept as a "near" point: the output planes are raised to contain it (qhull's outer planes).
void Hull3dBuilder::assign_or_drop(std::int32_t v, std::int32_t best_f, double best_d) {
  // While no face was merged, every edge is convex by more than tol and the horizon faces
  // complete the candidates: a point at or below all candidate planes is inside the hull. After
  // merges the mesh is convex only within tol, and sharp edges turn plane distances into larger
  // lateral slack: keep every point of the band below the surface too.
  if (merged_ && best_d > -kNearBand * tol_) {
    if (best_d > tol_)
      add_point_to_face(v, best_f);
    else
      add_near(v);
    return;
  }
  if (best_f < 0) {
    add_near(v);
  } else if (best_d > tol_) {
    add_point_to_face(v, best_f);
  } else if (best_d > 0.0 && !above_face_polygon(best_f, V_[v].p)) {
    add_near(v);
  }
}

bool Hull3dBuilder::above_face_polygon(std::int32_t f, const Vec3& p) const {
  const Vec3& n = F_[f].normal;
  const std::int32_t start = F_[f].edge;
  std::int32_t e = start;
  do {
    const Vec3& a = V_[tail(e)].p;
    const Vec3& b = V_[E_[e].head].p;
    if (n.cross(b - a).dot(p - a) < 0.0) return false;  // n x edge points into the polygon
    e = E_[e].next;
  } while (e != start);
  return true;
}

// ---------------------------------------------------------------------------------------------

// Initial tetrahedron from extreme points: the widest axis gives v0, v1; v2 is farthest from
// their line, v3 farthest from the plane. Returns false for flat input (then v[] says which:
// v[1] < 0 a point, v[2] < 0 collinear, v[3] < 0 planar).
bool Hull3dBuilder::build_simplex(std::int32_t v[4]) {
  std::int32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (std::int32_t i = 1; i < n_; ++i) {
    for (int a = 0; a < 3; ++a) {
      if (V_[i].p[a] < V_[lo[a]].p[a]) lo[a] = i;
      if (V_[i].p[a] > V_[hi[a]].p[a]) hi[a] = i;
    }
  }
  int axis = 0;
  double extent = -1.0;
  for (int a = 0; a < 3; ++a) {
    const double d = V_[hi[a]].p[a] - V_[lo[a]].p[a];
    if (d > extent) {
      extent = d;
      axis = a;
    }
  }
  v[0] = hi[axis];
  v[1] = v[2] = v[3] = -1;
  if (extent <= tol_) return false;
  v[1] = lo[axis];

  const Vec3 p0 = V_[v[0]].p;
  const Vec3 u = (V_[v[1]].p - p0).normalized();
  double best = 0.0;
  Vec3 nrm = Vec3::Zero();
  for (std::int32_t i = 0; i < n_; ++i) {
    const Vec3 c = u.cross(V_[i].p - p0);
    const double d2 = c.squaredNorm();
    if (d2 > best) {
      best = d2;
      v[2] = i;
      nrm = c;
    }
  }
  line_dist_ = std::sqrt(best);
  if (v[2] < 0 || line_dist_ <= tol_) {
    v[2] = -1;
    return false;
  }
  // Re-orthogonalise against u: v2 may lie almost on the line.
  nrm.normalize();
  nrm -= u * nrm.dot(u);
  nrm.normalize();
  const double d0 = nrm.dot(p0);
  best = 0.0;
  for (std::int32_t i = 0; i < n_; ++i) {
    const double d = std::abs(nrm.dot(V_[i].p) - d0);
    if (d > best) {
      best = d;
      v[3] = i;
    }
  }
  plane_dist_ = best;
  if (v[3] < 0 || plane_dist_ <= tol_) {
    v[3] = -1;
    return false;
  }

  // Four outward triangles. The orientation comes from one robust sign (v3 is more than tol off
  // the plane of v0 v1 v2), so the faces are consistent even when the tetrahedron is a sliver.
  const bool below = nrm.dot(V_[v[3]].p) - d0 < 0.0;
  static constexpr int kBelow[4][3] = {{0, 1, 2}, {3, 1, 0}, {3, 2, 1}, {3, 0, 2}};
  static constexpr int kAbove[4][3] = {{0, 2, 1}, {3, 0, 1}, {3, 1, 2}, {3, 2, 0}};
  std::int32_t faces[4];
  for (int k = 0; k < 4; ++k) {
    const int* t = below ? kBelow[k] : kAbove[k];
    faces[k] = make_triangle(v[t[0]], v[t[1]], v[t[2]]);
    if (!ok_) return true;
  }
  // Twins by matching end points (12 half-edges).
  for (int i = 0; i < 4; ++i) {
    for (std::int32_t e = F_[faces[i]].edge, k = 0; k < 3; ++k, e = E_[e].next) {
      for (int j = 0; j < 4; ++j) {
        if (j == i) continue;
        for (std::int32_t g = F_[faces[j]].edge, m = 0; m < 3; ++m, g = E_[g].next) {
          if (E_[g].head == tail(e) && tail(g) == E_[e].head) E_[e].twin = g;
        }
      }
      if (E_[e].twin < 0) fail();
    }
  }
  if (!ok_) return true;
  for (int i = 0; i < 4; ++i)
    compute_face(faces[i]);

  // Each remaining point goes to the face it is farthest outside of (by more than tol).
  for (std::int32_t i = 0; i < n_; ++i) {
    if (i == v[0] || i == v[1] || i == v[2] || i == v[3]) continue;
    double best_d = -std::numeric_limits<double>::infinity();
    std::int32_t best_f = -1;
    for (int k = 0; k < 4; ++k) {
      const double d = dist(faces[k], V_[i].p);
      if (d > best_d) {
        best_d = d;
        best_f = faces[k];
      }
    }
    assign_or_drop(i, best_f, best_d);
  }
  return true;
}

// The farthest point of the first face that still has an outside set.
std::int32_t Hull3dBuilder::next_eye() {
  while (claimed_head_ >= 0) {
    const std::int32_t f = V_[claimed_head_].face;
    std::int32_t eye = -1;
    double best = -std::numeric_limits<double>::infinity();
    for (std::int32_t v = F_[f].outside; v >= 0 && V_[v].face == f; v = V_[v].next) {
      const double d = dist(f, V_[v].p);
      if (d > best) {
        best = d;
        eye = v;
      }
    }
    if (best > tol_) return eye;
    reclaim_points(f);
  }
  return -1;
}

// f's plane moved (it lost a vertex in a neighbour's merge) and none of its points is outside
// it any more: give them to any face they are outside of, or drop them as inside. Rare.
void Hull3dBuilder::reclaim_points(std::int32_t f) {
  n_unclaimed_ = 0;
  move_points_to_unclaimed(f);
  for (std::int32_t i = 0; i < n_unclaimed_; ++i) {
    const std::int32_t v = unclaimed_[i];
    double best_d = -std::numeric_limits<double>::infinity();
    std::int32_t best_f = -1;
    for (std::int32_t g = 0; g < face_top_; ++g) {
      if (F_[g].mark != kLive) continue;
      const double d = dist(g, V_[v].p);
      if (d > best_d) {
        best_d = d;
        best_f = g;
      }
    }
    assign_or_drop(v, best_f, best_d);
  }
  n_unclaimed_ = 0;
}

// Crossing edge e of a visible face: the face beyond is visible (returns true: search it) or e
// is a horizon edge.
bool Hull3dBuilder::visit_edge(std::int32_t e, const Vec3& eye) {
  const std::int32_t g = opp_face(e);
  if (F_[g].mark != kLive) return false;  // already found visible
  if (dist(g, eye) > tol_) {
    F_[g].mark = kDeleted;
    move_points_to_unclaimed(g);
    visible_[n_visible_++] = g;
    return true;
  }
  if (n_horizon_ >= horizon_cap_) {
    fail();
    return false;
  }
  // A hull vertex is in no outside list (next == -1); -2 marks it as on the horizon. Meeting a
  // marked vertex again means the visible region is not a disc: the cone would not be a manifold.
  const std::int32_t h = E_[e].head;
  if (V_[h].next != -1) {
    fail();
    return false;
  }
  V_[h].next = -2;
  H_[n_horizon_++] = {tail(e), h, E_[e].twin};
  return false;
}

// Depth-first search over the faces visible from eye (QuickHull3D's recursive calculateHorizon,
// here with an explicit stack). The horizon comes out as a closed loop in counter-clockwise
// order: head of each edge = tail of the next.
void Hull3dBuilder::compute_horizon(std::int32_t f0, const Vec3& eye) {
  F_[f0].mark = kDeleted;
  move_points_to_unclaimed(f0);
  visible_[n_visible_++] = f0;
  const std::int32_t start = F_[f0].edge;
  std::int32_t e = start;
  do {
    if (visit_edge(e, eye)) {
      // Search the face beyond e: its edges after the crossing edge, back to it.
      std::int32_t sp = 0;
      const std::int32_t t = E_[e].twin;
      stack_[sp++] = E_[t].next;
      stack_[sp++] = t;
      while (sp > 0 && ok_) {
        const std::int32_t cur = stack_[sp - 2];
        const std::int32_t stop = stack_[sp - 1];
        if (cur == stop) {
          sp -= 2;
          continue;
        }
        stack_[sp - 2] = E_[cur].next;
        if (visit_edge(cur, eye)) {
          if (sp + 2 > stack_cap_) {
            fail();
            return;
          }
          const std::int32_t tt = E_[cur].twin;
          stack_[sp++] = E_[tt].next;
          stack_[sp++] = tt;
        }
      }
    }
    e = E_[e].next;
  } while (e != start && ok_);
}

// One triangle per horizon edge, from the eye; the side edges of consecutive triangles are
// twins.
void Hull3dBuilder::add_new_faces(std::int32_t eye) {
  n_new_ = 0;
  if (n_horizon_ < 3 || n_horizon_ > new_faces_cap_) {
    fail();
    return;
  }
  std::int32_t first_side = -1, prev_side = -1;
  for (std::int32_t i = 0; i < n_horizon_; ++i) {
    const HullHorizonEdge& h = H_[i];
    const HullHorizonEdge& hp = H_[(i + n_horizon_ - 1) % n_horizon_];
    if (hp.head != h.tail) {  // visible region not a disc: topology would break
      fail();
      return;
    }
    const std::int32_t f = make_triangle(eye, h.tail, h.head);
    if (!ok_) return;
    const std::int32_t e0 = F_[f].edge;   // h.head -> eye
    const std::int32_t e1 = E_[e0].next;  // eye -> h.tail
    const std::int32_t e2 = E_[e1].next;  // h.tail -> h.head
    link_twins(e2, h.twin);
    if (prev_side >= 0)
      link_twins(e1, prev_side);
    else
      first_side = e1;
    prev_side = e0;
    new_faces_[n_new_++] = f;
  }
  link_twins(first_side, prev_side);
  for (std::int32_t i = 0; i < n_new_; ++i)
    compute_face(new_faces_[i]);
}

// QuickHull3D's doAdjacentMerge. kWrtLargerFace merges f with a neighbour whose centroid test
// against the larger of the two says coplanar/concave; a pair that is concave only with respect
// to the smaller face is left for the kNonConvex pass. Returns true after a merge.
bool Hull3dBuilder::merge_step(std::int32_t f, MergeRule rule) {
  const std::int32_t start = F_[f].edge;
  std::int32_t e = start;
  bool convex = true;
  std::int32_t guard = 0;
  do {
    const std::int32_t g = opp_face(e);
    if (g == f) {
      fail();
      return false;
    }
    bool merge = false;
    if (rule == MergeRule::kNonConvex) {
      merge = opp_centroid_dist(e) > -tol_ || opp_centroid_dist(E_[e].twin) > -tol_;
    } else if (F_[f].area > F_[g].area) {
      if (opp_centroid_dist(e) > -tol_)
        merge = true;
      else if (opp_centroid_dist(E_[e].twin) > -tol_)
        convex = false;
    } else {
      if (opp_centroid_dist(E_[e].twin) > -tol_)
        merge = true;
      else if (opp_centroid_dist(e) > -tol_)
        convex = false;
    }
    if (merge) {
      merge_faces(f, e);
      return ok_;
    }
    e = E_[e].next;
    if (++guard > edge_cap_) {
      fail();
      return false;
    }
  } while (e != start);
  if (!convex) F_[f].mark = kNonConvex;
  return false;
}

// f absorbs the face g across edge e: the shared chain of edges is removed and g's other edges
// join f's loop. g's outside points are re-distributed among the new faces.
void Hull3dBuilder::merge_faces(std::int32_t f, std::int32_t e) {
  const std::int32_t g = opp_face(e);
  std::int32_t a_first = e, a_last = e;
  std::int32_t guard = 0;
  while (opp_face(E_[a_first].prev) == g) {
    a_first = E_[a_first].prev;
    if (a_first == e || ++guard > edge_cap_) {  // f entirely bounded by g
      fail();
      return;
    }
  }
  while (opp_face(E_[a_last].next) == g) {
    a_last = E_[a_last].next;
    if (a_last == a_first || ++guard > edge_cap_) {
      fail();
      return;
    }
  }
  const std::int32_t g_first = E_[a_last].twin;
  const std::int32_t g_last = E_[a_first].twin;
  // The twins must form one contiguous chain of g too (else g touches f twice).
  for (std::int32_t x = a_last, y = g_first; x != a_first;) {
    x = E_[x].prev;
    y = E_[y].next;
    if (E_[x].twin != y) {
      fail();
      return;
    }
  }
  const std::int32_t f_before = E_[a_first].prev, f_after = E_[a_last].next;
  const std::int32_t g_before = E_[g_first].prev, g_after = E_[g_last].next;
  if (g_after == g_first) {  // g has no edge of its own
    fail();
    return;
  }
  move_points_to_unclaimed(g);
  guard = 0;
  for (std::int32_t x = g_after; x != g_first; x = E_[x].next) {
    E_[x].face = f;
    if (++guard > edge_cap_) {
      fail();
      return;
    }
  }
  merged_ = true;
  for (std::int32_t x = a_first;;) {  // free the shared chain on both sides
    const std::int32_t nx = E_[x].next;
    const bool last = x == a_last;
    if (!last) add_near(E_[x].head);  // inner chain vertex leaves the mesh
    free_edge(E_[x].twin);
    free_edge(x);
    if (last) break;
    x = nx;
  }
  E_[f_before].next = g_after;
  E_[g_after].prev = f_before;
  E_[g_before].next = f_after;
  E_[f_after].prev = g_before;
  F_[f].edge = f_after;
  free_face(g);
  remove_redundant_vertices(f);
  if (ok_) compute_face(f);
}

// A vertex of f whose incoming and outgoing edges border the same face h has only two faces
// left: it lies on the edge between f and h and is removed (QuickHull3D's connectHalfEdges).
void Hull3dBuilder::remove_redundant_vertices(std::int32_t f) {
  std::int32_t guard = 0;
  bool changed = true;
  while (changed && ok_) {
    changed = false;
    const std::int32_t start = F_[f].edge;
    std::int32_t x = start;
    do {
      const std::int32_t y = E_[x].next;
      if (opp_face(x) == opp_face(y)) {
        remove_redundant_vertex(f, x, y);
        changed = true;
        break;
      }
      x = y;
      if (++guard > edge_cap_) fail();
    } while (x != start && ok_);
  }
}

void Hull3dBuilder::remove_redundant_vertex(std::int32_t f, std::int32_t x, std::int32_t y) {
  const std::int32_t h = opp_face(x);
  const std::int32_t tx = E_[x].twin, ty = E_[y].twin;
  if (E_[ty].next != tx || h == f) {  // h would touch the vertex twice: not a manifold
    fail();
    return;
  }
  const std::int32_t z = E_[tx].next;
  const bool triangle = E_[z].next == ty;
  merged_ = true;
  add_near(E_[x].head);  // leaves the mesh; the new planes must still contain it
  // In f: y now starts where x started.
  const std::int32_t xp = E_[x].prev;
  E_[y].prev = xp;
  E_[xp].next = y;
  if (F_[f].edge == x) F_[f].edge = y;
  if (triangle) {  // h collapses to the edge y: y's new twin is the edge beyond z
    const std::int32_t zt = E_[z].twin;
    if (E_[zt].face == f) {
      fail();
      return;
    }
    link_twins(y, zt);
    move_points_to_unclaimed(h);
    free_edge(z);
    free_edge(tx);
    free_edge(ty);
    free_face(h);
  } else {  // h loses the vertex too: tx now starts where ty started
    const std::int32_t tp = E_[ty].prev;
    E_[tx].prev = tp;
    E_[tp].next = tx;
    if (F_[h].edge == ty) F_[h].edge = tx;
    link_twins(y, tx);
    free_edge(ty);
    compute_face(h);
  }
  free_edge(x);
}

// Points of the deleted and merged faces go to the new or horizon face they are farthest outside
// of; those inside all of them (within tol) are inside the hull and dropped. The horizon faces
// matter: a point above a visible face can be outside the new hull only through an old face, and
// the faces it sees form a connected set, so one of them borders the horizon (qhull's
// qh_findbestnew searches the horizon for the same reason).
void Hull3dBuilder::resolve_unclaimed() {
  const double far = 1000.0 * tol_;
  for (std::int32_t i = 0; i < n_unclaimed_; ++i) {
    const std::int32_t v = unclaimed_[i];
    if (V_[v].face >= 0) continue;
    double best_d = -std::numeric_limits<double>::infinity();
    std::int32_t best_f = -1;
    for (std::int32_t k = 0; k < n_new_ + n_visible_; ++k) {
      const std::int32_t f = k < n_new_ ? new_faces_[k] : visible_[k - n_new_];
      if (F_[f].mark != kLive) continue;
      const double d = dist(f, V_[v].p);
      if (d > best_d) {
        best_d = d;
        best_f = f;
        if (d > far) break;  // clearly outside: good enough (QuickHull3D does the same)
      }
    }
    assign_or_drop(v, best_f, best_d);
  }
  n_unclaimed_ = 0;
}

void Hull3dBuilder::add_point(std::int32_t eye) {
  n_horizon_ = n_unclaimed_ = n_visible_ = 0;
  const std::int32_t f0 = V_[eye].face;
  remove_point_from_face(eye, f0);
  const Vec3 p = V_[eye].p;
  compute_horizon(f0, p);
  if (!ok_) return;
  // The visible faces are replaced by the cone from the eye: free them before building it, so
  // that the pools never hold more than one hull.
  for (std::int32_t i = 0; i < n_visible_; ++i) {
    const std::int32_t f = visible_[i];
    const std::int32_t start = F_[f].edge;
    std::int32_t e = start, guard = 0;
    do {
      const std::int32_t nx = E_[e].next;
      // A vertex off the horizon leaves the mesh (-3: counted once). Inside the new hull when
      // the mesh is exactly convex; after merges it may stick out by up to the tolerance.
      const std::int32_t h = E_[e].head;
      if (merged_ && V_[h].next == -1) {
        V_[h].next = -3;
        add_near(h);
      }
      free_edge(e);
      e = nx;
      if (++guard > edge_cap_) {
        fail();
        return;
      }
    } while (e != start);
    free_face(f);
  }
  // visible_ now lists the faces beyond the horizon instead (for resolve_unclaimed).
  n_visible_ = 0;
  for (std::int32_t i = 0; i < n_horizon_; ++i) {
    V_[H_[i].head].next = -1;
    const std::int32_t g = E_[H_[i].twin].face;
    if (n_visible_ == 0 || visible_[n_visible_ - 1] != g) visible_[n_visible_++] = g;
  }
  add_new_faces(eye);
  if (!ok_) return;
  for (std::int32_t i = 0; i < n_new_ && ok_; ++i) {
    const std::int32_t f = new_faces_[i];
    if (F_[f].mark != kLive) continue;
    while (ok_ && merge_step(f, MergeRule::kWrtLargerFace)) {
    }
  }
  for (std::int32_t i = 0; i < n_new_ && ok_; ++i) {
    const std::int32_t f = new_faces_[i];
    if (F_[f].mark != kNonConvex) continue;
    F_[f].mark = kLive;
    while (ok_ && merge_step(f, MergeRule::kNonConvex)) {
    }
  }
  if (ok_) resolve_unclaimed();
}

// Merges that changed a face's plane can leave an older neighbour pair coplanar or concave within
// tol: one last pass makes every edge strictly convex, so each geometric face is one face.
void Hull3dBuilder::final_merge_pass() {
  for (std::int32_t f = 0; f < face_top_ && ok_; ++f) {
    if (F_[f].mark != kLive) continue;
    while (ok_ && F_[f].mark == kLive && merge_step(f, MergeRule::kNonConvex)) {
    }
  }
}

bool Hull3dBuilder::mesh_is_valid() const {
  for (std::int32_t f = 0; f < face_top_; ++f) {
    if (F_[f].mark == kFree) continue;
    if (F_[f].mark != kLive) return false;
    auto edge_ok = [this](std::int32_t i) { return i >= 0 && i < edge_top_; };
    const std::int32_t start = F_[f].edge;
    if (!edge_ok(start)) return false;
    std::int32_t e = start, count = 0;
    do {
      const HullEdge& x = E_[e];
      if (x.face != f || !edge_ok(x.next) || !edge_ok(x.prev) || !edge_ok(x.twin) ||
          E_[x.next].prev != e || E_[x.twin].twin != e || E_[x.twin].face < 0 ||
          F_[E_[x.twin].face].mark != kLive || E_[x.twin].head != E_[x.prev].head ||
          ++count > edge_cap_) {
        return false;
      }
      e = x.next;
    } while (e != start);
    if (count < 3) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Output

HullStatus Hull3dBuilder::write_bounds(Polytope& out) {
  if (!out.set_aabb(bounds_)) out.clear();
  return HullStatus::kOverflow;
}

// Vertices: mesh vertices with at least three faces (merging removes those with two, which lie
// inside an edge; the degree test keeps that promise even so).
// Planes: one per face, offset raised to its highest vertex, then to every near point and (after
// merges, which allow non-convexity within tol) every mesh vertex: so the planes contain all input
// points exactly, except points dropped within tol above a face polygon.
HullStatus Hull3dBuilder::write_hull(Polytope& out) {
  std::int32_t* degree = stack_;
  std::int32_t* faces = stack_ + n_;
  std::fill(degree, degree + n_, 0);
  std::int32_t n_faces = 0;
  for (std::int32_t f = 0; f < face_top_; ++f) {
    if (F_[f].mark != kLive) continue;
    HullFace& face = F_[f];
    double offset = -std::numeric_limits<double>::infinity();
    const std::int32_t start = face.edge;
    std::int32_t e = start;
    do {
      ++degree[E_[e].head];
      offset = std::max(offset, face.normal.dot(in_[E_[e].head]));  // world coordinates
      e = E_[e].next;
    } while (e != start);
    face.offset = offset;
    if (face.normal.squaredNorm() > 0.0) faces[n_faces++] = f;
  }
  // Planes as structure of arrays: the containment loop below vectorises.
  double* nx = planes_;
  double* ny = nx + n_faces;
  double* nz = ny + n_faces;
  double* off = nz + n_faces;
  for (std::int32_t k = 0; k < n_faces; ++k) {
    const HullFace& face = F_[faces[k]];
    nx[k] = face.normal.x();
    ny[k] = face.normal.y();
    nz[k] = face.normal.z();
    off[k] = face.offset;
  }
  auto contain = [&](std::int32_t i) {
    const double px = in_[i].x(), py = in_[i].y(), pz = in_[i].z();
    for (std::int32_t k = 0; k < n_faces; ++k) {
      const double d = nx[k] * px + ny[k] * py + nz[k] * pz;
      off[k] = off[k] < d ? d : off[k];
    }
  };
  for (std::int32_t k = 0; k < n_near_; ++k)
    contain(near_[k]);
  std::size_t n_verts = 0;
  for (std::int32_t i = 0; i < n_; ++i) {
    if (degree[i] >= 3) ++n_verts;
    if (merged_ && degree[i] > 0) contain(i);
  }
  const std::size_t nf = static_cast<std::size_t>(n_faces);
  if (n_verts < 4 || nf < 4) {  // collapsed: not a solid (run() falls back to a flat shape)
    out.clear();
    return HullStatus::kOverflow;
  }
  if (n_verts > out.vertex_capacity() || nf > out.plane_capacity()) return write_bounds(out);
  out.clear();
  for (std::int32_t i = 0; i < n_; ++i) {
    if (degree[i] >= 3) out.push_vertex(in_[i]);
  }
  for (std::int32_t k = 0; k < n_faces; ++k)
    out.push_plane({F_[faces[k]].normal, off[k]});
  return HullStatus::kOk;
}

// Coincident points: one of them, inside the points' bounding box (zero-size for duplicates).
HullStatus Hull3dBuilder::write_point(Polytope& out) {
  if (out.vertex_capacity() < 1 || out.plane_capacity() < 6) return write_bounds(out);
  out.clear();
  out.push_vertex(in_[0]);
  for (int a = 0; a < 3; ++a) {
    Vec3 nrm = Vec3::Zero();
    nrm[a] = 1.0;
    out.push_plane({nrm, bounds_.max[a]});
    out.push_plane({-nrm, -bounds_.min[a]});
  }
  return HullStatus::kDegenerate;
}

// Collinear points: the two end points along dir, and six planes (two end caps, two thin slabs)
// whose offsets are maxima over all points, so every input point is inside.
HullStatus Hull3dBuilder::write_segment(const Vec3& dir, Polytope& out) {
  if (out.vertex_capacity() < 2 || out.plane_capacity() < 6) return write_bounds(out);
  const Vec3 e1 = dir.unitOrthogonal();
  const Vec3 e2 = dir.cross(e1).normalized();
  const Vec3 normals[6] = {dir, -dir, e1, -e1, e2, -e2};
  double offsets[6];
  std::fill(offsets, offsets + 6, -std::numeric_limits<double>::infinity());
  std::int32_t lo = 0, hi = 0;
  for (std::int32_t i = 0; i < n_; ++i) {
    for (int k = 0; k < 6; ++k) {
      const double d = normals[k].dot(in_[i]);
      if (d > offsets[k]) {
        offsets[k] = d;
        if (k == 0) hi = i;
        if (k == 1) lo = i;
      }
    }
  }
  out.clear();
  out.push_vertex(in_[lo]);
  out.push_vertex(in_[hi]);
  for (int k = 0; k < 6; ++k)
    out.push_plane({normals[k], offsets[k]});
  return HullStatus::kDegenerate;
}

// Coplanar points: Andrew's monotone chain in the plane's (u, w) coordinates, counter-clockwise
// around normal; a point within tol of the chord of its neighbours is not a corner. Planes: the
// two faces of a zero-thickness slab (offsets over all points) and one plane per edge.
HullStatus Hull3dBuilder::write_polygon(const Vec3& normal, const Vec3& u, Polytope& out) {
  const Vec3 w = normal.cross(u);
  for (std::int32_t i = 0; i < n_; ++i) {  // 2D coordinates replace the 3D ones from here on
    const Vec3 p = V_[i].p;
    V_[i].p = Vec3(u.dot(p), w.dot(p), 0.0);
  }
  std::int32_t* order = stack_;
  std::int32_t* chain = stack_ + n_;
  for (std::int32_t i = 0; i < n_; ++i)
    order[i] = i;
  std::sort(order, order + n_, [this](std::int32_t a, std::int32_t b) {
    const Vec3& pa = V_[a].p;
    const Vec3& pb = V_[b].p;
    return pa.x() < pb.x() || (pa.x() == pb.x() && pa.y() < pb.y());
  });
  // Keep a when b is left of o->a by more than tol (distance of a from chord o-b).
  auto left_turn = [this](std::int32_t o, std::int32_t a, std::int32_t b) {
    const Vec3& po = V_[o].p;
    const double ax = V_[a].p.x() - po.x(), ay = V_[a].p.y() - po.y();
    const double bx = V_[b].p.x() - po.x(), by = V_[b].p.y() - po.y();
    return ax * by - ay * bx > tol_ * std::hypot(bx, by);
  };
  std::int32_t k = 0;
  for (std::int32_t i = 0; i < n_; ++i) {
    while (k >= 2 && !left_turn(chain[k - 2], chain[k - 1], order[i]))
      --k;
    chain[k++] = order[i];
  }
  for (std::int32_t i = n_ - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && !left_turn(chain[k - 2], chain[k - 1], order[i]))
      --k;
    chain[k++] = order[i];
  }
  const std::int32_t corners = k - 1;  // the last entry repeats the first
  if (corners < 3) return write_segment((in_[chain[1]] - in_[chain[0]]).normalized(), out);
  const std::size_t nc = static_cast<std::size_t>(corners);
  if (out.vertex_capacity() < nc || out.plane_capacity() < nc + 2) return write_bounds(out);
  double top = -std::numeric_limits<double>::infinity(), bottom = top;
  for (std::int32_t i = 0; i < n_; ++i) {
    top = std::max(top, normal.dot(in_[i]));
    bottom = std::max(bottom, -normal.dot(in_[i]));
  }
  out.clear();
  out.push_plane({normal, top});
  out.push_plane({-normal, bottom});
  for (std::int32_t i = 0; i < corners; ++i) {
    const Vec3& a = in_[chain[i]];
    const Vec3& b = in_[chain[i + 1]];
    out.push_vertex(a);
    const Vec3 m = (b - a).cross(normal).normalized();  // outward for counter-clockwise order
    out.push_plane({m, std::max(m.dot(a), m.dot(b))});
  }
  return HullStatus::kDegenerate;
}

HullStatus Hull3dBuilder::run(double tol, Polytope& out) {
  // Bounds, finiteness and the rounding scale in one pass.
  Vec3 abs_max = Vec3::Zero();
  for (const Vec3& p : in_) {
    if (!p.allFinite()) {
      out.clear();
      return HullStatus::kInvalidInput;
    }
    bounds_.extend(p);
    abs_max = abs_max.cwiseMax(p.cwiseAbs());
  }
  const double rounding = 3.0 * DBL_EPSILON * abs_max.sum();
  tol_ = tol >= 0.0 ? std::max(tol, rounding) : rounding;  // NaN / negative tol: rounding only
  const Vec3 centre = bounds_.center();
  for (std::int32_t i = 0; i < n_; ++i)
    V_[i] = HullVertex{in_[i] - centre};

  std::int32_t simplex[4];
  if (!build_simplex(simplex)) return write_flat(simplex, false, out);
  std::int32_t guard = 0;
  for (std::int32_t eye = next_eye(); ok_ && eye >= 0; eye = next_eye()) {
    add_point(eye);
    if (++guard > n_) fail();  // each point is added at most once
  }
  if (ok_) final_merge_pass();
  if (ok_ && mesh_is_valid()) {
    const HullStatus st = write_hull(out);
    if (st != HullStatus::kOverflow || !out.empty()) return st;  // else: collapsed to flat
  }
  return write_flat(simplex, true, out);
}

// Flat input (the simplex found no fourth / third / second point beyond tol), or the fallback
// when the solid hull could not be built: a set this close to a plane or line (within
// kFlatFallback * tol) merges into a flat shape. The flat outputs' planes take their offsets from
// all points, so they enclose every point whatever its thickness; otherwise the bounding box.
HullStatus Hull3dBuilder::write_flat(const std::int32_t simplex[4], bool fallback, Polytope& out) {
  const double limit = fallback ? kFlatFallback * tol_ : -1.0;
  if (simplex[1] < 0) return write_point(out);
  const Vec3 u = (V_[simplex[1]].p - V_[simplex[0]].p).normalized();
  if (simplex[2] < 0 || line_dist_ <= limit) return write_segment(u, out);
  if (simplex[3] < 0 || plane_dist_ <= limit) {
    Vec3 nrm = u.cross(V_[simplex[2]].p - V_[simplex[0]].p);
    nrm = (nrm - u * nrm.dot(u)).normalized();
    return write_polygon(nrm, u, out);
  }
  return write_bounds(out);
}

}  // namespace detail

HullStatus hull3d(std::span<const Vec3> points, Hull3dScratch& scratch, Polytope& out, double tol) {
  if (points.empty()) {
    out.clear();
    return HullStatus::kEmpty;
  }
  if (points.size() > scratch.max_points()) {
    Aabb b;
    for (const Vec3& p : points) {
      if (!p.allFinite()) {
        out.clear();
        return HullStatus::kInvalidInput;
      }
      b.extend(p);
    }
    if (!out.set_aabb(b)) out.clear();
    return HullStatus::kOverflow;
  }
  detail::Hull3dBuilder builder(scratch, points);
  return builder.run(tol, out);
}

}  // namespace vigil::geo
