// B.a: robot primitives rendered into an empty depth image, and the robot's pixels classified.
// See robot_render.hpp.
#include "shared/pipeline/robot_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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

double hit_sphere(const Prepared& p, const geo::Vec3& d) {
  return p.inside ? 0.0 : sphere_entry(p.w.dot(d), p.c_a);
}

double hit_capsule(const Prepared& p, const geo::Vec3& d) {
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

double hit_box(const Prepared& p, const geo::Vec3& d) {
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

// Z-buffer update of one primitive over the rectangle [x0, x1] x [y0, y1]; the kind is a template
// argument so that the per-pixel loop has no dispatch. Returns the pixels that became robot.
template <double (*Hit)(const Prepared&, const geo::Vec3&)>
std::uint32_t cast(const Prepared& p, float near, int x0, int y0, int x1, int y1, int width,
                   std::span<const geo::Vec3> rays, std::span<float> range,
                   std::span<std::uint16_t> prim, std::uint16_t id) {
  std::uint32_t added = 0;
  for (int y = y0; y <= y1; ++y) {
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

// Bounds of the convex hull of two sets from theirs: the union when both lie wholly in front,
// empty when both lie wholly behind the camera plane, and otherwise the hull may cross the plane
// (one end in front, one behind): every pixel.
UvBounds hull_bounds(const UvBounds& a, const UvBounds& b) {
  if (a.state == UvBounds::kEmpty && b.state == UvBounds::kEmpty) return a;
  if (a.state != UvBounds::kBounded || b.state != UvBounds::kBounded)
    return UvBounds{UvBounds::kFull};
  UvBounds u = a;
  extend(u, b.u0, b.v0);
  extend(u, b.u1, b.v1);
  return u;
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
    Rect r;
    float near = 0.0f;
    std::uint16_t id = 0;
  };
  std::array<Item, robot::kMaxPrimitives> items;
  std::size_t n = 0;
  const double inflate = inflate_m;
  for (int k = 0; k < g.count; ++k) {
    const robot::WorldPrimitive& w = g.primitives[static_cast<std::size_t>(k)];
    Prepared p;
    UvBounds uv{UvBounds::kEmpty};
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
        uv = sphere_bounds(world_to_camera_ * s.center, r);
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
        // The capsule is the convex hull of its end spheres, and so is its projection.
        uv = hull_bounds(sphere_bounds(world_to_camera_ * c.a, r),
                         sphere_bounds(world_to_camera_ * c.b, r));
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
        uv = corner_bounds(corners);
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
    const Rect r = rect_of(uv);
    if (r.x1 < r.x0 || r.y1 < r.y0) continue;
    // Rounded down to float, so that it stays a lower bound.
    const float nf = static_cast<float>(std::max(near, 0.0) * (1.0 - 1e-6));
    items[n++] = {p, r, nf, static_cast<std::uint16_t>(k)};
  }
  std::sort(items.begin(), items.begin() + static_cast<std::ptrdiff_t>(n),
            [](const Item& a, const Item& b) { return a.near < b.near; });
  const std::span<std::uint16_t> prim =
      with_prim ? robot_primitive.pixels : std::span<std::uint16_t>{};
  for (std::size_t j = 0; j < n; ++j) {
    const Item& it = items[j];
    const Rect& r = it.r;
    st.pixels_tested +=
        static_cast<std::uint64_t>(r.x1 - r.x0 + 1) * static_cast<std::uint64_t>(r.y1 - r.y0 + 1);
    switch (it.p.kind) {
      case robot::PrimitiveKind::kSphere:
        st.robot_pixels += cast<hit_sphere>(it.p, it.near, r.x0, r.y0, r.x1, r.y1, width_, rays_,
                                            robot_range.pixels, prim, it.id);
        break;
      case robot::PrimitiveKind::kCapsule:
        st.robot_pixels += cast<hit_capsule>(it.p, it.near, r.x0, r.y0, r.x1, r.y1, width_, rays_,
                                             robot_range.pixels, prim, it.id);
        break;
      case robot::PrimitiveKind::kBox:
        st.robot_pixels += cast<hit_box>(it.p, it.near, r.x0, r.y0, r.x1, r.y1, width_, rays_,
                                         robot_range.pixels, prim, it.id);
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

RobotClassifyStats classify_robot_depth(ImageView<std::uint8_t> classes,
                                        ImageView<const float> range,
                                        ImageView<const float> amplitude,
                                        ImageView<const float> robot_range,
                                        const RobotClassifyParams& params) {
  RobotClassifyStats st;
  const int w = classes.width, h = classes.height;
  const bool with_amplitude =
      amplitude.width != 0 || amplitude.height != 0 || !amplitude.pixels.empty();
  if (!classes.well_formed() || !range.same_shape(w, h) || !robot_range.same_shape(w, h) ||
      (with_amplitude && !amplitude.same_shape(w, h)) || !params_ok(params))
    return st;
  const float k_sigma = params.k_sigma;
  const float sigma1 = params.sigma_at_unit_amplitude_m;
  const float lo = params.min_tolerance_m, hi = params.max_tolerance_m;
  const std::size_t n = classes.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t& c = classes.pixels[i];
    const float rr = robot_range.pixels[i];
    const bool rendered = rr < kInfF;
    if (c == kForeground) {
      if (rendered) {
        float tol = hi;  // no usable amplitude: the widest tolerance
        if (!with_amplitude) {
          tol = std::clamp(k_sigma * sigma1, lo, hi);
        } else if (const float a = amplitude.pixels[i]; a > 0.0f) {
          tol = std::clamp(k_sigma * sigma1 / std::min(a, 1.0f), lo, hi);
        }
        if (range.pixels[i] >= rr - tol) {  // NaN range: stays unknown
          c = kRobot;
          ++st.robot_foreground;
        } else {
          ++st.in_front_of_robot;
        }
      }
    } else if (c == kInvalid && rendered) {
      c = kRobot;
      ++st.robot_invalid;
    }
    st.robot += c == kRobot;
    st.unknown += c == kForeground;
    st.invalid += c == kInvalid;
  }
  st.ok = true;
  return st;
}

RobotClassifyStats classify_robot_colour(ImageView<std::uint8_t> classes,
                                         ImageView<const float> robot_range) {
  RobotClassifyStats st;
  if (!classes.well_formed() || !robot_range.same_shape(classes.width, classes.height)) return st;
  // Branch-free per pixel (most of a colour image is far from the robot), so that the loop
  // vectorises; 32-bit counters (an image has fewer than 2^32 pixels).
  const std::size_t n = classes.size();
  std::uint8_t* c = classes.pixels.data();
  const float* rr = robot_range.pixels.data();
  std::uint32_t fg_to_robot = 0, invalid_to_robot = 0, robot = 0, unknown = 0, invalid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t rendered = rr[i] < kInfF ? 1u : 0u;
    const std::uint32_t fg = c[i] == kForeground ? 1u : 0u;
    const std::uint32_t inv = c[i] == kInvalid ? 1u : 0u;
    const std::uint32_t to_robot = rendered & (fg | inv);
    fg_to_robot += rendered & fg;
    invalid_to_robot += rendered & inv;
    const std::uint8_t out = to_robot != 0 ? kRobot : c[i];
    c[i] = out;
    robot += out == kRobot ? 1u : 0u;
    unknown += out == kForeground ? 1u : 0u;
    invalid += out == kInvalid ? 1u : 0u;
  }
  st.robot_foreground = fg_to_robot;
  st.robot_invalid = invalid_to_robot;
  st.robot = robot;
  st.unknown = unknown;
  st.invalid = invalid;
  st.ok = true;
  return st;
}

}  // namespace vigil::pipeline
