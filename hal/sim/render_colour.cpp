#include "hal/sim/render_colour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hal/sim/camera_rays.hpp"
#include "hal/sim/rng.hpp"

namespace vigil::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kGainStream = 0x8CB92BA72F3D8DD7ull;

// RGGB: 0 = red, 1 = green, 2 = blue.
int bayer_channel(int x, int y) {
  return (y & 1) == 0 ? ((x & 1) == 0 ? 0 : 1) : ((x & 1) == 0 ? 1 : 2);
}

void check_noise(const ColourNoise& n) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("ColourNoise: ") + what);
  };
  require(std::isfinite(n.read_noise_dn) && n.read_noise_dn >= 0.0, "read_noise_dn must be >= 0");
  require(std::isfinite(n.shot_noise_dn2_per_dn) && n.shot_noise_dn2_per_dn >= 0.0,
          "shot_noise_dn2_per_dn must be >= 0");
  require(std::isfinite(n.drift_amplitude) && n.drift_amplitude >= 0.0 && n.drift_amplitude < 0.5,
          "drift_amplitude must be in [0, 0.5)");
  require(std::isfinite(n.drift_period_s) && n.drift_period_s > 0.0, "drift_period_s must be > 0");
  require(std::isfinite(n.flicker_sigma) && n.flicker_sigma >= 0.0 && n.flicker_sigma < 0.1,
          "flicker_sigma must be in [0, 0.1)");
}

void check_lighting(const ColourLighting& l) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("ColourLighting: ") + what);
  };
  require(l.toward_light.allFinite() && l.toward_light.norm() > 0.0,
          "toward_light must be finite and non-zero");
  require(std::isfinite(l.ambient) && l.ambient >= 0.0, "ambient must be >= 0");
  require(std::isfinite(l.diffuse) && l.diffuse >= 0.0, "diffuse must be >= 0");
  require(std::isfinite(l.exposure) && l.exposure >= 0.0, "exposure must be >= 0");
  require(std::isfinite(l.checker_size_m) && l.checker_size_m > 0.0, "checker_size_m must be > 0");
  require(std::isfinite(l.checker_dark) && l.checker_dark >= 0.0, "checker_dark must be >= 0");
  require(std::isfinite(l.grain_size_m) && l.grain_size_m > 0.0, "grain_size_m must be > 0");
  require(std::isfinite(l.grain_amplitude) && l.grain_amplitude >= 0.0 && l.grain_amplitude <= 1.0,
          "grain_amplitude must be in [0, 1]");
}

std::int64_t cell(double v, double size) {
  const double c = std::floor(v / size);
  return static_cast<std::int64_t>(std::clamp(c, -1e15, 1e15));
}

}  // namespace

ColourRenderer::ColourRenderer(const cam::CameraModel& cam, const Scene& scene_statics,
                               const ColourNoise& noise, const ColourLighting& lighting)
    : width_(cam.intrinsics.width),
      height_(cam.intrinsics.height),
      noise_(noise),
      lighting_(lighting),
      origin_(cam.focal_point()),
      bounds_(cam) {  // validates intrinsics and pose
  check_noise(noise_);
  check_lighting(lighting_);
  lighting_.toward_light.normalize();

  const std::vector<PreparedPrimitive> statics =  // start-up only
      prepare_statics(scene_statics.static_primitives, origin_);

  rays_ = unit_pixel_rays(cam, "ColourRenderer");
  background_.resize(rays_.size());
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      double best = kInf;
      const PreparedPrimitive* hit = nullptr;
      for (const PreparedPrimitive& p : statics) {
        const double t = hit_distance(p, rays_[i]);
        if (t < best) {
          best = t;
          hit = &p;
        }
      }
      Background& b = background_[i];
      b.range = static_cast<float>(best);
      if (hit != nullptr) {
        b.value = static_cast<float>(shade(*hit, rays_[i], best, bayer_channel(x, y)));
        b.truth = hit->truth_id;
      }
    }
  }
}

double ColourRenderer::texture(const PreparedPrimitive& p, const geo::Vec3& dir, double t) const {
  // Evaluate just inside the surface so a face lying on a cell boundary gets one cell.
  geo::Vec3 q = local_point(p, dir, t);
  q -= 1e-6 * local_normal(p, q);
  const double s = lighting_.checker_size_m;
  const std::int64_t parity = (cell(q.x(), s) + cell(q.y(), s) + cell(q.z(), s)) & 1;
  const double checker = parity == 0 ? 1.0 : lighting_.checker_dark;
  const double g = lighting_.grain_size_m;
  std::uint64_t h = static_cast<std::uint64_t>(cell(q.x(), g)) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(cell(q.y(), g)) * 0xC2B2AE3D27D4EB4Full;
  h ^= static_cast<std::uint64_t>(cell(q.z(), g)) * 0x165667B19E3779F9ull;
  const double u = static_cast<double>(splitmix64(h) >> 11) * 0x1.0p-53;  // [0, 1)
  return checker * (1.0 + lighting_.grain_amplitude * (2.0 * u - 1.0));
}

double ColourRenderer::shade(const PreparedPrimitive& p, const geo::Vec3& dir, double t,
                             int channel) const {
  const geo::Vec3 n = surface_normal(p, dir, t);
  const double lambert = std::max(0.0, n.dot(lighting_.toward_light));
  double v =
      lighting_.exposure * p.albedo[channel] * (lighting_.ambient + lighting_.diffuse * lambert);
  if (p.textured) v *= texture(p, dir, t);
  return v;
}

double ColourRenderer::illumination_gain(std::uint64_t frame_seed, double time_s) const {
  const double drift =
      noise_.drift_amplitude * std::sin(2.0 * std::numbers::pi * time_s / noise_.drift_period_s);
  Rng rng(frame_seed ^ kGainStream);
  const double flicker = std::clamp(rng.gaussian(), -3.0, 3.0) * noise_.flicker_sigma;
  return 1.0 + (std::isfinite(drift) ? drift : 0.0) + flicker;
}

void ColourRenderer::render(const Scene& scene, std::uint64_t frame_seed, double time_s,
                            BayerFrameView out) const {
  constexpr const char* kWho = "ColourRenderer::render";
  check_frame_size(kWho, out.width, out.height, width_, height_);
  check_frame_span(kWho, out.raw.size(), rays_.size(), "raw");
  check_frame_span(kWho, out.truth.size(), rays_.size(), "truth");

  FramePrimitives dyn;
  dyn.build(scene.dynamic_primitives, origin_, bounds_, 0);
  RowPrimitives row;
  Rng rng(frame_seed);
  const double gain = illumination_gain(frame_seed, time_s);
  const double read2 = noise_.read_noise_dn * noise_.read_noise_dn;
  const double shot = noise_.shot_noise_dn2_per_dn;

  for (int y = 0; y < height_; ++y) {
    row.build(dyn, y);
    const std::size_t base = static_cast<std::size_t>(y) * width_;
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = base + x;
      const Background& bg = background_[i];
      double value = bg.value;
      std::uint16_t truth = bg.truth;
      if (x >= row.x0 && x <= row.x1) {
        const geo::Vec3& d = rays_[i];
        double best = bg.range;
        const PreparedPrimitive* hit = nullptr;
        for (std::size_t j = 0; j < row.count; ++j) {
          const std::size_t k = row.index[j];
          if (x < dyn.rect[k].x0 || x > dyn.rect[k].x1) continue;
          const double t = hit_distance(dyn.prim[k], d);
          if (t < best) {
            best = t;
            hit = &dyn.prim[k];
          }
        }
        if (hit != nullptr) {
          value = shade(*hit, d, best, bayer_channel(x, y));
          truth = hit->truth_id;
        }
      }
      double v = gain * value;
      v += std::sqrt(read2 + shot * std::max(v, 0.0)) * rng.gaussian();
      v = std::clamp(v, 0.0, 255.0);
      out.raw[i] = static_cast<std::uint8_t>(v + 0.5);
      out.truth[i] = truth;
    }
  }
}

}  // namespace vigil::sim
