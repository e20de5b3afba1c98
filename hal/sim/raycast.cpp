#include "hal/sim/raycast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "shared/camera/distortion.hpp"

namespace vigil::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const char* kind_name(ShapeKind k) {
  switch (k) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kCapsule:
      return "capsule";
  }
  return "unknown";
}

[[noreturn]] void fail(ShapeKind k, const char* what) {
  throw std::invalid_argument(std::string("scene primitive (") + kind_name(k) + "): " + what);
}

bool finite(const geo::Vec3& v) {
  return v.allFinite();
}

// Rotation part of a pose, checked to be a proper rotation (the intersection code relies on it).
geo::Mat3 checked_rotation(ShapeKind kind, const geo::Pose& pose) {
  if (!pose.matrix().allFinite()) fail(kind, "pose is not finite");
  const geo::Mat3 r = pose.linear();
  if (!(r.transpose() * r).isApprox(geo::Mat3::Identity(), 1e-6) || r.determinant() < 0.0)
    fail(kind, "pose rotation is not orthonormal");
  return r;
}

// First root t >= 0 of |o + t d|^2 = r^2 for an origin outside the sphere (c = |o|^2 - r^2 > 0).
double sphere_entry(const geo::Vec3& o, double c, const geo::Vec3& d) {
  const double b = o.dot(d);
  const double h = b * b - c;
  if (h < 0.0) return kInf;
  const double t = -b - std::sqrt(h);
  return t >= 0.0 ? t : kInf;  // both roots share the sign of -b when c > 0
}

double capsule_hit(const PreparedPrimitive& p, const geo::Vec3& d) {
  // k = {|axis|^2, axis.o, |o|^2 - r^2, |o - axis|^2 - r^2}; lateral surface after Quilez.
  const double baba = p.k[0];
  const double baoa = p.k[1];
  const double bard = p.axis.dot(d);
  const double rdoa = d.dot(p.o);
  const double a = baba - bard * bard;
  if (a > 1e-12 * baba) {
    const double b = baba * rdoa - baoa * bard;
    const double c = baba * p.k[2] - baoa * baoa;  // baba (|o|^2 - r^2) - (axis.o)^2
    const double h = b * b - a * c;
    if (h < 0.0) return kInf;  // misses the infinite cylinder, which holds both end spheres
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    // Before entering the infinite cylinder the ray is outside both end spheres, so a lateral
    // entry within the segment is the first hit.
    if (t >= 0.0 && y >= 0.0 && y <= baba) return t;
  }
  const double ta = sphere_entry(p.o, p.k[2], d);
  const double tb = sphere_entry(p.o - p.axis, p.k[3], d);
  return std::min(ta, tb);
}

double box_hit(const PreparedPrimitive& p, const geo::Vec3& d) {
  const geo::Vec3 dl = p.to_local * d;
  double t_near = -kInf;
  double t_far = kInf;
  for (int i = 0; i < 3; ++i) {
    if (dl[i] == 0.0) {
      if (std::abs(p.o[i]) > p.half[i]) return kInf;
      continue;
    }
    const double inv = 1.0 / dl[i];
    double t1 = (-p.half[i] - p.o[i]) * inv;
    double t2 = (p.half[i] - p.o[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_far < 0.0) return kInf;
  return std::max(t_near, 0.0);
}

double cylinder_hit(const PreparedPrimitive& p, const geo::Vec3& d) {
  // k = {ox^2 + oy^2 - r^2}.
  const geo::Vec3 dl = p.to_local * d;
  const double hh = p.half.z();
  const double r2 = p.radius * p.radius;
  const double a = dl.x() * dl.x() + dl.y() * dl.y();
  if (a > 1e-24) {
    const double b = p.o.x() * dl.x() + p.o.y() * dl.y();
    const double h = b * b - a * p.k[0];
    if (h < 0.0) return kInf;  // misses the infinite cylinder, caps included
    const double t = (-b - std::sqrt(h)) / a;
    const double z = p.o.z() + t * dl.z();
    // Outside the infinite cylinder until t: a lateral entry within the height is first.
    if (t >= 0.0 && std::abs(z) <= hh) return t;
  }
  // Entry through the cap facing the origin (only possible when the origin is beyond it).
  if (dl.z() == 0.0 || std::abs(p.o.z()) <= hh) return kInf;
  const double plane = p.o.z() > 0.0 ? hh : -hh;
  const double t = (plane - p.o.z()) / dl.z();
  if (t < 0.0) return kInf;
  const double x = p.o.x() + t * dl.x();
  const double y = p.o.y() + t * dl.y();
  return x * x + y * y <= r2 ? t : kInf;
}

}  // namespace

PreparedPrimitive prepare(const ScenePrimitive& s, const geo::Vec3& origin) {
  PreparedPrimitive p;
  p.kind = s.kind;
  p.truth_id = s.truth_id;
  p.albedo = s.albedo;
  p.reflectivity = s.reflectivity;
  p.textured = s.textured;
  if (!finite(origin)) throw std::invalid_argument("ray origin is not finite");
  if (!(s.reflectivity >= 0.0f && s.reflectivity <= 1.0f))
    fail(s.kind, "reflectivity must be in [0, 1]");
  switch (s.kind) {
    case ShapeKind::kSphere: {
      if (!finite(s.sphere.center) || !std::isfinite(s.sphere.radius)) fail(s.kind, "not finite");
      if (s.sphere.radius < 0.0) fail(s.kind, "negative radius");
      p.radius = s.sphere.radius;
      p.o = origin - s.sphere.center;
      p.k[0] = p.o.squaredNorm() - p.radius * p.radius;
      p.origin_inside = p.k[0] <= 0.0;
      break;
    }
    case ShapeKind::kCapsule: {
      const geo::Capsule& c = s.capsule;
      if (!finite(c.a) || !finite(c.b) || !std::isfinite(c.radius)) fail(s.kind, "not finite");
      if (c.radius < 0.0) fail(s.kind, "negative radius");
      p.radius = c.radius;
      p.o = origin - c.a;
      p.axis = c.b - c.a;
      const double r2 = p.radius * p.radius;
      p.k[0] = p.axis.squaredNorm();
      p.k[1] = p.axis.dot(p.o);
      p.k[2] = p.o.squaredNorm() - r2;
      p.k[3] = (p.o - p.axis).squaredNorm() - r2;
      p.inv_axis2 = p.k[0] > 0.0 ? 1.0 / p.k[0] : 0.0;
      const double s01 = p.k[0] > 0.0 ? std::clamp(p.k[1] / p.k[0], 0.0, 1.0) : 0.0;
      p.origin_inside = (p.o - s01 * p.axis).squaredNorm() <= r2;
      break;
    }
    case ShapeKind::kBox: {
      const geo::Box& b = s.box;
      const geo::Mat3 r = checked_rotation(s.kind, b.pose);
      if (!finite(b.half_extents)) fail(s.kind, "half extents not finite");
      if ((b.half_extents.array() < 0.0).any()) fail(s.kind, "negative half extent");
      p.to_local = r.transpose();
      p.o = p.to_local * (origin - b.pose.translation());
      p.half = b.half_extents;
      p.origin_inside = (p.o.cwiseAbs().array() <= p.half.array()).all();
      break;
    }
    case ShapeKind::kCylinder: {
      const geo::Cylinder& c = s.cylinder;
      const geo::Mat3 r = checked_rotation(s.kind, c.pose);
      if (!std::isfinite(c.radius) || !std::isfinite(c.half_height)) fail(s.kind, "not finite");
      if (c.radius < 0.0 || c.half_height < 0.0) fail(s.kind, "negative radius or height");
      p.to_local = r.transpose();
      p.o = p.to_local * (origin - c.pose.translation());
      p.radius = c.radius;
      p.half = geo::Vec3(c.radius, c.radius, c.half_height);
      p.k[0] = p.o.x() * p.o.x() + p.o.y() * p.o.y() - c.radius * c.radius;
      p.origin_inside = p.k[0] <= 0.0 && std::abs(p.o.z()) <= c.half_height;
      break;
    }
    default:
      throw std::invalid_argument("scene primitive: unknown shape kind");
  }
  p.inv_radius = p.radius > 0.0 ? 1.0 / p.radius : 0.0;
  return p;
}

std::vector<PreparedPrimitive> prepare_statics(std::span<const ScenePrimitive> prims,
                                               const geo::Vec3& origin) {
  std::vector<PreparedPrimitive> out;
  out.reserve(prims.size());
  for (std::size_t i = 0; i < prims.size(); ++i) {
    try {
      out.push_back(prepare(prims[i], origin));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("static_primitives[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return out;
}

double hit_distance(const PreparedPrimitive& p, const geo::Vec3& dir) {
  if (p.origin_inside) return 0.0;
  switch (p.kind) {
    case ShapeKind::kSphere:
      return sphere_entry(p.o, p.k[0], dir);
    case ShapeKind::kCapsule:
      return capsule_hit(p, dir);
    case ShapeKind::kBox:
      return box_hit(p, dir);
    case ShapeKind::kCylinder:
      return cylinder_hit(p, dir);
  }
  return kInf;
}

void cast_rect(const PreparedPrimitive& p, std::uint16_t id, const PixelRect& r, int width,
               std::span<const geo::Vec3> rays, std::span<float> depth,
               std::span<std::uint16_t> ids) {
  if (r.empty()) return;
  // One tight loop per shape kind: the intersection inlines, the kind is tested once.
  auto loop = [&](auto&& hit) {
    for (int y = r.y0; y <= r.y1; ++y) {
      const std::size_t base = static_cast<std::size_t>(y) * width;
      for (int x = r.x0; x <= r.x1; ++x) {
        const std::size_t i = base + x;
        const double t = hit(rays[i]);
        if (t < depth[i]) {
          depth[i] = static_cast<float>(t);
          ids[i] = id;
        }
      }
    }
  };
  if (p.origin_inside) {
    loop([](const geo::Vec3&) { return 0.0; });
    return;
  }
  switch (p.kind) {
    case ShapeKind::kSphere:
      loop([&p](const geo::Vec3& d) { return sphere_entry(p.o, p.k[0], d); });
      break;
    case ShapeKind::kCapsule:
      loop([&p](const geo::Vec3& d) { return capsule_hit(p, d); });
      break;
    case ShapeKind::kBox:
      loop([&p](const geo::Vec3& d) { return box_hit(p, d); });
      break;
    case ShapeKind::kCylinder:
      loop([&p](const geo::Vec3& d) { return cylinder_hit(p, d); });
      break;
  }
}

geo::Vec3 local_point(const PreparedPrimitive& p, const geo::Vec3& dir, double t) {
  switch (p.kind) {
    case ShapeKind::kBox:
    case ShapeKind::kCylinder:
      return p.o + t * (p.to_local * dir);
    case ShapeKind::kSphere:
    case ShapeKind::kCapsule:
      break;
  }
  return p.o + t * dir;
}

geo::Vec3 local_normal(const PreparedPrimitive& p, const geo::Vec3& q) {
  geo::Vec3 n = geo::Vec3::Zero();
  switch (p.kind) {
    case ShapeKind::kSphere:
      if (p.radius > 0.0) return q * p.inv_radius;  // |q| = r on the surface
      n = q;
      break;
    case ShapeKind::kCapsule: {
      const double s = std::clamp(q.dot(p.axis) * p.inv_axis2, 0.0, 1.0);
      n = q - s * p.axis;
      if (p.radius > 0.0) return n * p.inv_radius;
      break;
    }
    case ShapeKind::kBox: {
      // The face the point lies on is the one it is closest to (robust to zero extents).
      int axis = 0;
      double best = -kInf;
      for (int i = 0; i < 3; ++i) {
        const double excess = std::abs(q[i]) - p.half[i];
        if (excess > best) {
          best = excess;
          axis = i;
        }
      }
      n[axis] = q[axis] >= 0.0 ? 1.0 : -1.0;
      return n;
    }
    case ShapeKind::kCylinder: {
      const double radial = std::sqrt(q.x() * q.x() + q.y() * q.y());
      if (p.half.z() - std::abs(q.z()) <= p.radius - radial || radial == 0.0)
        return geo::Vec3(0.0, 0.0, q.z() >= 0.0 ? 1.0 : -1.0);
      return geo::Vec3(q.x(), q.y(), 0.0) * (1.0 / radial);
    }
  }
  const double len = n.norm();
  return len > 0.0 ? geo::Vec3(n / len) : geo::Vec3::UnitZ();  // zero radius: any direction
}

geo::Vec3 surface_normal(const PreparedPrimitive& p, const geo::Vec3& dir, double t) {
  if (p.origin_inside) return -dir;
  const geo::Vec3 n = local_normal(p, local_point(p, dir, t));
  if (p.kind == ShapeKind::kBox || p.kind == ShapeKind::kCylinder)
    return p.to_local.transpose() * n;
  return n;
}

std::optional<RayHit> raycast(const ScenePrimitive& s, const geo::Vec3& origin,
                              const geo::Vec3& dir) {
  const double len = dir.norm();
  if (!std::isfinite(len) || len == 0.0)
    throw std::invalid_argument("raycast: direction must be finite and non-zero");
  const geo::Vec3 d = dir / len;
  const PreparedPrimitive p = prepare(s, origin);
  const double t = hit_distance(p, d);
  if (!std::isfinite(t)) return std::nullopt;
  return RayHit{t, surface_normal(p, d, t)};
}

// ---------------------------------------------------------------------------------------------

ScreenBounds::ScreenBounds(const cam::CameraModel& cam) : k_(cam.intrinsics) {
  if (!cam::valid(k_)) throw std::invalid_argument("ScreenBounds: invalid camera intrinsics");
  if (!cam.camera_to_world.matrix().allFinite())
    throw std::invalid_argument("ScreenBounds: camera pose is not finite");
  world_to_camera_ = cam.camera_to_world.inverse(Eigen::Isometry);
  distorted_ = k_.k1 != 0.0 || k_.k2 != 0.0 || k_.p1 != 0.0 || k_.p2 != 0.0 || k_.k3 != 0.0;
  if (!distorted_) return;
  // Normalised coordinates of the image border (the extremes for a calibration that is
  // one-to-one inside the image), widened by a margin.
  u_min_ = v_min_ = kInf;
  u_max_ = v_max_ = -kInf;
  auto take = [&](int x, int y) {
    const geo::Vec3 r = cam.ray_camera(geo::Vec2(x, y));
    u_min_ = std::min(u_min_, r.x());
    u_max_ = std::max(u_max_, r.x());
    v_min_ = std::min(v_min_, r.y());
    v_max_ = std::max(v_max_, r.y());
  };
  for (int x = 0; x < k_.width; ++x) {
    take(x, 0);
    take(x, k_.height - 1);
  }
  for (int y = 0; y < k_.height; ++y) {
    take(0, y);
    take(k_.width - 1, y);
  }
  const double mu = 0.02 * (u_max_ - u_min_) + 1e-6;
  const double mv = 0.02 * (v_max_ - v_min_) + 1e-6;
  u_min_ -= mu;
  u_max_ += mu;
  v_min_ -= mv;
  v_max_ += mv;
}

namespace {

// Corners of a tight bounding box of the solid, in world coordinates.
std::array<geo::Vec3, 8> bounding_corners(const ScenePrimitive& p) {
  std::array<geo::Vec3, 8> c;
  auto fill = [&c](const geo::Vec3& centre, const geo::Vec3& ex, const geo::Vec3& ey,
                   const geo::Vec3& ez) {
    for (int i = 0; i < 8; ++i)
      c[i] = centre + ((i & 1) ? ex : -ex) + ((i & 2) ? ey : -ey) + ((i & 4) ? ez : -ez);
  };
  switch (p.kind) {
    case ShapeKind::kSphere: {
      const double r = p.sphere.radius;
      fill(p.sphere.center, r * geo::Vec3::UnitX(), r * geo::Vec3::UnitY(), r * geo::Vec3::UnitZ());
      break;
    }
    case ShapeKind::kCapsule: {
      const geo::Capsule& k = p.capsule;
      const geo::Vec3 ab = k.b - k.a;
      const double len = ab.norm();
      const geo::Vec3 e = len > 1e-12 ? geo::Vec3(ab / len) : geo::Vec3::UnitZ();
      const geo::Vec3 u = e.unitOrthogonal();
      const geo::Vec3 v = e.cross(u);
      fill(0.5 * (k.a + k.b), (0.5 * len + k.radius) * e, k.radius * u, k.radius * v);
      break;
    }
    case ShapeKind::kBox: {
      const geo::Mat3 r = p.box.pose.linear();
      const geo::Vec3& h = p.box.half_extents;
      fill(p.box.pose.translation(), h.x() * r.col(0), h.y() * r.col(1), h.z() * r.col(2));
      break;
    }
    case ShapeKind::kCylinder: {
      const geo::Mat3 r = p.cylinder.pose.linear();
      const double rad = p.cylinder.radius;
      fill(p.cylinder.pose.translation(), rad * r.col(0), rad * r.col(1),
           p.cylinder.half_height * r.col(2));
      break;
    }
  }
  return c;
}

int clamp_to_int(double v, int lo, int hi) {
  if (!(v >= lo)) return lo;  // also NaN
  if (v > hi) return hi;
  return static_cast<int>(v);
}

}  // namespace

PixelRect ScreenBounds::rect(const ScenePrimitive& p, int pad_px) const {
  const PixelRect full = rect_full();
  constexpr double kMinZ = 1e-9;
  double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
  int behind = 0;
  const geo::Vec3 sc = world_to_camera_ * p.sphere.center;
  const double sr = p.sphere.radius;
  if (p.kind == ShapeKind::kSphere && sc.allFinite() && sr >= 0.0 &&
      sc.z() > sr * 1.000001 + kMinZ) {
    // Exact for a sphere wholly in front: the planes x = u z (y = v z) through the focal point
    // tangent to it.
    auto tangents = [&sc, sr](double c, double& lo, double& hi) {
      const double den = sc.z() * sc.z() - sr * sr;
      const double root = sr * std::sqrt(c * c + den);
      lo = (c * sc.z() - root) / den;
      hi = (c * sc.z() + root) / den;
    };
    tangents(sc.x(), u0, u1);
    tangents(sc.y(), v0, v1);
  } else {
    for (const geo::Vec3& w : bounding_corners(p)) {
      const geo::Vec3 c = world_to_camera_ * w;
      if (!c.allFinite()) return full;  // cannot bound it: test it everywhere
      if (c.z() <= kMinZ) {
        ++behind;
        continue;
      }
      const double u = c.x() / c.z();
      const double v = c.y() / c.z();
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
    }
  }
  if (behind == 8) return PixelRect{};  // wholly behind the camera plane: no ray reaches it
  if (behind > 0) return full;          // straddles the camera plane
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  if (!distorted_) {
    x0 = k_.fx * u0 + k_.cx;
    x1 = k_.fx * u1 + k_.cx;
    y0 = k_.fy * v0 + k_.cy;
    y1 = k_.fy * v1 + k_.cy;
  } else {
    // Clip to the region the pixel rays span (beyond it the model may fold back), then map the
    // boundary of the clipped rectangle through the distortion.
    u0 = std::max(u0, u_min_);
    u1 = std::min(u1, u_max_);
    v0 = std::max(v0, v_min_);
    v1 = std::min(v1, v_max_);
    if (u0 > u1 || v0 > v1) return PixelRect{};
    x0 = y0 = kInf;
    x1 = y1 = -kInf;
    constexpr int kSamples = 16;
    auto take = [&](double u, double v) {
      const Eigen::Vector2d dn = cam::distort(k_, Eigen::Vector2d(u, v));
      const double px = k_.fx * dn.x() + k_.cx;
      const double py = k_.fy * dn.y() + k_.cy;
      x0 = std::min(x0, px);
      x1 = std::max(x1, px);
      y0 = std::min(y0, py);
      y1 = std::max(y1, py);
    };
    for (int i = 0; i <= kSamples; ++i) {
      const double s = static_cast<double>(i) / kSamples;
      const double u = u0 + s * (u1 - u0);
      const double v = v0 + s * (v1 - v0);
      take(u, v0);
      take(u, v1);
      take(u0, v);
      take(u1, v);
    }
    pad_px += 2;
  }
  const double pad = static_cast<double>(std::max(pad_px, 0));
  PixelRect r;
  r.x0 = clamp_to_int(std::floor(x0) - pad, 0, k_.width);
  r.x1 = clamp_to_int(std::ceil(x1) + pad, -1, k_.width - 1);
  r.y0 = clamp_to_int(std::floor(y0) - pad, 0, k_.height);
  r.y1 = clamp_to_int(std::ceil(y1) + pad, -1, k_.height - 1);
  return r;
}

void FramePrimitives::build(std::span<const ScenePrimitive> prims, const geo::Vec3& origin,
                            const ScreenBounds& bounds, int pad_px) {
  if (prims.size() > kMaxDynamicPrimitives)
    throw std::invalid_argument("renderer: " + std::to_string(prims.size()) +
                                " dynamic primitives exceed the capacity of " +
                                std::to_string(kMaxDynamicPrimitives));
  count = 0;
  for (std::size_t i = 0; i < prims.size(); ++i) {
    PreparedPrimitive p;
    try {
      p = prepare(prims[i], origin);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("dynamic_primitives[" + std::to_string(i) + "]: " + e.what());
    }
    const PixelRect r = bounds.rect(prims[i], pad_px);
    if (r.empty() && !p.origin_inside) continue;
    prim[count] = p;
    rect[count] = r;
    if (p.origin_inside) rect[count] = bounds.rect_full();
    ++count;
  }
}

void RowPrimitives::build(const FramePrimitives& f, int y) {
  count = 0;
  x0 = std::numeric_limits<int>::max();
  x1 = -1;
  for (std::size_t k = 0; k < f.count; ++k) {
    const PixelRect& r = f.rect[k];
    if (y < r.y0 || y > r.y1) continue;
    index[count++] = static_cast<std::uint16_t>(k);
    x0 = std::min(x0, r.x0);
    x1 = std::max(x1, r.x1);
  }
}

}  // namespace vigil::sim
