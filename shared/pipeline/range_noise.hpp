#pragma once
// Range noise of a PMD time-of-flight pixel: one model for every step that asks how far a
// measured range may lie from the truth. Photon-limited phase noise, Gaussian with
// sigma = sigma_at_unit_amplitude_m / amplitude (hal/sim render_depth.hpp PmdNoise: amplitude
// rho cos(theta) (2 m / r)^2, so sigma grows with r^2 and falls with reflectivity), the
// amplitude taken at most 1 (a saturated pixel is no better than one at amplitude 1).
// Users: B.a (robot_render.hpp: a pixel within k sigma in front of the robot may see the robot)
// and A.d (cone_hull.hpp: an object's surface may lie k sigma in front of its measured range).
#include <algorithm>
#include <limits>

namespace vigil::pipeline {

// PMD vision 19k order (hal/sim PmdNoise::range_sigma_m's default): 5 mm at amplitude 1.
inline constexpr float kPmdSigmaAtUnitAmplitudeM = 0.005f;

// sigma (metres) of a pixel with normalised amplitude `amplitude`: sigma_at_unit_amplitude_m /
// min(amplitude, 1); +infinity when the amplitude is not usable (<= 0 or NaN). O(1).
inline float range_sigma(float amplitude, float sigma_at_unit_amplitude_m) {
  if (!(amplitude > 0.0f)) return std::numeric_limits<float>::infinity();
  return sigma_at_unit_amplitude_m / std::min(amplitude, 1.0f);
}

// k sigma of a pixel, bounded to [lo, hi]: k_sigma_unit_m (k x sigma_at_unit_amplitude_m) /
// min(amplitude, 1), clamped; an unusable amplitude (<= 0 or NaN) gives hi, the widest. The one
// formula B.a and A.d share (these very float operations). Requires 0 <= lo <= hi. O(1).
inline float noise_tolerance(float amplitude, float k_sigma_unit_m, float lo, float hi) {
  return amplitude > 0.0f ? std::clamp(k_sigma_unit_m / std::min(amplitude, 1.0f), lo, hi) : hi;
}

// The same without an amplitude image: the fixed sigma (sigma_at_unit_amplitude_m), i.e. the
// tolerance at amplitude 1. O(1).
inline float fixed_noise_tolerance(float k_sigma_unit_m, float lo, float hi) {
  return noise_tolerance(1.0f, k_sigma_unit_m, lo, hi);
}

}  // namespace vigil::pipeline
