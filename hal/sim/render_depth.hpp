#pragma once
// PMD time-of-flight depth rendering: what a PMD vision 19k delivers for a scene, with its
// failure modes (range noise, invalid pixels, flying pixels at depth edges) and ground truth.
#include <cstdint>
#include <span>
#include <vector>

#include "hal/sim/frames.hpp"
#include "hal/sim/raycast.hpp"
#include "hal/sim/rng.hpp"
#include "hal/sim/scene.hpp"
#include "shared/camera/camera_model.hpp"

namespace vigil::sim {

// Sensor model. Amplitude (normalised, saturating at 1) of a surface of reflectivity rho seen at
// incidence angle theta and range r:  A = rho cos(theta) (reference_range_m / r)^2.
// Range noise is photon-limited phase noise, Gaussian with sigma = range_sigma_m / A, so it
// grows with r^2 and falls with reflectivity and cos(theta). A pixel is invalid (valid = 0,
// range 0) when nothing is hit, beyond the unambiguous range (the real sensor would wrap
// around), closer than min_range_m (saturation), at incidence beyond max_incidence_rad, or when
// A < min_amplitude. Defaults are of the order of the PMD vision 19k's data sheet (about 1 cm at
// 2 m on white, a few cm on grey at 4 m).
struct PmdNoise {
  double range_sigma_m = 0.005;      // noise sigma at amplitude 1
  double reference_range_m = 2.0;    // white target, normal incidence: amplitude 1 at this range
  double unambiguous_range_m = 7.5;  // 20 MHz modulation: c / (2 f)
  double min_range_m = 0.1;          // closer: saturated
  double min_amplitude = 0.03;       // the confidence flag's threshold
  double max_incidence_rad = 1.3962634015954636;  // 80 degrees
  // Flying pixels: where the ideal ranges of 4-neighbours seeing different primitives (or one
  // nothing) differ by more than edge_threshold_m, the near surface's silhouette crosses the
  // footprint of one of the two (a ray through their common border tells which): that pixel
  // straddles a depth edge. With probability flying_pixel_probability it integrates its
  // footprint instead of its centre ray: 2x2 jittered sub-pixel rays whose returns add as
  // phasors (amplitude, phase 2 pi r / unambiguous range), as the sensor's correlation does. A
  // footprint wholly on the centre's surface keeps the centre-ray return; one across the edge
  // gives a range between foreground and background.
  double edge_threshold_m = 0.05;
  double flying_pixel_probability = 1.0;
};

class DepthRenderer {
 public:
  // Precomputes the per-pixel world rays and the static background seen through them (range,
  // amplitude, validity, truth) from scene_statics.static_primitives (dynamic ones are ignored
  // here). Throws std::invalid_argument for invalid intrinsics, pose, noise or geometry.
  DepthRenderer(const cam::CameraModel& cam, const Scene& scene_statics, const PmdNoise& noise);

  // Renders scene.dynamic_primitives over the precomputed background (scene.static_primitives
  // are not re-read: the background is static by definition). Deterministic for a given
  // frame_seed. No heap allocation. Each dynamic primitive is tested only inside its projected
  // screen rectangle. Throws std::invalid_argument when out's size does not match the camera,
  // for invalid geometry, or beyond kMaxDynamicPrimitives dynamic primitives.
  // Cost: O(pixels + sum of the primitives' rectangle areas + edge pixels x primitives).
  void render(const Scene& scene, std::uint64_t frame_seed, DepthFrameView out) const;

  int width() const { return width_; }
  int height() const { return height_; }
  const PmdNoise& noise() const { return noise_; }

 private:
  struct Background {
    float range = 0.0f;  // ideal range; +inf when nothing is hit
    float amplitude = 0.0f;
    std::uint16_t prim = kNoPrimitive;  // index into statics_
    std::uint8_t flags = 0;             // kInvalidGeometry when the centre ray cannot be measured
  };
  struct Return {  // one ray's ideal return
    double range = 0.0;
    double amplitude = 0.0;  // unclamped
    std::uint16_t prim = kNoPrimitive;
    std::uint8_t flags = 0;
  };

  Return evaluate(double t, double cos_incidence, float reflectivity) const;
  // Closest of the candidate primitives (per-frame numbering, below) along dir, at t.
  std::uint16_t closest(const geo::Vec3& dir, const FramePrimitives& dyn,
                        std::span<const std::uint16_t> candidates, double& t) const;
  // The return of primitive `index` hit at t along dir.
  Return returned(std::uint16_t index, const FramePrimitives& dyn, const geo::Vec3& dir,
                  double t) const;
  // Footprint of an edge pixel: 2x2 jittered sub-pixel rays, returns added as phasors.
  void mix_footprint(int x, int y, const FramePrimitives& dyn,
                     std::span<const std::uint16_t> prim_image, Rng& rng, double& range,
                     double& amplitude, bool& beyond) const;
  geo::Vec3 subpixel_ray(double px, double py) const;
  // Per-frame primitive numbering: statics 0..S-1, then the frame's dynamic ones.
  std::uint16_t truth_of(std::uint16_t prim, const FramePrimitives& dyn) const;
  const PreparedPrimitive& primitive(std::uint16_t index, const FramePrimitives& dyn) const;

  static constexpr std::uint16_t kNoPrimitive = 0xFFFF;
  static constexpr std::size_t kMaxStatics = kNoPrimitive - kMaxDynamicPrimitives;

  int width_ = 0;
  int height_ = 0;
  PmdNoise noise_;
  double cos_max_incidence_ = 0.0;
  geo::Vec3 origin_ = geo::Vec3::Zero();
  ScreenBounds bounds_;
  std::vector<geo::Vec3> rays_;  // unit world direction per pixel, row-major
  std::vector<Background> background_;
  std::vector<PreparedPrimitive> statics_;  // for the sub-pixel rays of edge pixels
};

}  // namespace vigil::sim
