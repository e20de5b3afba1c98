#include "hal/sim/render_depth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hal/sim/camera_rays.hpp"

namespace vigil::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint8_t kInvalidGeometry = 1;  // centre ray: nothing, too near/far, grazing
constexpr std::uint8_t kEdge = 2;             // pixel straddles a depth discontinuity
constexpr std::uint64_t kEdgeStream = 0xD1B54A32D192ED03ull;  // separates the two RNG streams

void check_noise(const PmdNoise& n) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("PmdNoise: ") + what);
  };
  require(std::isfinite(n.range_sigma_m) && n.range_sigma_m >= 0.0,
          "range_sigma_m must be finite and >= 0");
  require(std::isfinite(n.reference_range_m) && n.reference_range_m > 0.0,
          "reference_range_m must be finite and > 0");
  require(std::isfinite(n.unambiguous_range_m) && n.unambiguous_range_m > 0.0,
          "unambiguous_range_m must be finite and > 0");
  require(
      std::isfinite(n.min_range_m) && n.min_range_m >= 0.0 && n.min_range_m < n.unambiguous_range_m,
      "min_range_m must be in [0, unambiguous_range_m)");
  require(std::isfinite(n.min_amplitude) && n.min_amplitude > 0.0 && n.min_amplitude <= 1.0,
          "min_amplitude must be in (0, 1]");
  require(n.max_incidence_rad >= 0.0 && n.max_incidence_rad <= 0.5 * std::numbers::pi,
          "max_incidence_rad must be in [0, pi/2]");
  require(std::isfinite(n.edge_threshold_m) && n.edge_threshold_m > 0.0,
          "edge_threshold_m must be finite and > 0");
  require(n.flying_pixel_probability >= 0.0 && n.flying_pixel_probability <= 1.0,
          "flying_pixel_probability must be in [0, 1]");
}

}  // namespace

DepthRenderer::DepthRenderer(const cam::CameraModel& cam, const Scene& scene_statics,
                             const PmdNoise& noise)
    : width_(cam.intrinsics.width),
      height_(cam.intrinsics.height),
      noise_(noise),
      origin_(cam.focal_point()),
      bounds_(cam) {  // validates intrinsics and pose
  check_noise(noise_);
  cos_max_incidence_ = std::cos(noise_.max_incidence_rad);
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);

  if (scene_statics.static_primitives.size() > kMaxStatics)
    throw std::invalid_argument("DepthRenderer: more than " + std::to_string(kMaxStatics) +
                                " static primitives");
  statics_ = prepare_statics(scene_statics.static_primitives, origin_);

  rays_ = unit_pixel_rays(cam, "DepthRenderer");
  background_.resize(n);
  const FramePrimitives none{};
  std::vector<std::uint16_t> all_statics(statics_.size());  // start-up only
  for (std::size_t s = 0; s < all_statics.size(); ++s)
    all_statics[s] = static_cast<std::uint16_t>(s);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      double t = 0.0;
      const std::uint16_t hit = closest(rays_[i], none, all_statics, t);
      const Return r = returned(hit, none, rays_[i], t);
      Background& b = background_[i];
      b.range = static_cast<float>(r.range);
      b.amplitude = static_cast<float>(std::min(r.amplitude, 1.0));
      b.flags = r.flags;
      b.prim = r.prim;
    }
  }
}

DepthRenderer::Return DepthRenderer::evaluate(double t, double cos_incidence,
                                              float reflectivity) const {
  Return r;
  r.range = t;
  if (!std::isfinite(t)) {
    r.flags = kInvalidGeometry;
    return r;
  }
  const double c = std::max(cos_incidence, 0.0);
  if (t > 0.0) {
    const double q = noise_.reference_range_m / t;
    r.amplitude = static_cast<double>(reflectivity) * c * q * q;
  } else {
    r.amplitude = 1.0;  // the lens is covered: saturated
  }
  if (t > noise_.unambiguous_range_m || t < noise_.min_range_m || c < cos_max_incidence_)
    r.flags = kInvalidGeometry;
  return r;
}

const PreparedPrimitive& DepthRenderer::primitive(std::uint16_t index,
                                                  const FramePrimitives& dyn) const {
  return index < statics_.size() ? statics_[index] : dyn.prim[index - statics_.size()];
}

std::uint16_t DepthRenderer::closest(const geo::Vec3& dir, const FramePrimitives& dyn,
                                     std::span<const std::uint16_t> candidates, double& t) const {
  t = kInf;
  std::uint16_t index = kNoPrimitive;
  for (const std::uint16_t c : candidates) {
    const double tc = hit_distance(primitive(c, dyn), dir);
    if (tc < t) {
      t = tc;
      index = c;
    }
  }
  return index;
}

DepthRenderer::Return DepthRenderer::returned(std::uint16_t index, const FramePrimitives& dyn,
                                              const geo::Vec3& dir, double t) const {
  if (index == kNoPrimitive) return evaluate(kInf, 0.0, 0.0f);
  const PreparedPrimitive& hit = primitive(index, dyn);
  Return r = evaluate(t, -surface_normal(hit, dir, t).dot(dir), hit.reflectivity);
  r.prim = index;
  return r;
}

std::uint16_t DepthRenderer::truth_of(std::uint16_t prim, const FramePrimitives& dyn) const {
  if (prim < statics_.size()) return statics_[prim].truth_id;
  const std::size_t k = prim - statics_.size();
  return k < dyn.count ? dyn.prim[k].truth_id : kTruthNone;
}

geo::Vec3 DepthRenderer::subpixel_ray(double px, double py) const {
  // Bilinear blend of the four nearest centre rays (the distortion is smooth at this scale).
  // px, py >= -0.5: truncation of (p + 1) is floor(p) + 1 (std::floor is a libm call on the
  // x86-64 baseline).
  const int x0 = std::clamp(static_cast<int>(px + 1.0) - 1, 0, std::max(width_ - 2, 0));
  const int y0 = std::clamp(static_cast<int>(py + 1.0) - 1, 0, std::max(height_ - 2, 0));
  const int x1 = std::min(x0 + 1, width_ - 1);
  const int y1 = std::min(y0 + 1, height_ - 1);
  const double fx = px - x0;
  const double fy = py - y0;
  auto ray = [this](int x, int y) -> const geo::Vec3& {
    return rays_[static_cast<std::size_t>(y) * width_ + x];
  };
  const geo::Vec3 d = (1 - fx) * (1 - fy) * ray(x0, y0) + fx * (1 - fy) * ray(x1, y0) +
                      (1 - fx) * fy * ray(x0, y1) + fx * fy * ray(x1, y1);
  return d.normalized();
}

void DepthRenderer::mix_footprint(int x, int y, const FramePrimitives& dyn,
                                  std::span<const std::uint16_t> prim_image, Rng& rng,
                                  double& range, double& amplitude, bool& beyond) const {
  // Candidates: the primitives the centre rays of the 3x3 neighbourhood hit. The footprint
  // lies between those rays; a part thinner than a pixel that no centre ray sees is missed, as
  // it is by the centre-ray image itself.
  std::array<std::uint16_t, 9> candidates{};
  std::size_t count = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int xn = std::clamp(x + dx, 0, width_ - 1);
      const int yn = std::clamp(y + dy, 0, height_ - 1);
      const std::uint16_t c = prim_image[static_cast<std::size_t>(yn) * width_ + xn];
      if (c == kNoPrimitive) continue;
      if (std::find(candidates.begin(), candidates.begin() + count, c) ==
          candidates.begin() + count)
        candidates[count++] = c;
    }
  }
  const std::span<const std::uint16_t> list(candidates.data(), count);

  std::array<geo::Vec3, 4> dirs;
  std::array<double, 4> ts{};
  std::array<std::uint16_t, 4> hits{};
  const std::uint16_t centre = prim_image[static_cast<std::size_t>(y) * width_ + x];
  bool one_surface = true;
  for (int k = 0; k < 4; ++k) {
    const double ox = 0.5 * ((k & 1) + rng.uniform()) - 0.5;  // stratified jitter, 2x2
    const double oy = 0.5 * ((k >> 1) + rng.uniform()) - 0.5;
    dirs[k] = subpixel_ray(x + ox, y + oy);
    hits[k] = closest(dirs[k], dyn, list, ts[k]);
    one_surface = one_surface && hits[k] == centre;
  }
  beyond = false;
  if (one_surface) return;  // the footprint lies on the centre's surface: its return stands

  const double ru = noise_.unambiguous_range_m;
  const double to_phase = 2.0 * std::numbers::pi / ru;
  double re = 0.0;
  double im = 0.0;
  for (int k = 0; k < 4; ++k) {
    if (hits[k] == kNoPrimitive) continue;  // nothing returns light
    const Return s = returned(hits[k], dyn, dirs[k], ts[k]);
    beyond = beyond || s.range > ru;
    const double a = std::min(s.amplitude, 1.0);  // each sub-area saturates on its own
    re += a * std::cos(to_phase * s.range);
    im += a * std::sin(to_phase * s.range);
  }
  amplitude = 0.25 * std::sqrt(re * re + im * im);
  double r = std::atan2(im, re) / to_phase;
  if (r < 0.0) r += ru;
  range = r;
}

void DepthRenderer::render(const Scene& scene, std::uint64_t frame_seed, DepthFrameView out) const {
  constexpr const char* kWho = "DepthRenderer::render";
  check_frame_size(kWho, out.width, out.height, width_, height_);
  const std::size_t n = rays_.size();
  check_frame_span(kWho, out.range_m.size(), n, "range_m");
  check_frame_span(kWho, out.amplitude.size(), n, "amplitude");
  check_frame_span(kWho, out.valid.size(), n, "valid");
  check_frame_span(kWho, out.truth.size(), n, "truth");

  FramePrimitives dyn;
  dyn.build(scene.dynamic_primitives, origin_, bounds_, 0);

  // Pass 1: ideal centre-ray returns. Until pass 4, out.valid holds flag bits and out.truth the
  // index of the primitive hit (statics first, then this frame's dynamic ones).
  for (std::size_t i = 0; i < n; ++i) {
    const Background& bg = background_[i];
    out.range_m[i] = bg.range;
    out.amplitude[i] = bg.amplitude;
    out.truth[i] = bg.prim;
    out.valid[i] = bg.flags;
  }
  for (std::size_t k = 0; k < dyn.count; ++k)  // z-buffer, primitive by primitive
    cast_rect(dyn.prim[k], static_cast<std::uint16_t>(statics_.size() + k), dyn.rect[k], width_,
              rays_, out.range_m, out.truth);
  for (std::size_t i = 0; i < n; ++i) {
    if (out.truth[i] == kNoPrimitive || out.truth[i] < statics_.size()) continue;
    const PreparedPrimitive& p = primitive(out.truth[i], dyn);
    const geo::Vec3& d = rays_[i];
    const double t = out.range_m[i];
    const Return r = evaluate(t, -surface_normal(p, d, t).dot(d), p.reflectivity);
    out.amplitude[i] = static_cast<float>(std::min(r.amplitude, 1.0));
    out.valid[i] = r.flags;
  }

  // Pass 2: depth edges of the ideal image. The visible surface of one convex primitive is
  // continuous, so a discontinuity needs a change of primitive (or to nothing, which counts as
  // infinitely far) and a range step. The near surface's silhouette crosses the footprint of
  // one pixel of the pair: a ray through the pixels' common border tells which.
  const float thr = static_cast<float>(noise_.edge_threshold_m);
  auto edge = [&](std::size_t i, std::size_t j) {
    if (out.truth[i] == out.truth[j] || std::abs(out.range_m[i] - out.range_m[j]) <= thr) return;
    const bool i_near = out.range_m[i] < out.range_m[j];
    const std::size_t near = i_near ? i : j;
    const std::size_t far = i_near ? j : i;
    const geo::Vec3 border = (rays_[i] + rays_[j]).normalized();
    const bool on_near = std::isfinite(hit_distance(primitive(out.truth[near], dyn), border));
    out.valid[on_near ? far : near] |= kEdge;
  };
  for (int y = 0; y < height_; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * width_;
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = base + x;
      if (x + 1 < width_) edge(i, i + 1);
      if (y + 1 < height_) edge(i, i + width_);
    }
  }

  // Pass 3: flying pixels, confidence, noise. One Gaussian per pixel from the noise stream
  // whatever happens, so a pixel's noise does not depend on the rest of the image.
  Rng noise_rng(frame_seed);
  Rng edge_rng(frame_seed ^ kEdgeStream);
  const double ru = noise_.unambiguous_range_m;
  for (int y = 0; y < height_; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * width_;
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = base + x;
      const double g = noise_rng.gaussian();
      const std::uint8_t flags = out.valid[i];
      double range = out.range_m[i];
      double amplitude = out.amplitude[i];
      bool beyond = false;
      if ((flags & kEdge) != 0 && edge_rng.uniform() < noise_.flying_pixel_probability) {
        mix_footprint(x, y, dyn, out.truth, edge_rng, range, amplitude, beyond);
      }
      amplitude = std::min(amplitude, 1.0);
      const bool ok =
          (flags & kInvalidGeometry) == 0 && !beyond && amplitude >= noise_.min_amplitude;
      if (ok) {
        range += noise_.range_sigma_m / amplitude * g;
        // A phase: wraps like the sensor's (one step for any realistic noise level).
        if (range < 0.0) range += ru;
        if (range >= ru) range -= ru;
        if (!(range >= 0.0 && range < ru)) {
          range = std::fmod(range, ru);
          if (range < 0.0) range += ru;
        }
      }
      out.range_m[i] = ok ? static_cast<float>(range) : 0.0f;
      out.amplitude[i] = static_cast<float>(amplitude);
      out.valid[i] = ok ? 1 : 0;
    }
  }
  // Pass 4: primitive indices -> truth ids.
  for (std::size_t i = 0; i < n; ++i)
    out.truth[i] = truth_of(out.truth[i], dyn);
}

}  // namespace vigil::sim
