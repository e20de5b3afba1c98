#include "shared/geometry/distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "shared/geometry/support.hpp"

namespace vigil::geo {
namespace {

using detail::core_support;
using detail::CoreShape;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Converged when the upper bound |v| and the lower bound differ by this fraction of the scale
// (largest support point coordinate magnitude): far above round-off, far below any physical use.
constexpr double kRelTol = 1e-12;
// When progress stalls at round-off (repeated support point, |v| not decreasing) the result is
// still accepted as converged if the gap is within this fraction of the scale.
constexpr double kStallRelTol = 1e-9;
// Simplices flatter than this (relative to coordinate magnitude) are degenerate: their signed
// volume / area is noise, so their faces / edges are searched instead.
constexpr double kFlatRel = 1e-12;
// libccd GJK intersection: iteration cap (its default is unbounded).
constexpr unsigned long kCcdMaxIterations = 100;

double sq(double x) {
  return x * x;
}

// Closest point to the origin of a sub-simplex: indices into the simplex (ascending) and
// barycentric weights. n == 4 means the origin is inside the tetrahedron.
struct Closest {
  std::array<int, 4> idx{};
  std::array<double, 4> lambda{};
  int n = 0;
  Vec3 v = Vec3::Zero();
  double vv = std::numeric_limits<double>::infinity();
};

void keep_best(Closest& best, const Closest& c) {
  if (c.vv < best.vv) best = c;
}

bool same_sign(double a, double b) {
  return (a > 0.0 && b > 0.0) || (a < 0.0 && b < 0.0);
}

Closest on_vertex(const Vec3* s, int i) {
  Closest c;
  c.n = 1;
  c.idx[0] = i;
  c.lambda[0] = 1.0;
  c.v = s[i];
  c.vv = c.v.squaredNorm();
  return c;
}

Closest on_segment(const Vec3* s, int i, int j) {
  const Vec3& p = s[i];
  const Vec3 t = s[j] - p;
  const double tt = t.squaredNorm();
  const double u = tt > 0.0 ? -p.dot(t) / tt : 0.0;  // coincident points: either one
  if (!(u > 0.0)) return on_vertex(s, i);
  if (u >= 1.0) return on_vertex(s, j);
  Closest c;
  c.n = 2;
  c.idx = {i, j, 0, 0};
  c.lambda = {1.0 - u, u, 0.0, 0.0};
  c.v = p + u * t;
  c.vv = c.v.squaredNorm();
  return c;
}

// Signed-volumes S2D: barycentric coordinates of the origin's projection onto the triangle's
// plane, from signed areas in the axis-aligned plane where the triangle's shadow is largest.
Closest on_triangle(const Vec3* s, int i, int j, int k) {
  const Vec3& p1 = s[i];
  const Vec3& p2 = s[j];
  const Vec3& p3 = s[k];
  const Vec3 n = (p2 - p1).cross(p3 - p1);
  const double nn = n.squaredNorm();
  const double s2 = std::max({p1.squaredNorm(), p2.squaredNorm(), p3.squaredNorm()});
  const double e2 =
      std::max({(p2 - p1).squaredNorm(), (p3 - p1).squaredNorm(), (p3 - p2).squaredNorm()});
  Closest best;
  if (nn > sq(kFlatRel) * s2 * e2) {
    const Vec3 p0 = (p1.dot(n) / nn) * n;
    int ax = 0;
    n.cwiseAbs().maxCoeff(&ax);
    const int x = (ax + 1) % 3;
    const int y = (ax + 2) % 3;
    const auto area = [x, y](const Vec3& a, const Vec3& b, const Vec3& c) {
      return (b[x] - a[x]) * (c[y] - a[y]) - (b[y] - a[y]) * (c[x] - a[x]);
    };
    const double mu = n[ax];  // == area(p1, p2, p3)
    const double c1 = area(p0, p2, p3);
    const double c2 = area(p1, p0, p3);
    const double c3 = area(p1, p2, p0);
    const bool in1 = same_sign(mu, c1);
    const bool in2 = same_sign(mu, c2);
    const bool in3 = same_sign(mu, c3);
    if (in1 && in2 && in3) {
      const double sum = c1 + c2 + c3;
      best.n = 3;
      best.idx = {i, j, k, 0};
      best.lambda = {c1 / sum, c2 / sum, c3 / sum, 0.0};
      best.v = best.lambda[0] * p1 + best.lambda[1] * p2 + best.lambda[2] * p3;
      best.vv = best.v.squaredNorm();
      return best;
    }
    // Outside: the closest point is on an edge whose opposite weight has the wrong sign.
    if (!in1) keep_best(best, on_segment(s, j, k));
    if (!in2) keep_best(best, on_segment(s, i, k));
    if (!in3) keep_best(best, on_segment(s, i, j));
    return best;
  }
  // Collinear or coincident points: the closest point is on one of the edges.
  keep_best(best, on_segment(s, j, k));
  keep_best(best, on_segment(s, i, k));
  keep_best(best, on_segment(s, i, j));
  return best;
}

double det3(const Vec3& a, const Vec3& b, const Vec3& c) {
  return a.dot(b.cross(c));
}

// Signed-volumes S3D: cofactors C_j are the signed volumes with vertex j replaced by the origin.
Closest on_tetrahedron(const Vec3* s) {
  const Vec3& p1 = s[0];
  const Vec3& p2 = s[1];
  const Vec3& p3 = s[2];
  const Vec3& p4 = s[3];
  const double det = det3(p2 - p1, p3 - p1, p4 - p1);
  double s2 = 0.0;
  for (int i = 0; i < 4; ++i)
    s2 = std::max(s2, s[i].squaredNorm());
  double e2 = 0.0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j)
      e2 = std::max(e2, (s[i] - s[j]).squaredNorm());
  }
  Closest best;
  if (sq(det) > sq(kFlatRel) * s2 * sq(e2)) {
    const std::array<double, 4> c = {det3(p2, p3, p4), -det3(p1, p3, p4), det3(p1, p2, p4),
                                     -det3(p1, p2, p3)};
    const std::array<bool, 4> in = {same_sign(det, c[0]), same_sign(det, c[1]),
                                    same_sign(det, c[2]), same_sign(det, c[3])};
    if (in[0] && in[1] && in[2] && in[3]) {
      const double sum = c[0] + c[1] + c[2] + c[3];
      best.n = 4;
      best.idx = {0, 1, 2, 3};
      best.lambda = {c[0] / sum, c[1] / sum, c[2] / sum, c[3] / sum};
      best.v = Vec3::Zero();
      best.vv = 0.0;
      return best;
    }
    if (!in[0]) keep_best(best, on_triangle(s, 1, 2, 3));
    if (!in[1]) keep_best(best, on_triangle(s, 0, 2, 3));
    if (!in[2]) keep_best(best, on_triangle(s, 0, 1, 3));
    if (!in[3]) keep_best(best, on_triangle(s, 0, 1, 2));
    return best;
  }
  // Flat tetrahedron: the closest point is on one of its faces.
  keep_best(best, on_triangle(s, 1, 2, 3));
  keep_best(best, on_triangle(s, 0, 2, 3));
  keep_best(best, on_triangle(s, 0, 1, 3));
  keep_best(best, on_triangle(s, 0, 1, 2));
  return best;
}

Closest closest_on_simplex(const Vec3* s, int n) {
  switch (n) {
    case 1:
      return on_vertex(s, 0);
    case 2:
      return on_segment(s, 0, 1);
    case 3:
      return on_triangle(s, 0, 1, 2);
    default:
      return on_tetrahedron(s);
  }
}

struct CoreResult {
  Vec3 pa = Vec3::Zero();  // closest points found on the cores (an upper-bound pair)
  Vec3 pb = Vec3::Zero();
  double lower = 0.0;  // proven lower bound on the core distance
  double scale = 0.0;  // largest support point magnitude: unit of the tolerances
  bool touching = false;
  bool converged = false;
  int iterations = 0;
};

// GJK distance between the cores (van den Bergen's formulation): v is the point of the current
// simplex closest to the origin, w the support point of A - B in direction -v. For every x in
// A - B, |x| >= v.w / |v|, which gives the lower bound; |v| is the upper bound.
CoreResult core_distance(const CoreShape& A, const CoreShape& B, int max_iterations) {
  std::array<Vec3, 4> ws;  // Minkowski difference points w = a - b of the simplex
  std::array<Vec3, 4> as;
  std::array<Vec3, 4> bs;
  std::array<double, 4> lambda{};
  int n = 1;

  Vec3 dir = B.center - A.center;  // first search direction: from A towards B
  if (!(dir.squaredNorm() > 0.0)) dir = Vec3::UnitX();
  as[0] = core_support(A, dir);
  bs[0] = core_support(B, -dir);
  ws[0] = as[0] - bs[0];
  lambda[0] = 1.0;
  Vec3 v = ws[0];
  double vv = v.squaredNorm();
  double scale2 = std::max(as[0].squaredNorm(), bs[0].squaredNorm());

  CoreResult r;
  r.iterations = 1;
  for (;;) {
    const double scale = std::sqrt(scale2);
    if (vv <= sq(kRelTol * scale)) {
      r.touching = true;
      r.converged = true;
      break;
    }
    if (r.iterations >= max_iterations) break;
    ++r.iterations;
    const Vec3 a = core_support(A, -v);
    const Vec3 b = core_support(B, v);
    const Vec3 w = a - b;
    scale2 = std::max({scale2, a.squaredNorm(), b.squaredNorm()});
    const double vnorm = std::sqrt(vv);
    r.lower = std::max(r.lower, v.dot(w) / vnorm);
    const double gap = vnorm - r.lower;
    if (gap <= kRelTol * scale) {
      r.converged = true;
      break;
    }
    bool repeated = false;
    for (int i = 0; i < n; ++i)
      repeated = repeated || (ws[i] - w).squaredNorm() <= 0.0;
    if (repeated) {
      r.converged = gap <= kStallRelTol * scale;
      break;
    }
    ws[n] = w;
    as[n] = a;
    bs[n] = b;
    const Closest c = closest_on_simplex(ws.data(), n + 1);
    if (c.n < 4 && !(c.vv < vv)) {  // no progress: keep the previous simplex
      r.converged = gap <= kStallRelTol * scale;
      break;
    }
    // Compact the simplex to the supporting vertices (indices are ascending, so in place).
    for (int m = 0; m < c.n; ++m) {
      ws[m] = ws[c.idx[m]];
      as[m] = as[c.idx[m]];
      bs[m] = bs[c.idx[m]];
      lambda[m] = c.lambda[m];
    }
    n = c.n;
    v = c.v;
    vv = c.vv;
    if (n == 4) {  // origin inside the tetrahedron
      r.touching = true;
      r.converged = true;
      break;
    }
  }
  for (int m = 0; m < n; ++m) {
    r.pa += lambda[m] * as[m];
    r.pb += lambda[m] * bs[m];
  }
  r.scale = std::sqrt(scale2);
  return r;
}

DistanceResult conservative() {
  DistanceResult r;
  r.distance = 0.0;
  r.intersecting = true;
  r.converged = false;
  return r;
}

bool is_invalid(const CoreShape& s) {
  return s.state == CoreShape::State::kInvalid;
}
bool is_empty(const CoreShape& s) {
  return s.state == CoreShape::State::kEmpty;
}

// libccd's view of a shape: the full support, remembering the last query so that a "no
// intersection" answer can be checked for its separating direction.
struct CcdShape {
  const CoreShape* core;
  mutable Vec3 last_dir = Vec3::Zero();
  mutable Vec3 last_point = Vec3::Zero();
};

void ccd_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& s = *static_cast<const CcdShape*>(obj);
  detail::full_support(s.core, dir, out);
  s.last_dir = detail::from_ccd(*dir);
  s.last_point = detail::from_ccd(*out);
}

void ccd_first_dir(const void* o1, const void* o2, ccd_vec3_t* dir) {
  const Vec3 d = static_cast<const CcdShape*>(o2)->core->center -
                 static_cast<const CcdShape*>(o1)->core->center;
  detail::to_ccd(d.squaredNorm() > 0.0 ? d : Vec3::UnitX(), dir);
}

}  // namespace

DistanceResult distance(ShapeRef a, ShapeRef b) {
  return distance(a, b, DistanceOptions{});
}

DistanceResult distance(ShapeRef a, ShapeRef b, const DistanceOptions& options) {
  const CoreShape A = detail::make_core(a);
  const CoreShape B = detail::make_core(b);
  if (is_invalid(A) || is_invalid(B)) return conservative();
  DistanceResult r;
  if (is_empty(A) || is_empty(B)) {
    r.distance = std::numeric_limits<double>::infinity();
    r.intersecting = false;
    return r;
  }
  const CoreResult c = core_distance(A, B, std::max(1, options.max_iterations));
  r.iterations = c.iterations;
  r.converged = c.converged;
  const double margins = A.margin + B.margin;
  const Vec3 ab = c.pb - c.pa;
  const double d = ab.norm();
  if (c.touching || d <= margins) {
    // Proven overlap. A point of both shapes: on the core-to-core segment, split by the radii.
    const double t = margins > 0.0 ? A.margin / margins : 0.5;
    r.point_a = c.pa + t * ab;
    r.point_b = r.point_a;
    r.distance = 0.0;
    r.intersecting = true;
    r.converged = true;
  } else {
    const Vec3 n = ab / d;
    r.point_a = c.pa + A.margin * n;
    r.point_b = c.pb - B.margin * n;
    if (c.converged) {
      r.distance = (r.point_b - r.point_a).norm();
    } else {
      // Lower bound, less a few ulps of the scale for the rounding of v.w / |v|.
      r.distance = std::max(0.0, c.lower - margins - 16.0 * kEps * c.scale);
    }
    r.intersecting = r.distance <= 0.0;
  }
  // Overflow in extreme coordinates must not turn into a large distance.
  if (!std::isfinite(r.distance) || !r.point_a.allFinite() || !r.point_b.allFinite()) {
    return conservative();
  }
  return r;
}

bool intersect(ShapeRef a, ShapeRef b) {
  const CoreShape A = detail::make_core(a);
  const CoreShape B = detail::make_core(b);
  if (is_invalid(A) || is_invalid(B)) return true;
  if (is_empty(A) || is_empty(B)) return false;
  const CcdShape sa{&A};
  const CcdShape sb{&B};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.first_dir = ccd_first_dir;
  ccd.support1 = ccd_support;
  ccd.support2 = ccd_support;
  ccd.max_iterations = kCcdMaxIterations;
  if (ccdGJKIntersect(&sa, &sb, &ccd) != 0) return true;
  // libccd's "no" is a proof when its last direction d separates: max_A d.x < min_B d.y (support2
  // was queried with -d). Otherwise it gave up (cap, degenerate simplex, touching): decide exactly.
  const Vec3& d = sa.last_dir;
  if (sa.last_point.dot(d) < sb.last_point.dot(d)) return false;
  return distance(a, b).intersecting;
}

}  // namespace vigil::geo
