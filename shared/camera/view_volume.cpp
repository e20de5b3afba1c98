// View volume of a camera: a frustum (8 vertices, 6 planes) that lies inside the space the camera
// really sees, also with lens distortion. Construction: camera_model.hpp, CameraModel::view_volume.
#include <algorithm>
#include <array>
#include <cmath>

#include "shared/camera/camera_model.hpp"
#include "shared/camera/distortion.hpp"

namespace vigil::cam {
namespace {

using geo::Vec2;
using geo::Vec3;

constexpr int kBorderSamples = 64;     // per image side, to place the side lines
constexpr int kVerifySamples = 64;     // per quadrilateral side, to verify the result
constexpr double kVerifyTolPx = 0.01;  // allowed excursion beyond the pixel-centre rectangle
constexpr int kShrinkSteps = 100;      // 0.99^100 = 0.37: beyond that the model is unusable
constexpr double kShrinkFactor = 0.99;

// Half-plane {p : m . p >= c} of the normalised image plane (m unit length, pointing inward).
struct Line {
  Vec2 m = Vec2::Zero();
  double c = 0.0;
};

Vec2 pixel_to_distorted(const Intrinsics& k, const Vec2& px) {
  return {(px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy};
}

// The pixel-centre rectangle [0, w-1] x [0, h-1], corners in image order (clockwise on screen).
std::array<Vec2, 4> pixel_corners(const Intrinsics& k) {
  const double u = k.width - 1.0, v = k.height - 1.0;
  return {Vec2(0.0, 0.0), Vec2(u, 0.0), Vec2(u, v), Vec2(0.0, v)};
}

bool intersect(const Line& a, const Line& b, Vec2& out) {
  const double det = a.m.x() * b.m.y() - a.m.y() * b.m.x();
  if (!(std::abs(det) > 1e-12)) return false;  // (near) parallel sides: degenerate model
  out = Vec2((a.c * b.m.y() - a.m.y() * b.c) / det, (a.m.x() * b.c - a.c * b.m.x()) / det);
  return out.allFinite();
}

// True when the normalised point projects into the pixel-centre rectangle (within tolerance).
bool projects_inside(const Intrinsics& k, const Vec2& n) {
  if (!radially_monotonic(k, n.squaredNorm())) return false;
  const Vec2 d = distort(k, n);
  const double u = k.fx * d.x() + k.cx, v = k.fy * d.y() + k.cy;
  return u >= -kVerifyTolPx && u <= k.width - 1.0 + kVerifyTolPx && v >= -kVerifyTolPx &&
         v <= k.height - 1.0 + kVerifyTolPx;
}

bool quad_projects_inside(const Intrinsics& k, const std::array<Vec2, 4>& q) {
  for (int i = 0; i < 4; ++i) {
    const Vec2& a = q[i];
    const Vec2& b = q[(i + 1) % 4];
    for (int s = 0; s < kVerifySamples; ++s) {
      const double t = static_cast<double>(s) / kVerifySamples;
      if (!projects_inside(k, a + t * (b - a))) return false;
    }
  }
  return true;
}

// A convex quadrilateral of the normalised image plane inside the undistorted image of the
// pixel-centre rectangle. false when none could be found (broken calibration).
bool inscribed_quad(const Intrinsics& k, std::array<Vec2, 4>& quad) {
  const std::array<Vec2, 4> px = pixel_corners(k);
  std::array<Vec2, 4> u;  // undistorted corners
  for (int i = 0; i < 4; ++i)
    u[i] = undistort(k, pixel_to_distorted(k, px[i]));
  const Vec2 centre = 0.25 * (u[0] + u[1] + u[2] + u[3]);

  std::array<Line, 4> lines;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    const Vec2 dir = u[j] - u[i];
    Line l;
    l.m = Vec2(-dir.y(), dir.x()).normalized();
    if (l.m.dot(centre - u[i]) < 0.0) l.m = -l.m;
    l.c = l.m.dot(u[i]);
    // Move the line inward until the undistorted border of this side is on or outside it:
    // barrel distortion bends the border inward between the corners.
    for (int s = 1; s < kBorderSamples; ++s) {
      const double t = static_cast<double>(s) / kBorderSamples;
      const Vec2 b = undistort(k, pixel_to_distorted(k, px[i] + t * (px[j] - px[i])));
      l.c = std::max(l.c, l.m.dot(b));
    }
    lines[i] = l;
  }
  for (int i = 0; i < 4; ++i) {
    if (!intersect(lines[(i + 3) % 4], lines[i], quad[i])) return false;
  }
  // The corners must be on the inner side of the two lines they do not lie on (convex, proper
  // orientation); otherwise the distortion is too strong to bound this way.
  for (int i = 0; i < 4; ++i) {
    for (int l = 0; l < 4; ++l) {
      if (l == i || l == (i + 3) % 4) continue;
      if (lines[l].m.dot(quad[i]) < lines[l].c) return false;
    }
  }
  // Verify by projecting the boundary; shrink toward the centroid until it fits. Sampled
  // projection is the check, the half-pixel margin to the sensor edge covers the curvature of
  // the projected sides between samples.
  const Vec2 q_centre = 0.25 * (quad[0] + quad[1] + quad[2] + quad[3]);
  for (int step = 0; step <= kShrinkSteps; ++step) {
    if (quad_projects_inside(k, quad)) return true;
    for (Vec2& c : quad)
      c = q_centre + kShrinkFactor * (c - q_centre);
  }
  return false;
}

}  // namespace

void CameraModel::view_volume(geo::Polytope& out) const {
  out.clear();
  const Intrinsics& k = intrinsics;
  if (!valid(k) || k.width < 2 || k.height < 2) return;
  if (out.vertex_capacity() < 8 || out.plane_capacity() < 6) return;
  if (!(near_m > 0.0) || !(far_m > near_m) || !std::isfinite(far_m)) return;
  if (!(max_range_m > 0.0)) return;

  std::array<Vec2, 4> q;
  if (!inscribed_quad(k, q)) return;

  // Range of a point on the ray through n at depth z is z sqrt(1 + |n|^2), largest at a corner.
  double max_n2 = 0.0;
  for (const Vec2& c : q)
    max_n2 = std::max(max_n2, c.squaredNorm());
  const double z_far = std::min(far_m, max_range_m / std::sqrt(1.0 + max_n2));
  if (!(z_far > near_m)) return;

  const geo::Mat3 r = camera_to_world.linear();
  const Vec3 t = camera_to_world.translation();
  for (const double z : {near_m, z_far}) {
    for (const Vec2& c : q)
      out.push_vertex(camera_to_world * Vec3(c.x() * z, c.y() * z, z));
  }
  // Camera-frame plane n . P <= o becomes (R n) . P_w <= o + (R n) . t in the world frame.
  const auto push = [&](const Vec3& n_cam, double o_cam) {
    const Vec3 n_w = r * n_cam;
    out.push_plane({n_w, o_cam + n_w.dot(t)});
  };
  for (int i = 0; i < 4; ++i) {
    const Vec2& a = q[(i + 3) % 4];
    const Vec2& b = q[i];
    // The side line through corners a and b, inward normal m: m . p >= c for p in the quad. As a
    // plane through the focal point: (-m, c) . (x, y, z) <= 0.
    Vec2 m(-(b - a).y(), (b - a).x());
    const Vec2 inner = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    if (m.dot(inner - a) < 0.0) m = -m;
    push(Vec3(-m.x(), -m.y(), m.dot(a)).normalized(), 0.0);
  }
  push(Vec3(0.0, 0.0, -1.0), -near_m);
  push(Vec3(0.0, 0.0, 1.0), z_far);
}

}  // namespace vigil::cam
