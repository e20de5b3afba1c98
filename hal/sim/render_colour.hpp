#pragma once
// Colour camera rendering: shaded primitives over a textured background, mosaiced to an 8-bit
// RGGB Bayer frame with sensor noise and a small global illumination change, plus ground truth.
#include <cstdint>
#include <vector>

#include "hal/sim/frames.hpp"
#include "hal/sim/raycast.hpp"
#include "hal/sim/scene.hpp"
#include "shared/camera/camera_model.hpp"

namespace vigil::sim {

// Sensor noise and illumination change. Per pixel, with signal s in DN after the gain:
//   noise sigma = sqrt(read_noise_dn^2 + shot_noise_dn2_per_dn * s)   (read + photon noise)
// Global illumination gain of a frame (flicker and daylight drift):
//   gain = 1 + drift_amplitude sin(2 pi time_s / drift_period_s) + clamp(flicker_sigma g, 3 sigma)
// with g a standard normal drawn from the frame seed. Defaults stay within +-5 %.
struct ColourNoise {
  double read_noise_dn = 1.0;
  double shot_noise_dn2_per_dn = 0.05;  // 1 / conversion gain: about 20 e-/DN
  double drift_amplitude = 0.03;
  double drift_period_s = 20.0;
  double flicker_sigma = 0.005;
};

// Scene lighting: Lambert + ambient under one distant light from above. A primitive's linear
// albedo a (0..255 per channel) gives exposure * a * (ambient + diffuse * max(0, n . L)) DN.
// Textured primitives (floor, walls) are modulated by a checker of checker_size_m squares
// (dark squares at checker_dark) and a grain of grain_size_m cells (+-grain_amplitude), both in
// the primitive's own frame so that a moving textured object carries its texture.
struct ColourLighting {
  geo::Vec3 toward_light = geo::Vec3(0.3, 0.2, 1.0);  // normalised by the renderer
  double ambient = 0.3;
  double diffuse = 0.7;
  double exposure = 0.85;  // headroom for the gain: the brightest surface stays below 255
  double checker_size_m = 0.25;
  double checker_dark = 0.55;
  double grain_size_m = 0.05;
  double grain_amplitude = 0.1;
};

class ColourRenderer {
 public:
  // Precomputes the per-pixel world rays and the shaded static background (noise-free value of
  // each pixel's Bayer channel, range and truth) from scene_statics.static_primitives. Throws
  // std::invalid_argument for invalid intrinsics, pose, noise, lighting or geometry.
  ColourRenderer(const cam::CameraModel& cam, const Scene& scene_statics, const ColourNoise& noise,
                 const ColourLighting& lighting = {});

  // Renders scene.dynamic_primitives over the background into an RGGB mosaic (row 0: R G R G,
  // row 1: G B G B). Deterministic for (frame_seed, time_s). No heap allocation; each dynamic
  // primitive is tested only inside its projected screen rectangle. Throws
  // std::invalid_argument when out's size does not match the camera, for invalid geometry, or
  // beyond kMaxDynamicPrimitives dynamic primitives.
  void render(const Scene& scene, std::uint64_t frame_seed, double time_s,
              BayerFrameView out) const;

  // The global illumination gain render() applies for this frame.
  double illumination_gain(std::uint64_t frame_seed, double time_s) const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Background {
    float range = 0.0f;  // +inf when nothing is hit
    float value = 0.0f;  // noise-free DN of this pixel's Bayer channel, before the gain
    std::uint16_t truth = kTruthNone;
  };

  double shade(const PreparedPrimitive& p, const geo::Vec3& dir, double t, int channel) const;
  double texture(const PreparedPrimitive& p, const geo::Vec3& dir, double t) const;

  int width_ = 0;
  int height_ = 0;
  ColourNoise noise_;
  ColourLighting lighting_;
  geo::Vec3 origin_ = geo::Vec3::Zero();
  ScreenBounds bounds_;
  std::vector<geo::Vec3> rays_;
  std::vector<Background> background_;
};

}  // namespace vigil::sim
