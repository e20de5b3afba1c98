// B.a: robot primitives rendered into an empty depth image, and the robot's pixels classified.
// See robot_render.hpp.
#include "shared/pipeline/robot_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "shared/camera/distortion.hpp"

namespace vigil::pipeline {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();

// A primitive's terms that depend only on the ray origin, so that each pixel costs a few
// multiplies. Directions are unit vectors.
struct Prepared {
  robot::PrimitiveKind kind = robot::PrimitiveKind::kSphere;
  bool inside = false;              // the origin lies in the closed solid: t = 0 for every ray
  geo::Vec3 w = geo::Vec3::Zero();  // sphere: o - centre; capsule: o - a; box: origin, local
  geo::Vec3 u = geo::Vec3::Zero();  // capsule: unit axis
  geo::Mat3 to_local = geo::Mat3::Identity();  // box: world -> local rotation
  geo::Vec3 half = geo::Vec3::Zero();          // box: half extents
  double length = 0.0;                         // capsule: |b - a|
  double wu = 0.0;                             // capsule: w . u
  double c_side = 0.0;                         // capsule: |w - wu u|^2 - r^2 (infinite cylinder)
  double c_a = 0.0;  // sphere: |w|^2 - r^2; capsule: same for the sphere at a
  double c_b = 0.0;  // capsule: |o - b|^2 - r^2
};

// First root t >= 0 of |w + t d|^2 = r^2 for an origin outside the sphere (c = |w|^2 - r^2 > 0):
// both roots then have the sign of -(w . d).
double sphere_entry(double wd, double c) {
  const double h = wd * wd - c;
  if (h < 0.0) return kInf;
  const double t = -wd - std::sqrt(h);
  return t >= 0.0 ? t : kInf;
}

Prepared prepare_sphere(const geo::Vec3& o, const geo::Vec3& centre, double r) {
  Prepared p;
  p.kind = robot::PrimitiveKind::kSphere;
  p.w = o - centre;
  p.c_a = p.w.squaredNorm() - r * r;
  p.inside = p.c_a <= 0.0;
  return p;
}

Prepared prepare_capsule(const geo::Vec3& o, const geo::Vec3& a, const geo::Vec3& b, double r) {
  Prepared p;
  p.kind = robot::PrimitiveKind::kCapsule;
  p.w = o - a;
  const geo::Vec3 axis = b - a;
  p.length = axis.norm();
  const double r2 = r * r;
  p.c_a = p.w.squaredNorm() - r2;
  p.c_b = (o - b).squaredNorm() - r2;
  if (p.length > 0.0) {
    p.u = axis / p.length;
    p.wu = p.w.dot(p.u);
    p.c_side = (p.w - p.wu * p.u).squaredNorm() - r2;
  }
  // Inside: the closest point of the segment is within r.
  const double s = std::clamp(p.wu, 0.0, p.length);
  p.inside = (p.w - s * p.u).squaredNorm() <= r2;
  return p;
}

Prepared prepare_box(const geo::Vec3& o, const geo::Box& box, const geo::Vec3& half) {
  Prepared p;
  p.kind = robot::PrimitiveKind::kBox;
  p.to_local = box.pose.linear().transpose();
  p.w = p.to_local * (o - box.pose.translation());
  p.half = half;
  p.inside = (p.w.cwiseAbs().array() <= half.array()).all();
  return p;
}

[[gnu::always_inline]] inline double hit_sphere(const Prepared& p, const geo::Vec3& d) {
  return p.inside ? 0.0 : sphere_entry(p.w.dot(d), p.c_a);
}

[[gnu::always_inline]] inline double hit_capsule(const Prepared& p, const geo::Vec3& d) {
  if (p.inside) return 0.0;
  const double wd = p.w.dot(d);
  const double du = p.u.dot(d);
  // Lateral surface: |w_perp + t d_perp|^2 = r^2 with |d_perp|^2 = 1 - du^2 and
  // w_perp . d_perp = w . d - (w . u)(d . u).
  const double a = 1.0 - du * du;
  if (p.length > 0.0 && a > 1e-12) {
    const double b = wd - p.wu * du;
    const double h = b * b - a * p.c_side;
    if (h < 0.0) return kInf;  // misses the infinite cylinder, which holds the end spheres
    const double t = (-b - std::sqrt(h)) / a;
    const double s = p.wu + t * du;
    // Outside the infinite cylinder before t, hence outside the capsule: an entry through the
    // lateral surface within the segment is the first hit.
    if (t >= 0.0 && s >= 0.0 && s <= p.length) return t;
  }
  // Otherwise the first hit is on an end sphere (the cylinder's caps lie inside them).
  return std::min(sphere_entry(wd, p.c_a), sphere_entry(wd - p.length * du, p.c_b));
}

[[gnu::always_inline]] inline double hit_box(const Prepared& p, const geo::Vec3& d) {
  if (p.inside) return 0.0;
  const geo::Vec3 dl = p.to_local * d;
  double t_near = 0.0;  // the origin is outside: entries before it do not count
  double t_far = kInf;
  for (int i = 0; i < 3; ++i) {
    if (dl[i] == 0.0) {
      if (std::abs(p.w[i]) > p.half[i]) return kInf;  // parallel to the slab, outside it
      continue;
    }
    const double inv = 1.0 / dl[i];
    double t1 = (-p.half[i] - p.w[i]) * inv;
    double t2 = (p.half[i] - p.w[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return kInf;
  }
  return t_near;
}

double hit(const Prepared& p, const geo::Vec3& d) {
  switch (p.kind) {
    case robot::PrimitiveKind::kSphere:
      return hit_sphere(p, d);
    case robot::PrimitiveKind::kCapsule:
      return hit_capsule(p, d);
    case robot::PrimitiveKind::kBox:
      return hit_box(p, d);
  }
  return kInf;
}

// Z-buffer update of one primitive over its row spans (spans(y, x0, x1): false for a row it
// misses); the kind is a template argument so that the per-pixel loop has no dispatch. Returns
// the pixels that became robot; tested counts the ray tests' pixels.
template <double (*Hit)(const Prepared&, const geo::Vec3&), class Spans>
std::uint32_t cast(const Prepared& p, float near, int y0, int y1, const Spans& spans, int width,
                   std::span<const geo::Vec3> rays, std::span<float> range,
                   std::span<std::uint16_t> prim, std::uint16_t id, std::uint64_t& tested) {
  std::uint32_t added = 0;
  for (int y = y0; y <= y1; ++y) {
    int x0 = 0, x1 = -1;
    if (!spans(y, x0, x1)) continue;
    tested += static_cast<std::uint64_t>(x1 - x0 + 1);
    const std::size_t base = static_cast<std::size_t>(y) * width;
    for (int x = x0; x <= x1; ++x) {
      const std::size_t i = base + x;
      if (range[i] <= near) continue;  // already nearer than any point of p
      const double t = Hit(p, rays[i]);
      if (t < range[i]) {
        added += range[i] == kInfF;
        range[i] = static_cast<float>(t);
        if (!prim.empty()) prim[i] = id;
      }
    }
  }
  return added;
}

bool finite_nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

bool rotation_ok(const geo::Pose& pose) {
  if (!pose.matrix().allFinite()) return false;
  const geo::Mat3 r = pose.linear();
  return (r.transpose() * r).isApprox(geo::Mat3::Identity(), 1e-6) && r.determinant() > 0.0;
}

// The 8 corners of the axis-aligned box [lo, hi].
void box_corners(const geo::Vec3& lo, const geo::Vec3& hi, std::array<geo::Vec3, 8>& out) {
  for (int i = 0; i < 8; ++i)
    out[static_cast<std::size_t>(i)] =
        geo::Vec3((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
}

// Angle between two unit vectors, accurate also for small angles.
double angle(const geo::Vec3& a, const geo::Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

constexpr double kMinZ = 1e-9;

// Extent of x/z and y/z over a convex set in the camera frame (its central projection onto the
// normalised image plane z = 1), or: nothing in front of the camera (kEmpty), or reaching
// behind the camera plane (kFull: every pixel).
void extend(UvBounds& b, double u, double v) {
  b.u0 = std::min(b.u0, u);
  b.u1 = std::max(b.u1, u);
  b.v0 = std::min(b.v0, v);
  b.v1 = std::max(b.v1, v);
}

// The convex hull of 8 points: its projection is the hull of theirs when all are in front.
UvBounds corner_bounds(const std::array<geo::Vec3, 8>& corners) {
  UvBounds b;
  int behind = 0;
  for (const geo::Vec3& c : corners) {
    if (!c.allFinite()) return UvBounds{UvBounds::kFull};
    if (c.z() <= kMinZ) {
      ++behind;
      continue;
    }
    extend(b, c.x() / c.z(), c.y() / c.z());
  }
  if (behind == 8) return UvBounds{UvBounds::kEmpty};
  if (behind > 0) return UvBounds{UvBounds::kFull};
  b.state = UvBounds::kBounded;
  return b;
}

// A sphere wholly in front is bounded exactly by its tangent planes x = u z and y = v z:
// (c_x - u c_z)^2 = r^2 (1 + u^2).
UvBounds sphere_bounds(const geo::Vec3& c, double r) {
  if (!c.allFinite() || !std::isfinite(r)) return UvBounds{UvBounds::kFull};
  if (c.z() < -r) return UvBounds{UvBounds::kEmpty};
  if (!(c.z() > r * (1.0 + 1e-6) + kMinZ)) return UvBounds{UvBounds::kFull};
  const double den = c.z() * c.z() - r * r;
  UvBounds b;
  b.state = UvBounds::kBounded;
  const double ru = r * std::sqrt(c.x() * c.x() + den);
  const double rv = r * std::sqrt(c.y() * c.y() + den);
  b.u0 = (c.x() * c.z() - ru) / den;
  b.u1 = (c.x() * c.z() + ru) / den;
  b.v0 = (c.y() * c.z() - rv) / den;
  b.v1 = (c.y() * c.z() + rv) / den;
  return b;
}

// A convex polygon in the normalised image plane that contains a primitive's projection (its
// corners in any order of a convex polygon; 1 or 2 corners for a degenerate one), or kEmpty /
// kFull as UvBounds. Tighter than the bounding rectangle for the slanted links of an arm.
constexpr std::size_t kMaxRegionCorners = 16;
struct UvRegion {
  UvBounds::State state = UvBounds::kEmpty;
  std::size_t n = 0;
  std::array<geo::Vec2, kMaxRegionCorners> p;
};

// Rounding of the region's corners and of the row / span arithmetic is absorbed by widening
// every interval by this much relative to its magnitude (~1e-7 pixel at a pixel pitch of
// 1e-2): more pixels may be tested, never fewer.
constexpr double kUvPad = 1e-9;
double pad(double v) {
  return kUvPad * std::max(1.0, std::abs(v));
}

UvRegion full_region() {
  UvRegion g;
  g.state = UvBounds::kFull;
  return g;
}

// A sphere wholly in front: the octagon of its projection's supporting lines in 8 directions
// (a, b) at 45 degrees, a u + b v <= t with t the larger root of the tangent-plane condition
// (a c_x + b c_y - t c_z)^2 = r^2 (a^2 + b^2 + t^2) (for (1, 0) that is sphere_bounds' u1).
// Consecutive directions have cross product 1, so corner k is the intersection of lines k, k+1.
UvRegion sphere_octagon(const geo::Vec3& c, double r) {
  const UvBounds b = sphere_bounds(c, r);
  UvRegion g;
  g.state = b.state;
  if (b.state != UvBounds::kBounded) return g;
  static constexpr std::array<std::array<double, 2>, 8> kDir{
      {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}}};
  const double den = c.z() * c.z() - r * r;
  std::array<double, 8> t;
  for (std::size_t k = 0; k < 8; ++k) {
    const double a = kDir[k][0], bb = kDir[k][1];
    const double s = a * c.x() + bb * c.y();
    t[k] = (s * c.z() + r * std::sqrt(s * s + (a * a + bb * bb) * den)) / den;
  }
  for (std::size_t k = 0; k < 8; ++k) {
    const std::size_t l = (k + 1) % 8;
    const double u = t[k] * kDir[l][1] - kDir[k][1] * t[l];
    const double v = kDir[k][0] * t[l] - t[k] * kDir[l][0];
    g.p[k] = geo::Vec2(u, v);
    if (!g.p[k].allFinite()) return full_region();
  }
  g.n = 8;
  return g;
}

// Convex hull of g's corners in place (monotone chain; collinear corners dropped). O(n^2) for
// n <= kMaxRegionCorners (insertion sort), no heap.
void hull_in_place(UvRegion& g) {
  std::array<geo::Vec2, kMaxRegionCorners> q = g.p;
  const std::size_t n = g.n;
  const auto less = [](const geo::Vec2& a, const geo::Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  for (std::size_t i = 1; i < n; ++i)
    for (std::size_t j = i; j > 0 && less(q[j], q[j - 1]); --j)
      std::swap(q[j], q[j - 1]);
  const auto turn = [](const geo::Vec2& o, const geo::Vec2& a, const geo::Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::array<geo::Vec2, 2 * kMaxRegionCorners + 1> h;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], q[i]) <= 0.0)
      --k;
    h[k++] = q[i];
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = n - 1; i-- > 0;) {
    while (k >= lower && turn(h[k - 2], h[k - 1], q[i]) <= 0.0)
      --k;
    h[k++] = q[i];
  }
  if (k > 1) --k;  // the last corner repeats the first
  g.n = std::min(k, kMaxRegionCorners);
  std::copy(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(g.n), g.p.begin());
}

// A capsule is the convex hull of its end spheres, and so is its projection: the hull of the
// two octagons. One end behind the camera plane and one in front: every pixel
// (the hull may cross the camera plane).
UvRegion capsule_region(const geo::Vec3& a, const geo::Vec3& b, double r) {
  const UvRegion ga = sphere_octagon(a, r), gb = sphere_octagon(b, r);
  if (ga.state == UvBounds::kEmpty && gb.state == UvBounds::kEmpty) return ga;
  if (ga.state != UvBounds::kBounded || gb.state != UvBounds::kBounded) return full_region();
  UvRegion g = ga;
  std::copy(gb.p.begin(), gb.p.begin() + 8, g.p.begin() + 8);
  g.n = 16;
  hull_in_place(g);
  return g;
}

// A box wholly in front: the hull of its projected corners (exact).
UvRegion corner_region(const std::array<geo::Vec3, 8>& corners) {
  const UvBounds b = corner_bounds(corners);
  UvRegion g;
  g.state = b.state;
  if (b.state != UvBounds::kBounded) return g;
  for (std::size_t i = 0; i < 8; ++i)
    g.p[i] = geo::Vec2(corners[i].x() / corners[i].z(), corners[i].y() / corners[i].z());
  g.n = 8;
  hull_in_place(g);
  return g;
}

// The region's bounding rectangle, padded.
UvBounds bounds_of(const UvRegion& g) {
  UvBounds b;
  b.state = g.state;
  if (g.state != UvBounds::kBounded) return b;
  for (std::size_t i = 0; i < g.n; ++i)
    extend(b, g.p[i].x(), g.p[i].y());
  b.u0 -= pad(b.u0);
  b.u1 += pad(b.u1);
  b.v0 -= pad(b.v0);
  b.v1 += pad(b.v1);
  return b;
}

// The u extent of the convex region within the band va <= v <= vb, padded; false when they do
// not meet. Over each edge clipped to the band the extent is at the clipped ends. O(corners).
bool band_extent(const UvRegion& g, double va, double vb, double& ulo, double& uhi) {
  va -= pad(va);
  vb += pad(vb);
  ulo = kInf;
  uhi = -kInf;
  for (std::size_t i = 0; i < g.n; ++i) {
    const geo::Vec2& p = g.p[i];
    const geo::Vec2& q = g.p[(i + 1) % g.n];
    const double lo = std::max(va, std::min(p.y(), q.y()));
    const double hi = std::min(vb, std::max(p.y(), q.y()));
    if (lo > hi) continue;
    double u_lo = p.x(), u_hi = q.x();
    if (p.y() != q.y()) {
      const double slope = (q.x() - p.x()) / (q.y() - p.y());
      u_lo = p.x() + (lo - p.y()) * slope;
      u_hi = p.x() + (hi - p.y()) * slope;
    }
    ulo = std::min({ulo, u_lo, u_hi});
    uhi = std::max({uhi, u_lo, u_hi});
  }
  if (!(ulo <= uhi)) return false;
  ulo -= pad(ulo);
  uhi += pad(uhi);
  return true;
}

}  // namespace

double ray_sphere(const geo::Vec3& origin, const geo::Vec3& dir, const geo::Sphere& s) {
  return hit(prepare_sphere(origin, s.center, s.radius), dir);
}

double ray_capsule(const geo::Vec3& origin, const geo::Vec3& dir, const geo::Capsule& c) {
  return hit(prepare_capsule(origin, c.a, c.b, c.radius), dir);
}

double ray_box(const geo::Vec3& origin, const geo::Vec3& dir, const geo::Box& b) {
  return hit(prepare_box(origin, b, b.half_extents), dir);
}

double recommended_cover_px(cam::SensorType type, const MorphologyOptions& morphology) {
  const double step = std::sqrt(2.0);
  int growths = (morphology.closing ? 1 : 0) + std::clamp(morphology.dilate_px, 0, 8);
  if (type == cam::SensorType::kColour) ++growths;
  return std::min(kPixelHalfDiagonal + step * growths, kMaxCoverPx);
}

RobotRenderer::RobotRenderer(const cam::CameraModel& camera, double cover_px) {
  const cam::Intrinsics& k = camera.intrinsics;
  if (!cam::valid(k)) throw std::invalid_argument("RobotRenderer: invalid camera intrinsics");
  if (!camera.camera_to_world.matrix().allFinite() || !rotation_ok(camera.camera_to_world))
    throw std::invalid_argument("RobotRenderer: camera pose is not a finite rigid transform");
  if (!(cover_px >= 0.0 && cover_px <= kMaxCoverPx))
    throw std::invalid_argument("RobotRenderer: cover_px must be in [0, " +
                                std::to_string(kMaxCoverPx) + "], got " + std::to_string(cover_px));
  width_ = k.width;
  height_ = k.height;
  origin_ = camera.focal_point();
  world_to_camera_ = camera.camera_to_world.inverse(Eigen::Isometry);
  rays_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
  col_u_lo_.assign(static_cast<std::size_t>(width_), kInf);
  col_u_hi_.assign(static_cast<std::size_t>(width_), -kInf);
  row_v_lo_.assign(static_cast<std::size_t>(height_), kInf);
  row_v_hi_.assign(static_cast<std::size_t>(height_), -kInf);

  // Footprint corners, two rows at a time: corner (x, y) is pixel (x - 0.5, y - 0.5).
  const std::size_t cw = static_cast<std::size_t>(width_) + 1;
  std::vector<geo::Vec3> upper(cw), lower(cw);
  auto corner_row = [&](int y, std::vector<geo::Vec3>& out) {
    for (int x = 0; x <= width_; ++x)
      out[static_cast<std::size_t>(x)] =
          camera.ray_camera(geo::Vec2(x - 0.5, y - 0.5)).normalized();
  };
  corner_row(0, upper);
  double max_corner = 0.0;
  for (int y = 0; y < height_; ++y) {
    corner_row(y + 1, lower);
    for (int x = 0; x < width_; ++x) {
      const geo::Vec3 c = camera.ray_camera(geo::Vec2(x, y));
      const geo::Vec3 unit = c.normalized();
      if (!unit.allFinite() || !(c.z() > 0.0))
        throw std::invalid_argument("RobotRenderer: camera model gives no ray for pixel (" +
                                    std::to_string(x) + ", " + std::to_string(y) + ")");
      // Same direction as the simulator's renderers (ray_world, normalised).
      const geo::Vec3 d = camera.ray_world(geo::Vec2(x, y));
      rays_[static_cast<std::size_t>(y) * width_ + x] = d / d.norm();
      const std::size_t xs = static_cast<std::size_t>(x);
      col_u_lo_[xs] = std::min(col_u_lo_[xs], c.x() / c.z());
      col_u_hi_[xs] = std::max(col_u_hi_[xs], c.x() / c.z());
      row_v_lo_[static_cast<std::size_t>(y)] =
          std::min(row_v_lo_[static_cast<std::size_t>(y)], c.y() / c.z());
      row_v_hi_[static_cast<std::size_t>(y)] =
          std::max(row_v_hi_[static_cast<std::size_t>(y)], c.y() / c.z());
      for (const geo::Vec3* q : {&upper[xs], &upper[xs + 1], &lower[xs], &lower[xs + 1]}) {
        const double a = angle(unit, *q);
        if (!std::isfinite(a))
          throw std::invalid_argument("RobotRenderer: camera model gives no footprint for pixel (" +
                                      std::to_string(x) + ", " + std::to_string(y) + ")");
        max_corner = std::max(max_corner, a);
      }
    }
    std::swap(upper, lower);
  }
  if (!std::isfinite(max_corner) || !(max_corner > 0.0))
    throw std::invalid_argument("RobotRenderer: camera model gives no pixel footprint");
  cols_monotone_ = std::is_sorted(col_u_lo_.begin(), col_u_lo_.end()) &&
                   std::is_sorted(col_u_hi_.begin(), col_u_hi_.end());
  pitch_rad_ = max_corner / std::sqrt(0.5);
  cover_rad_ = std::min(cover_px * pitch_rad_, 1.5);  // well below a right angle
  sin_cover_ = std::sin(cover_rad_);
}

RobotRenderer::Rect RobotRenderer::rect_of(const UvBounds& b) const {
  if (b.state == UvBounds::kEmpty) return Rect{};
  if (b.state == UvBounds::kFull) return Rect{0, 0, width_ - 1, height_ - 1};
  Rect r;
  r.x0 = width_;
  for (int x = 0; x < width_; ++x) {
    const std::size_t xs = static_cast<std::size_t>(x);
    if (col_u_hi_[xs] < b.u0 || col_u_lo_[xs] > b.u1) continue;
    r.x0 = std::min(r.x0, x);
    r.x1 = x;
  }
  r.y0 = height_;
  for (int y = 0; y < height_; ++y) {
    const std::size_t ys = static_cast<std::size_t>(y);
    if (row_v_hi_[ys] < b.v0 || row_v_lo_[ys] > b.v1) continue;
    r.y0 = std::min(r.y0, y);
    r.y1 = y;
  }
  if (r.x1 < r.x0 || r.y1 < r.y0) return Rect{};
  return r;
}

RobotRenderStats RobotRenderer::render(const robot::RobotGeometry& g, float inflate_m,
                                       ImageView<float> robot_range,
                                       ImageView<std::uint16_t> robot_primitive) const {
  RobotRenderStats st;
  const bool with_prim =
      robot_primitive.width != 0 || robot_primitive.height != 0 || !robot_primitive.pixels.empty();
  if (!robot_range.same_shape(width_, height_) ||
      (with_prim && !robot_primitive.same_shape(width_, height_)))
    return st;
  std::fill(robot_range.pixels.begin(), robot_range.pixels.end(), kInfF);
  if (with_prim)
    std::fill(robot_primitive.pixels.begin(), robot_primitive.pixels.end(), kNoRobotPrimitive);
  if (g.count < 0 || g.count > robot::kMaxPrimitives || !finite_nonneg(inflate_m)) return st;

  // Prepared primitives, drawn front to back (by their nearest possible range) so that a pixel
  // already nearer than all of a primitive skips its ray test.
  struct Item {
    Prepared p;
    UvRegion region;
    Rect r;  // the region's bounding rectangle (pixels)
    float near = 0.0f;
    std::uint16_t id = 0;
  };
  std::array<Item, robot::kMaxPrimitives> items;
  std::size_t n = 0;
  const double inflate = inflate_m;
  for (int k = 0; k < g.count; ++k) {
    const robot::WorldPrimitive& w = g.primitives[static_cast<std::size_t>(k)];
    Prepared p;
    UvRegion uv;
    double near = 0.0;  // a lower bound of the range of every point of the grown primitive
    bool valid = true;
    switch (w.kind) {
      case robot::PrimitiveKind::kSphere: {
        const geo::Sphere& s = w.sphere;
        valid = s.center.allFinite() && finite_nonneg(s.radius);
        if (!valid) break;
        const double r0 = s.radius + inflate;
        const double r = r0 + ((s.center - origin_).norm() + r0) * sin_cover_;
        p = prepare_sphere(origin_, s.center, r);
        uv = sphere_octagon(world_to_camera_ * s.center, r);
        near = (s.center - origin_).norm() - r;
        break;
      }
      case robot::PrimitiveKind::kCapsule: {
        const geo::Capsule& c = w.capsule;
        valid = c.a.allFinite() && c.b.allFinite() && finite_nonneg(c.radius);
        if (!valid) break;
        const double r0 = c.radius + inflate;
        const double far = std::max((c.a - origin_).norm(), (c.b - origin_).norm()) + r0;
        const double r = r0 + far * sin_cover_;
        p = prepare_capsule(origin_, c.a, c.b, r);
        uv = capsule_region(world_to_camera_ * c.a, world_to_camera_ * c.b, r);
        near = (p.w - std::clamp(p.wu, 0.0, p.length) * p.u).norm() - r;
        break;
      }
      case robot::PrimitiveKind::kBox: {
        const geo::Box& b = w.box;
        valid = rotation_ok(b.pose) && b.half_extents.allFinite() &&
                (b.half_extents.array() >= 0.0).all();
        if (!valid) break;
        // Grown by adding to the half extents: a superset of the rounded box.
        geo::Vec3 half = b.half_extents + geo::Vec3::Constant(inflate);
        std::array<geo::Vec3, 8> corners;
        box_corners(-half, half, corners);
        double far = 0.0;
        for (const geo::Vec3& l : corners)
          far = std::max(far, (b.pose * l - origin_).norm());
        half += geo::Vec3::Constant(far * sin_cover_);
        p = prepare_box(origin_, b, half);
        box_corners(-half, half, corners);
        const geo::Pose box_to_camera = world_to_camera_ * b.pose;
        for (geo::Vec3& l : corners)
          l = box_to_camera * l;
        uv = corner_region(corners);
        near = (b.pose.translation() - origin_).norm() - half.norm();
        break;
      }
      default:
        valid = false;
    }
    if (!valid) {
      ++st.invalid_primitives;
      continue;
    }
    ++st.primitives;
    st.full_image_primitives += uv.state == UvBounds::kFull;
    const Rect r = rect_of(bounds_of(uv));
    if (r.x1 < r.x0 || r.y1 < r.y0) continue;
    // Rounded down to float, so that it stays a lower bound.
    const float nf = static_cast<float>(std::max(near, 0.0) * (1.0 - 1e-6));
    items[n++] = {p, uv, r, nf, static_cast<std::uint16_t>(k)};
  }
  std::sort(items.begin(), items.begin() + static_cast<std::ptrdiff_t>(n),
            [](const Item& a, const Item& b) { return a.near < b.near; });
  const std::span<std::uint16_t> prim =
      with_prim ? robot_primitive.pixels : std::span<std::uint16_t>{};
  for (std::size_t j = 0; j < n; ++j) {
    const Item& it = items[j];
    const Rect& r = it.r;
    // Per row: the columns whose rays can lie in the region within the row's band of v. With
    // monotone column extents (any usual lens) they are found by binary search inside the
    // rectangle; otherwise the rectangle's columns.
    const auto spans = [&](int y, int& x0, int& x1) {
      x0 = r.x0;
      x1 = r.x1;
      if (it.region.state != UvBounds::kBounded) return true;
      const std::size_t ys = static_cast<std::size_t>(y);
      double ulo = 0.0, uhi = 0.0;
      if (!band_extent(it.region, row_v_lo_[ys], row_v_hi_[ys], ulo, uhi)) return false;
      if (!cols_monotone_) return true;
      const auto lo_begin = col_u_lo_.begin() + r.x0, lo_end = col_u_lo_.begin() + r.x1 + 1;
      const auto hi_begin = col_u_hi_.begin() + r.x0, hi_end = col_u_hi_.begin() + r.x1 + 1;
      // First column reaching ulo, last column starting at or before uhi.
      x0 = r.x0 + static_cast<int>(std::lower_bound(hi_begin, hi_end, ulo) - hi_begin);
      x1 = r.x0 + static_cast<int>(std::upper_bound(lo_begin, lo_end, uhi) - lo_begin) - 1;
      return x0 <= x1;
    };
    std::uint64_t& tested = st.pixels_tested;
    switch (it.p.kind) {
      case robot::PrimitiveKind::kSphere:
        st.robot_pixels += cast<hit_sphere>(it.p, it.near, r.y0, r.y1, spans, width_, rays_,
                                            robot_range.pixels, prim, it.id, tested);
        break;
      case robot::PrimitiveKind::kCapsule:
        st.robot_pixels += cast<hit_capsule>(it.p, it.near, r.y0, r.y1, spans, width_, rays_,
                                             robot_range.pixels, prim, it.id, tested);
        break;
      case robot::PrimitiveKind::kBox:
        st.robot_pixels += cast<hit_box>(it.p, it.near, r.y0, r.y1, spans, width_, rays_,
                                         robot_range.pixels, prim, it.id, tested);
        break;
    }
  }
  st.ok = st.invalid_primitives == 0;
  return st;
}

namespace {

bool params_ok(const RobotClassifyParams& p) {
  return finite_nonneg(p.k_sigma) && finite_nonneg(p.min_tolerance_m) &&
         finite_nonneg(p.sigma_at_unit_amplitude_m) && finite_nonneg(p.max_tolerance_m) &&
         p.min_tolerance_m <= p.max_tolerance_m;
}

}  // namespace

namespace {

constexpr std::uint64_t kByteLanes = 0x0101010101010101ull;

// Sum of the 8 byte lanes of acc (each <= 255).
std::uint64_t lane_sum(std::uint64_t acc) {
  const std::uint64_t pairs = (acc & 0x00FF00FF00FF00FFull) + ((acc >> 8) & 0x00FF00FF00FF00FFull);
  return (pairs * 0x0001000100010001ull) >> 48;
}

struct ClassCounts {
  std::uint32_t foreground = 0, invalid = 0, robot = 0;
};

// The classes' counts over an image, exact. A segmentation image holds 0..3: bit 0 is set for
// kForeground and kRobot, bit 1 for kInvalid and kRobot, both for kRobot; their bit planes are
// summed 8 pixels at a time in byte lanes (flushed before a lane can overflow). An image with
// any other byte value is counted byte by byte. O(pixels / 8), no heap.
ClassCounts count_classes(const std::uint8_t* c, std::size_t n) {
  static_assert(kForeground == 1 && kInvalid == 2 && kRobot == 3);
  std::uint64_t a0 = 0, a1 = 0, a3 = 0, other = 0, s0 = 0, s1 = 0, s3 = 0;
  std::size_t i = 0;
  int pending = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, c + i, 8);
    other |= w;
    const std::uint64_t b0 = w & kByteLanes, b1 = (w >> 1) & kByteLanes;
    a0 += b0;
    a1 += b1;
    a3 += b0 & b1;
    if (++pending == 255) {
      s0 += lane_sum(a0);
      s1 += lane_sum(a1);
      s3 += lane_sum(a3);
      a0 = a1 = a3 = 0;
      pending = 0;
    }
  }
  s0 += lane_sum(a0);
  s1 += lane_sum(a1);
  s3 += lane_sum(a3);
  for (; i < n; ++i) {
    other |= c[i];
    s0 += c[i] & 1u;
    s1 += (c[i] >> 1) & 1u;
    s3 += c[i] & (c[i] >> 1) & 1u;
  }
  ClassCounts k;
  if ((other & ~(3 * kByteLanes)) != 0) {
    for (i = 0; i < n; ++i) {
      k.foreground += c[i] == kForeground;
      k.invalid += c[i] == kInvalid;
      k.robot += c[i] == kRobot;
    }
    return k;
  }
  k.foreground = static_cast<std::uint32_t>(s0 - s3);
  k.invalid = static_cast<std::uint32_t>(s1 - s3);
  k.robot = static_cast<std::uint32_t>(s3);
  return k;
}

// True when none of p[0..3] is rendered: each is +inf (or NaN), every exponent bit set.
bool none_rendered4(const float* p) {
  constexpr std::uint64_t kExponents = 0x7F8000007F800000ull;
  std::uint64_t a, b;
  std::memcpy(&a, p, 8);
  std::memcpy(&b, p + 2, 8);
  return (a & b & kExponents) == kExponents;
}

// First and last rendered pixel (range < +inf) of a row of robot ranges; false when none.
// O(width / 4) for a row without robot, plus the pixels outside the span.
bool rendered_span(const float* row, int w, int& x0, int& x1) {
  int x = 0;
  while (x + 4 <= w && none_rendered4(row + x))
    x += 4;
  while (x < w && !(row[x] < kInfF))
    ++x;
  if (x >= w) return false;
  x0 = x;
  int end = w;
  while (end - 4 > x0 && none_rendered4(row + end - 4))
    end -= 4;
  while (!(row[end - 1] < kInfF))  // stops at x0 at the latest
    --end;
  x1 = end - 1;
  return true;
}

// The robot mask row: 1 on the rendered pixels of [x0, x1], 0 elsewhere.
void mask_row(std::uint8_t* mask, const float* rr, int w, int x0, int x1) {
  std::fill(mask, mask + w, std::uint8_t{0});
  for (int x = x0; x <= x1; ++x)
    mask[x] = rr[x] < kInfF ? 1 : 0;
}

bool has_view(ImageView<std::uint8_t> v) {
  return v.width != 0 || v.height != 0 || !v.pixels.empty();
}

// classify_robot_depth past the checks. Only the rendered span of each row is visited (a row
// without robot costs a quarter of its pixels' loads); the counts of the untouched pixels come
// from count_classes(). kAmplitude: amplitude points to the amplitude image (else the fixed
// tolerance).
template <bool kAmplitude>
RobotClassifyStats classify_depth_pixels(int w, int h, std::uint8_t* classes, const float* range,
                                         const float* amplitude, const float* robot_range,
                                         std::uint8_t* mask, const RobotClassifyParams& params) {
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const ClassCounts before = count_classes(classes, n);
  const float k_sigma_1 = params.k_sigma * params.sigma_at_unit_amplitude_m;
  const float lo = params.min_tolerance_m, hi = params.max_tolerance_m;
  const float fixed = fixed_noise_tolerance(k_sigma_1, lo, hi);
  RobotClassifyStats st;
  for (int y = 0; y < h; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    const float* rr = robot_range + base;
    int x0 = 0, x1 = -1;
    const bool any = rendered_span(rr, w, x0, x1);
    if (mask != nullptr) mask_row(mask + base, rr, w, x0, x1);
    if (!any) continue;
    // Branch-free per pixel but for the rare pixel just in front of the robot (classes within
    // the robot's span are mixed, so branches on them mispredict).
    std::uint8_t* c = classes + base;
    const float* rg = range + base;
    std::uint32_t fg_to_robot = 0, invalid_to_robot = 0, in_front = 0;
    for (int x = x0; x <= x1; ++x) {
      const std::uint32_t rendered = rr[x] < kInfF ? 1u : 0u;
      const std::uint32_t fg = c[x] == kForeground ? 1u : 0u;
      const std::uint32_t inv = c[x] == kInvalid ? 1u : 0u;
      // Behind the robot's surface: range >= robot range - tolerance (NaN range: not behind,
      // stays unknown).
      std::uint32_t behind = 0;
      if constexpr (kAmplitude) {
        // The tolerance lies in [lo, hi] and float subtraction is monotone: within lo the pixel
        // is behind, beyond hi it is not, whatever the amplitude; only in between the noise-
        // scaled tolerance (a division) decides, exactly as written out.
        behind = rg[x] >= rr[x] - lo ? 1u : 0u;
        if (behind == 0 && (fg & rendered) != 0 && rg[x] >= rr[x] - hi) {
          // No usable amplitude (<= 0 or NaN): the widest tolerance.
          const float tol = noise_tolerance(amplitude[base + x], k_sigma_1, lo, hi);
          behind = rg[x] >= rr[x] - tol ? 1u : 0u;
        }
      } else {
        behind = rg[x] >= rr[x] - fixed ? 1u : 0u;
      }
      const std::uint32_t fg_robot = rendered & fg & behind;
      const std::uint32_t inv_robot = rendered & inv;
      fg_to_robot += fg_robot;
      invalid_to_robot += inv_robot;
      in_front += rendered & fg & (behind ^ 1u);
      c[x] = (fg_robot | inv_robot) != 0 ? kRobot : c[x];
    }
    st.robot_foreground += fg_to_robot;
    st.robot_invalid += invalid_to_robot;
    st.in_front_of_robot += in_front;
  }
  st.robot = before.robot + st.robot_foreground + st.robot_invalid;
  st.unknown = before.foreground - st.robot_foreground;
  st.invalid = before.invalid - st.robot_invalid;
  st.ok = true;
  return st;
}

}  // namespace

RobotClassifyStats classify_robot_depth(ImageView<std::uint8_t> classes,
                                        ImageView<const float> range,
                                        ImageView<const float> amplitude,
                                        ImageView<const float> robot_range,
                                        const RobotClassifyParams& params,
                                        ImageView<std::uint8_t> robot_mask) {
  const int w = classes.width, h = classes.height;
  const bool with_amplitude =
      amplitude.width != 0 || amplitude.height != 0 || !amplitude.pixels.empty();
  const bool with_mask = has_view(robot_mask);
  if (!classes.well_formed() || !range.same_shape(w, h) || !robot_range.same_shape(w, h) ||
      (with_amplitude && !amplitude.same_shape(w, h)) ||
      (with_mask && !robot_mask.same_shape(w, h)) || !params_ok(params))
    return RobotClassifyStats{};
  std::uint8_t* mask = with_mask ? robot_mask.pixels.data() : nullptr;
  return with_amplitude
             ? classify_depth_pixels<true>(w, h, classes.pixels.data(), range.pixels.data(),
                                           amplitude.pixels.data(), robot_range.pixels.data(), mask,
                                           params)
             : classify_depth_pixels<false>(w, h, classes.pixels.data(), range.pixels.data(),
                                            nullptr, robot_range.pixels.data(), mask, params);
}

RobotClassifyStats classify_robot_colour(ImageView<std::uint8_t> classes,
                                         ImageView<const float> robot_range,
                                         ImageView<std::uint8_t> robot_mask) {
  const int w = classes.width, h = classes.height;
  const bool with_mask = has_view(robot_mask);
  if (!classes.well_formed() || !robot_range.same_shape(w, h) ||
      (with_mask && !robot_mask.same_shape(w, h)))
    return RobotClassifyStats{};
  // As the depth rule without ranges: only the rendered span of each row is visited.
  const std::size_t n = classes.size();
  const ClassCounts before = count_classes(classes.pixels.data(), n);
  RobotClassifyStats st;
  for (int y = 0; y < h; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    const float* rr = robot_range.pixels.data() + base;
    int x0 = 0, x1 = -1;
    const bool any = rendered_span(rr, w, x0, x1);
    if (with_mask) mask_row(robot_mask.pixels.data() + base, rr, w, x0, x1);
    if (!any) continue;
    std::uint8_t* c = classes.pixels.data() + base;
    std::uint32_t fg_to_robot = 0, invalid_to_robot = 0;
    for (int x = x0; x <= x1; ++x) {  // branch-free, as the depth rule
      const std::uint32_t rendered = rr[x] < kInfF ? 1u : 0u;
      const std::uint32_t fg = rendered & (c[x] == kForeground ? 1u : 0u);
      const std::uint32_t inv = rendered & (c[x] == kInvalid ? 1u : 0u);
      fg_to_robot += fg;
      invalid_to_robot += inv;
      c[x] = (fg | inv) != 0 ? kRobot : c[x];
    }
    st.robot_foreground += fg_to_robot;
    st.robot_invalid += invalid_to_robot;
  }
  st.robot = before.robot + st.robot_foreground + st.robot_invalid;
  st.unknown = before.foreground - st.robot_foreground;
  st.invalid = before.invalid - st.robot_invalid;
  st.ok = true;
  return st;
}

}  // namespace vigil::pipeline
