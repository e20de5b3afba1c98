// A.d cone hulls built directly from silhouettes (see cone_hull.hpp for the construction and why
// it is conservative).
#include "shared/pipeline/cone_hull.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "shared/camera/distortion.hpp"

namespace vigil::pipeline {
namespace {

using geo::Vec2;
using geo::Vec3;

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

bool has_distortion(const cam::Intrinsics& k) {
  return k.k1 != 0.0 || k.k2 != 0.0 || k.p1 != 0.0 || k.p2 != 0.0 || k.k3 != 0.0;
}

// Pixel coordinates are within the image (< 65536), doubled and differenced: 64-bit products
// are exact.
std::int64_t cross_px(const geo::Pixel& o, const geo::Pixel& a, const geo::Pixel& b) {
  return (std::int64_t{a.x} - o.x) * (std::int64_t{b.y} - o.y) -
         (std::int64_t{a.y} - o.y) * (std::int64_t{b.x} - o.x);
}

// True when c is what hull2d returns for its own corners: at least 3 corners, counter-clockwise
// with strict left turns, starting at the (x, y)-smallest corner, x rising then falling once
// (with all turns strictly left, that makes a simple convex polygon winding once). O(n).
bool hull2d_polygon(std::span<const geo::Pixel> c) {
  const std::size_t n = c.size();
  if (n < 3) return false;
  for (std::size_t i = 1; i < n; ++i)
    if (!(c[0].x < c[i].x || (c[0].x == c[i].x && c[0].y < c[i].y))) return false;
  int direction_changes = 0;
  bool rising = true;
  for (std::size_t i = 0; i < n; ++i) {
    const geo::Pixel& a = c[i];
    const geo::Pixel& b = c[(i + 1) % n];
    if (cross_px(a, b, c[(i + 2) % n]) <= 0) return false;
    if (rising && b.x < a.x) {
      rising = false;
      ++direction_changes;
    } else if (!rising && b.x > a.x) {
      return false;
    }
  }
  return direction_changes == 1;
}

// Direction class of an edge vector for angles in (-pi/2, 3pi/2], the range a counter-clockwise
// walk from a polygon's (x, y)-smallest corner sweeps: 0 for (-pi/2, pi/2], 1 for the rest.
int half_of(std::int64_t dx, std::int64_t dy) {
  return (dx > 0 || (dx == 0 && dy > 0)) ? 0 : 1;
}

// True when edge direction a comes before b in that sweep (a strictly smaller angle).
bool before(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by) {
  const int ha = half_of(ax, ay), hb = half_of(bx, by);
  if (ha != hb) return ha < hb;
  return ax * by - ay * bx > 0;
}

// Minkowski sum of the convex polygon c (doubled: 2c) with the square [-1, 1]^2 by merging the
// edge sequences of both (each sorted by angle from the (x, y)-smallest corner): the result is
// exactly hull2d of the 4n corners 2p + (+-1, +-1) (same strictly convex corners, counter-
// clockwise, from the (x, y)-smallest; parallel edges merge, so no collinear corner). c must
// pass hull2d_polygon(). out holds n + 4. O(n).
std::size_t footprint_sum(std::span<const geo::Pixel> c, std::span<geo::Pixel> out) {
  static constexpr std::array<geo::Pixel, 4> kSquare{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
  const std::size_t n = c.size();
  std::size_t i = 0, j = 0, k = 0;
  while (i < n || j < 4) {
    const geo::Pixel& p = c[i % n];
    const geo::Pixel& s = kSquare[j % 4];
    out[k++] = {2 * p.x + s.x, 2 * p.y + s.y};
    if (i == n) {
      ++j;
      continue;
    }
    if (j == 4) {
      ++i;
      continue;
    }
    const geo::Pixel& p1 = c[(i + 1) % n];
    const geo::Pixel& s1 = kSquare[(j + 1) % 4];
    const std::int64_t ex = 2 * (std::int64_t{p1.x} - p.x), ey = 2 * (std::int64_t{p1.y} - p.y);
    const std::int64_t sx = std::int64_t{s1.x} - s.x, sy = std::int64_t{s1.y} - s.y;
    if (before(ex, ey, sx, sy)) {
      ++i;
    } else if (before(sx, sy, ex, ey)) {
      ++j;
    } else {  // parallel and same direction: one edge of the sum
      ++i;
      ++j;
    }
  }
  return k;
}

}  // namespace

float SurfaceMargin::at(float amplitude) const {
  const auto usable = [](float v) { return std::isfinite(v) && v >= 0.0f; };
  if (!usable(min_m) || !usable(k_sigma) || !usable(sigma_at_unit_amplitude_m) || !usable(max_m))
    return std::numeric_limits<float>::infinity();
  return noise_tolerance(amplitude, k_sigma * sigma_at_unit_amplitude_m, min_m,
                         std::max(min_m, max_m));
}

double pixel_start_range(float range_m, double margin_m) {
  if (!(range_m > 0.0f) || !std::isfinite(range_m)) return 0.0;
  if (!(margin_m >= 0.0) || !std::isfinite(margin_m)) return 0.0;
  return static_cast<double>(range_m) - margin_m;
}

double cone_start_of(double min_pixel_start_m) {
  return min_pixel_start_m > 0.0 && std::isfinite(min_pixel_start_m) ? min_pixel_start_m : 0.0;
}

double cone_start_range(float min_range_m, double surface_margin_m) {
  return cone_start_of(pixel_start_range(min_range_m, surface_margin_m));
}

ConeHullBuilder::ConeHullBuilder(const cam::CameraModel& camera, const geo::Aabb& monitored_volume,
                                 int max_hull_vertices)
    : camera_(camera), volume_(monitored_volume), max_corners_(max_hull_vertices) {
  const cam::Intrinsics& k = camera.intrinsics;
  if (!cam::valid(k)) throw std::invalid_argument("ConeHullBuilder: invalid camera intrinsics");
  if (!(camera.near_m > 0.0) || !(camera.far_m > camera.near_m) || !std::isfinite(camera.far_m))
    throw std::invalid_argument("ConeHullBuilder: need 0 < near_m < far_m < infinity");
  if (!camera.camera_to_world.matrix().allFinite())
    throw std::invalid_argument("ConeHullBuilder: camera pose is not finite");
  if (volume_.empty() || !volume_.min.allFinite() || !volume_.max.allFinite())
    throw std::invalid_argument("ConeHullBuilder: the monitored volume is empty or not finite");
  if (max_hull_vertices < 4)
    throw std::invalid_argument("ConeHullBuilder: max_hull_vertices must be >= 4");
  distorted_ = has_distortion(k);

  // Far plane: the farthest corner of the monitored volume, within the depth of view.
  const geo::Mat3 rt = camera.camera_to_world.linear().transpose();
  const Vec3 t = camera.camera_to_world.translation();
  double zmax = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 8; ++i) {
    const Vec3 c((i & 1) ? volume_.max.x() : volume_.min.x(),
                 (i & 2) ? volume_.max.y() : volume_.min.y(),
                 (i & 4) ? volume_.max.z() : volume_.min.z());
    zmax = std::max(zmax, (rt * (c - t)).z());
  }
  z_far_ = std::max(camera.near_m, std::min(camera.far_m, zmax));

  const std::size_t m = static_cast<std::size_t>(max_hull_vertices);
  const std::size_t h = static_cast<std::size_t>(k.height);
  expand_in_.resize(4 * m);
  expand_out_.resize(4 * m + 1);
  row_points_.resize(2 * h);
  corners_.resize(2 * h + 1);
  rows_.resize(h);
  mapped_.resize(m + 4);
  poly_.resize(m + 5);  // the monotone chain repeats its first point
  order_.resize(m + 4);
  if (distorted_) {
    // A convex polygon inside the sensor area has a perimeter of at most 2 (w + h) pixels.
    const double perimeter = 2.0 * (k.width + k.height);
    samples_.resize(static_cast<std::size_t>(perimeter / kDistortionSampleSpacingPx) + m + 8);
  }

  const std::array<geo::Pixel, 4> image{
      {{0, 0}, {k.width - 1, 0}, {k.width - 1, k.height - 1}, {0, k.height - 1}}};
  if (!build_polygon(image, 0.0, image_cone_).ok())
    throw std::invalid_argument("ConeHullBuilder: the camera model gives no cone for the image");
}

ConeResult ConeHullBuilder::safe_state(ConeStatus status, geo::Polytope& out) const {
  ConeResult r;
  r.status = status;
  if (!out.fits(image_cone_)) {
    out.clear();
    return r;
  }
  out = image_cone_;
  r.corners = 4;
  r.z_near = camera_.near_m;
  r.z_far = z_far_;
  return r;
}

ConeResult ConeHullBuilder::build(std::span<const geo::Pixel> silhouette, double start_range_m,
                                  geo::Polytope& out) {
  if (silhouette.empty()) return safe_state(ConeStatus::kBadInput, out);
  const cam::Intrinsics& k = camera_.intrinsics;
  int x0 = k.width, y0 = k.height, x1 = -1, y1 = -1;
  for (const geo::Pixel& p : silhouette) {
    if (p.x < 0 || p.y < 0 || p.x >= k.width || p.y >= k.height)
      return safe_state(ConeStatus::kBadInput, out);
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  if (silhouette.size() <= static_cast<std::size_t>(max_corners_))
    return build_polygon(silhouette, start_range_m, out);
  const std::array<geo::Pixel, 4> box{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
  ConeResult r = build_polygon(box, start_range_m, out);
  if (r.status == ConeStatus::kOk) r.status = ConeStatus::kBoxSilhouette;
  return r;
}

bool ConeHullBuilder::silhouette_from_rows(int y0, int y1, std::size_t& count, bool& box) {
  // The hull of the pixel centres is the hull of each row's leftmost and rightmost pixel (as
  // A.b computes it, so both give the same corners).
  std::size_t n = 0;
  int x0 = std::numeric_limits<int>::max(), x1 = -1;
  for (int y = y0; y <= y1; ++y) {
    const Row& r = rows_[static_cast<std::size_t>(y)];
    if (r.lo > r.hi) continue;
    row_points_[n++] = {r.lo, y};
    row_points_[n++] = {r.hi, y};
    x0 = std::min(x0, r.lo);
    x1 = std::max(x1, r.hi);
  }
  if (n == 0) return false;
  count = geo::hull2d(std::span<geo::Pixel>(row_points_.data(), n),
                      std::span<geo::Pixel>(corners_.data(), n + 1));
  box = count > static_cast<std::size_t>(max_corners_);
  if (box) {  // A.b's fallback: the bounding box corners
    corners_[0] = {x0, y0};
    corners_[1] = {x1, y0};
    corners_[2] = {x1, y1};
    corners_[3] = {x0, y1};
    count = 4;
  }
  return count > 0;
}

ConeResult ConeHullBuilder::build_from_pixels(std::span<const wire::PixelSample> pixels,
                                              std::span<const float> amplitude, bool measured,
                                              const SurfaceMargin& margin, geo::Polytope& out) {
  return pixels_cone(pixels, amplitude, measured, margin, margin.fixed(), out);
}

ConeResult ConeHullBuilder::build_from_pixels(std::span<const wire::PixelSample> pixels,
                                              bool measured, double surface_margin_m,
                                              geo::Polytope& out) {
  return pixels_cone(pixels, {}, measured, SurfaceMargin{}, surface_margin_m, out);
}

ConeResult ConeHullBuilder::build_from_points(std::span<const wire::Point3f> points,
                                              std::span<const float> amplitude, bool measured,
                                              const SurfaceMargin& margin, geo::Polytope& out) {
  return points_cone(points, amplitude, measured, margin, margin.fixed(), out);
}

ConeResult ConeHullBuilder::build_from_points(std::span<const wire::Point3f> points, bool measured,
                                              double surface_margin_m, geo::Polytope& out) {
  return points_cone(points, {}, measured, SurfaceMargin{}, surface_margin_m, out);
}

ConeResult ConeHullBuilder::pixels_cone(std::span<const wire::PixelSample> pixels,
                                        std::span<const float> amplitude, bool measured,
                                        const SurfaceMargin& margin, double fixed_margin_m,
                                        geo::Polytope& out) {
  if (pixels.empty()) return safe_state(ConeStatus::kBadInput, out);
  const bool with_amplitude = !amplitude.empty();
  if (with_amplitude && amplitude.size() != pixels.size())
    return safe_state(ConeStatus::kBadInput, out);
  const cam::Intrinsics& k = camera_.intrinsics;
  std::fill(rows_.begin(), rows_.end(), Row{std::numeric_limits<std::int32_t>::max(), -1});
  int y0 = k.height, y1 = -1;
  double min_start = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const wire::PixelSample& p = pixels[i];
    if (p.x >= k.width || p.y >= k.height) return safe_state(ConeStatus::kBadInput, out);
    Row& r = rows_[p.y];
    r.lo = std::min<std::int32_t>(r.lo, p.x);
    r.hi = std::max<std::int32_t>(r.hi, p.x);
    y0 = std::min<int>(y0, p.y);
    y1 = std::max<int>(y1, p.y);
    // No usable range: unknown depth, the whole ray (0, below every other start).
    const double m = with_amplitude ? static_cast<double>(margin.at(amplitude[i])) : fixed_margin_m;
    min_start = std::min(min_start, pixel_start_range(p.range, m));
  }
  std::size_t count = 0;
  bool box = false;
  if (!silhouette_from_rows(y0, y1, count, box)) return safe_state(ConeStatus::kBadInput, out);
  const double start = measured ? cone_start_of(min_start) : 0.0;
  ConeResult r = build_polygon(std::span<const geo::Pixel>(corners_.data(), count), start, out);
  if (box && r.status == ConeStatus::kOk) r.status = ConeStatus::kBoxSilhouette;
  return r;
}

ConeResult ConeHullBuilder::points_cone(std::span<const wire::Point3f> points,
                                        std::span<const float> amplitude, bool measured,
                                        const SurfaceMargin& margin, double fixed_margin_m,
                                        geo::Polytope& out) {
  if (points.empty() || points.size() % 2 != 0) return safe_state(ConeStatus::kBadInput, out);
  const bool with_amplitude = !amplitude.empty();
  if (with_amplitude && 2 * amplitude.size() != points.size())
    return safe_state(ConeStatus::kBadInput, out);
  const cam::Intrinsics& k = camera_.intrinsics;
  const Vec3 f = camera_.focal_point();
  std::fill(rows_.begin(), rows_.end(), Row{std::numeric_limits<std::int32_t>::max(), -1});
  int y0 = k.height, y1 = -1;
  double min_start = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); i += 2) {
    const Vec3 p0(points[i].x, points[i].y, points[i].z);
    const Vec3 p1(points[i + 1].x, points[i + 1].y, points[i + 1].z);
    if (!p0.allFinite() || !p1.allFinite()) return safe_state(ConeStatus::kBadInput, out);
    const std::optional<Vec2> px = camera_.project(p1);
    if (!px) return safe_state(ConeStatus::kBadInput, out);
    const double xr = std::floor(px->x() + 0.5), yr = std::floor(px->y() + 0.5);
    if (!(xr >= 0.0 && xr < k.width && yr >= 0.0 && yr < k.height))
      return safe_state(ConeStatus::kBadInput, out);
    const int x = static_cast<int>(xr), y = static_cast<int>(yr);
    Row& r = rows_[static_cast<std::size_t>(y)];
    r.lo = std::min(r.lo, x);
    r.hi = std::max(r.hi, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    const double m =
        with_amplitude ? static_cast<double>(margin.at(amplitude[i / 2])) : fixed_margin_m;
    min_start = std::min(min_start, pixel_start_range(static_cast<float>((p0 - f).norm()), m));
  }
  std::size_t count = 0;
  bool box = false;
  if (!silhouette_from_rows(y0, y1, count, box)) return safe_state(ConeStatus::kBadInput, out);
  const double start = measured ? cone_start_of(min_start) : 0.0;
  ConeResult r = build_polygon(std::span<const geo::Pixel>(corners_.data(), count), start, out);
  if (box && r.status == ConeStatus::kOk) r.status = ConeStatus::kBoxSilhouette;
  return r;
}

std::size_t ConeHullBuilder::map_polygon(std::span<const geo::Pixel> doubled) {
  const std::size_t n = doubled.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r = camera_.ray_camera(Vec2(0.5 * doubled[i].x, 0.5 * doubled[i].y));
    mapped_[i] = Vec2(r.x(), r.y());
    if (!mapped_[i].allFinite()) return 0;
  }
  if (!distorted_) {  // affine map: the polygon maps exactly, orientation kept (fx, fy > 0)
    std::copy(mapped_.begin(), mapped_.begin() + static_cast<std::ptrdiff_t>(n), poly_.begin());
    return n;
  }

  // Convex hull of the mapped corners (monotone chain; strong distortion may bend a nearly
  // straight corner inward), counter-clockwise as hull2d's output.
  for (std::size_t i = 0; i < n; ++i)
    order_[i] = static_cast<std::uint32_t>(i);
  std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(n),
            [this](std::uint32_t a, std::uint32_t b) {
              const Vec2& p = mapped_[a];
              const Vec2& q = mapped_[b];
              return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
            });
  std::size_t h = 0;
  const auto push = [&](const Vec2& p, std::size_t floor_size) {
    while (h >= floor_size + 2 && cross2(poly_[h - 2], poly_[h - 1], p) <= 0.0)
      --h;
    poly_[h++] = p;  // at most n + 1 points: poly_ holds max_hull_vertices + 5
  };
  for (std::size_t i = 0; i < n; ++i)
    push(mapped_[order_[i]], 0);
  const std::size_t lower = h - 1;
  for (std::size_t i = n - 1; i-- > 0;)
    push(mapped_[order_[i]], lower);
  // The last point pushed is the first again.
  if (h >= 1 && poly_[h - 1] == poly_[0]) --h;
  if (h < 3) return 0;

  // Samples along every footprint edge (pixel space), mapped; spacing widened if the scratch
  // would not hold them (it is sized for any polygon inside the image).
  double perimeter = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const geo::Pixel& a = doubled[i];
    const geo::Pixel& b = doubled[(i + 1) % n];
    perimeter += 0.5 * std::hypot(static_cast<double>(b.x - a.x), static_cast<double>(b.y - a.y));
  }
  const std::size_t budget = samples_.size() - n;
  const double spacing =
      std::max(kDistortionSampleSpacingPx, perimeter / static_cast<double>(budget));
  std::size_t s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a(0.5 * doubled[i].x, 0.5 * doubled[i].y);
    const Vec2 b(0.5 * doubled[(i + 1) % n].x, 0.5 * doubled[(i + 1) % n].y);
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int j = 0; j < steps && s < samples_.size(); ++j) {
      const Vec3 r = camera_.ray_camera(a + (static_cast<double>(j) / steps) * (b - a));
      samples_[s++] = Vec2(r.x(), r.y());
    }
  }
  // Uniform outward offset that puts every sample inside every edge line, plus the margin.
  const cam::Intrinsics& k = camera_.intrinsics;
  double delta = 0.0;
  for (std::size_t j = 0; j < h; ++j) {
    const Vec2& a = poly_[j];
    const Vec2 d = poly_[(j + 1) % h] - a;
    const Vec2 nrm = Vec2(d.y(), -d.x()).normalized();  // outward for counter-clockwise
    for (std::size_t i = 0; i < s; ++i)
      delta = std::max(delta, nrm.dot(samples_[i] - a));
  }
  delta += kDistortionMarginPx / std::min(k.fx, k.fy);
  // Offset corner: the intersection of the two shifted edge lines through it.
  for (std::size_t j = 0; j < h; ++j) {
    const Vec2 din = poly_[j] - poly_[(j + h - 1) % h];
    const Vec2 dout = poly_[(j + 1) % h] - poly_[j];
    const Vec2 nin = Vec2(din.y(), -din.x()).normalized();
    const Vec2 nout = Vec2(dout.y(), -dout.x()).normalized();
    mapped_[j] = poly_[j] + delta / (1.0 + nin.dot(nout)) * (nin + nout);
  }
  for (std::size_t j = 0; j < h; ++j) {
    poly_[j] = mapped_[j];
    if (!poly_[j].allFinite()) return 0;
  }
  return h;
}

ConeResult ConeHullBuilder::build_polygon(std::span<const geo::Pixel> corners, double start_range_m,
                                          geo::Polytope& out) {
  // Footprint polygon: Minkowski sum with the pixel square, exact in doubled coordinates. A
  // silhouette as hull2d gives it (the usual input) is summed by merging edges in O(n); any
  // other pixel set (degenerate silhouettes of 1 or 2 corners, arbitrary input) through hull2d
  // of its 4n footprint corners. Both give the same polygon for the same input.
  std::size_t e = 0;
  if (hull2d_polygon(corners)) {
    e = footprint_sum(corners, expand_out_);
  } else {
    std::size_t n = 0;
    for (const geo::Pixel& p : corners) {
      for (int c = 0; c < 4; ++c) {
        const int sx = (c == 1 || c == 2) ? 1 : -1;
        const int sy = c >= 2 ? 1 : -1;
        expand_in_[n++] = {2 * p.x + sx, 2 * p.y + sy};
      }
    }
    e = geo::hull2d(std::span<geo::Pixel>(expand_in_.data(), n),
                    std::span<geo::Pixel>(expand_out_.data(), n + 1));
  }
  const std::size_t m =
      e >= 3 ? map_polygon(std::span<const geo::Pixel>(expand_out_.data(), e)) : 0;
  if (m < 3) return safe_state(ConeStatus::kBadInput, out);
  if (out.vertex_capacity() < 2 * m || out.plane_capacity() < m + 2)
    return safe_state(ConeStatus::kNoCapacity, out);

  double max_n2 = 0.0;
  Vec2 centroid = Vec2::Zero();
  for (std::size_t i = 0; i < m; ++i) {
    max_n2 = std::max(max_n2, poly_[i].squaredNorm());
    centroid += poly_[i];
  }
  centroid /= static_cast<double>(m);
  const double start = std::isfinite(start_range_m) && start_range_m > 0.0 ? start_range_m : 0.0;
  ConeResult r;
  r.status = ConeStatus::kOk;
  r.corners = static_cast<std::uint32_t>(m);
  r.z_near = std::max(camera_.near_m, start / std::sqrt(1.0 + max_n2));
  r.z_far = std::max(z_far_, r.z_near);

  const geo::Mat3 rot = camera_.camera_to_world.linear();
  const Vec3 t = camera_.camera_to_world.translation();
  out.clear();
  for (const double z : {r.z_near, r.z_far})
    for (std::size_t i = 0; i < m; ++i)
      out.push_vertex(rot * Vec3(poly_[i].x() * z, poly_[i].y() * z, z) + t);
  const Vec3 inner(centroid.x(), centroid.y(), 1.0);
  for (std::size_t i = 0; i < m; ++i) {
    const Vec3 a(poly_[i].x(), poly_[i].y(), 1.0);
    const Vec3 b(poly_[(i + 1) % m].x(), poly_[(i + 1) % m].y(), 1.0);
    Vec3 nrm = a.cross(b).normalized();
    if (nrm.dot(inner) > 0.0) nrm = -nrm;
    const Vec3 nw = rot * nrm;
    out.push_plane({nw, nw.dot(t)});  // through the focal point
  }
  const Vec3 axis = rot.col(2);
  out.push_plane({-axis, -r.z_near - axis.dot(t)});
  out.push_plane({axis, r.z_far + axis.dot(t)});
  return r;
}

std::size_t write_vertices(const geo::Polytope& hull, std::span<wire::Point3f> out) {
  const std::span<const Vec3> v = hull.vertices();
  if (out.size() < v.size()) return 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    out[i] = {static_cast<float>(v[i].x()), static_cast<float>(v[i].y()),
              static_cast<float>(v[i].z())};
  return v.size();
}

}  // namespace vigil::pipeline
