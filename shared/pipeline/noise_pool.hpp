#pragma once
// A.a depth, start-up: each pixel's learned noise pooled with that of the pixels of similar
// amplitude.
//
// Why: a pixel's robust sigma from N training frames (1.4826 x MAD) scatters by 1.166 / sqrt(N)
// about its true value: 15 % at the default 64 frames. The segmentation threshold k sigma then
// lies near k (1 - 0.15) sigma on one pixel in six, and those pixels make most of the false
// foreground: on the demo's PMDs (empty cell, 200 frames each) 4.1 false pixels per frame, 88 %
// of them only 2 to 4 true sigmas in front of the background; Gaussian noise at a 4 sigma
// threshold gives 0.6. The other side of the scatter is a threshold above k sigma: an object seen
// later than the rule says. A time-of-flight pixel's noise is set by its amplitude
// (range_noise.hpp: sigma = sigma_1 / amplitude), so the thousands of pixels of similar amplitude
// estimate it with a scatter of a percent.
//
// How: pixels with a known background and a usable amplitude are binned by log amplitude
// (bins_per_decade). In a bin, x_i = sigma_i * min(A_i, 1)^exponent is the model's constant
// (exponent 1 for range noise, 0 for amplitude noise); its value c is the mean of the x_i that lie
// within band_sigmas standard errors of the bin's median (a pixel noisier than the model, e.g. at
// a static depth edge, does not pull it up). Each pixel whose own estimate is consistent with
// c / A^exponent (within band_sigmas of its standard error 1.166 / sqrt(its valid samples)) takes
// that value (at least the floor); one that is not keeps its own: it is noisier (fewer false
// positives from it) or quieter (its objects are not seen later) than its amplitude says. Bins
// with fewer than min_bin_pixels pixels, and pixels outside the bins, keep their own estimate.
#include <cstdint>
#include <span>

namespace vigil::pipeline {

// Standard error of 1.4826 x MAD as an estimate of a Gaussian's sigma, relative, times
// sqrt(samples) (the MAD's efficiency is 0.3675 of the standard deviation's).
inline constexpr double kMadRelativeError = 1.1664;

struct NoisePoolParams {
  double exponent = 1.0;        // sigma ~ c / amplitude^exponent within a bin
  int bins_per_decade = 10;     // bin width: a factor 1.26 in amplitude
  float min_amplitude = 1e-3f;  // lower amplitudes are not pooled (the bins span it..1)
  int min_bin_pixels = 64;      // a bin with fewer pixels is not pooled
  double band_sigmas = 3.0;     // consistency band, in standard errors of the estimate
};

struct NoisePoolStats {
  bool ok = false;           // false: spans of different sizes or invalid params (nothing changed)
  std::uint32_t pooled = 0;  // pixels that took their bin's value
  std::uint32_t kept = 0;    // eligible pixels that kept their own (inconsistent, or thin bin)
  int bins = 0;              // bins with enough pixels
};

// sigma: the learned noise per pixel (replaced in place); amplitude: the learned background
// amplitude; samples: valid training samples per pixel (pixels with fewer than min_samples, a
// sigma that is not finite and > 0, or an amplitude below min_amplitude are left alone); floor:
// the smallest sigma written. Start-up only: allocates O(pixels). O(pixels + bins).
NoisePoolStats pool_noise(std::span<float> sigma, std::span<const float> amplitude,
                          std::span<const std::uint16_t> samples, int min_samples, float floor,
                          const NoisePoolParams& params = {});

}  // namespace vigil::pipeline
