#pragma once
// A.a segmentation of depth (PMD) frames against a per-pixel background model.
//
// Training (start-up): N frames of the empty cell (or of its CAD model rendered, as in the
// paper) give per pixel the median range of the valid samples and the noise as 1.4826 x their
// median absolute deviation (robust to the flying pixels at static depth edges and to a passing
// disturbance, unlike a mean and variance). A pixel valid in fewer than min_valid_frames frames
// has an unknown background. With amplitude, each pixel's noise is then pooled with that of the
// pixels of similar amplitude (noise_pool.hpp): a pixel's own estimate from 64 frames scatters
// by 15 %, and the pixels it underestimates gave most of the false foreground (demo PMDs, empty
// cell with the robot standing, 200 frames each: 4.1 false pixels per frame before, 0.8 after;
// Gaussian noise at 4 sigma gives 0.6. test_segment_sim.cpp's far background: 0.031 % -> 0.006 %).
//
// Per frame, each pixel becomes one of (image.hpp):
//   kInvalid     the sensor flag is 0, or the range is non-finite or <= 0;
//   kForeground  range < background - max(k_sigma * sigma, min_margin_m), or the background is
//                unknown (a valid return where the empty cell gave none is something new: the
//                conservative reading), or (use_amplitude) the amplitude differs from the
//                background's by more than amplitude_k_sigma * sigma_A + amplitude_rel_tolerance
//                * background amplitude;
//   kBackground  otherwise, including ranges beyond the background (nothing stands in front).
// Then the mask morphology (closing by default).
//
// Why amplitude: the range margin is what an object must stand out of the background to be seen
// by range alone, and at the PMD's noise (several cm on a grey floor at 4 m) that leaves the part
// of an object near the surface behind it (feet on the floor, a silhouette against a near wall,
// mixed "flying" pixels at its border) as background. The amplitude (the sensor's near-infrared
// intensity image) still changes there: other reflectivity, other incidence, or two surfaces
// mixed in one pixel. Like the colour camera's test it only adds foreground. Its noise is the
// same I/Q noise as the range's: sigma_A ~ sigma_r(A = 1) * 2 pi / unambiguous range, about 0.004
// for the PMD vision 19k, the floor of the learned sigma_A (the simulator renders amplitude
// without noise; a real sensor's learned MAD is about this floor). The relative tolerance absorbs
// slow drift of the illumination power.
#include <cstdint>
#include <span>
#include <vector>

#include "shared/pipeline/image.hpp"
#include "shared/pipeline/mask_morphology.hpp"
#include "shared/pipeline/segment_stats.hpp"

namespace vigil::pipeline {

// A PMD frame as the HAL lends it.
struct DepthFrame {
  int width = 0;
  int height = 0;
  std::span<const float> range_m;       // radial range per pixel, row-major
  std::span<const std::uint8_t> valid;  // sensor confidence flag, nonzero = valid
  std::span<const float> amplitude;     // normalised amplitude; may be empty without use_amplitude
};

struct DepthLearnParams {
  int frames = 64;             // training frames; memory 2 x frames x pixels floats while training
  int min_valid_frames = 16;   // fewer valid samples: background unknown
  float min_sigma_m = 0.002f;  // floor of the noise estimate (a quiet pixel has MAD 0)
  float min_sigma_amplitude = 0.004f;  // floor of the amplitude noise (see above)
  bool median3x3 = false;  // filter training frames as DepthSegmentParams::median3x3 will
  // Pool each pixel's range and amplitude noise with that of the pixels of similar amplitude
  // (noise_pool.hpp: range noise ~ 1 / amplitude, amplitude noise constant); needs amplitude.
  bool pool_noise = true;
};

struct DepthBackgroundModel {
  int width = 0;
  int height = 0;
  bool median3x3 = false;                   // learned on 3x3-median-filtered ranges
  std::vector<float> range_m;               // median background range; 0 where unknown
  std::vector<float> sigma_m;               // robust noise; 0 where unknown
  std::vector<std::uint16_t> valid_frames;  // training frames in which the pixel was valid
  // Median and robust noise of the amplitude of the valid samples; empty when the training
  // frames had no amplitude.
  std::vector<float> amplitude;
  std::vector<float> amplitude_sigma;
  int frames = 0;  // training frames used
  int min_valid_frames = 0;
  std::uint32_t pooled_range_sigmas = 0;      // pixels whose range noise is their bin's
  std::uint32_t pooled_amplitude_sigmas = 0;  // ... amplitude noise
  bool known(std::size_t i) const { return valid_frames[i] >= min_valid_frames; }
};

// Collects training frames (start-up only: allocates frames x pixels floats, twice that with
// amplitude: 9.4 MiB for 64 PMD frames; freed with the learner).
class DepthBackgroundLearner {
 public:
  // Throws std::invalid_argument for a non-positive size, frames outside 1..65535,
  // min_valid_frames outside 1..frames, or a negative / non-finite noise floor.
  DepthBackgroundLearner(int width, int height, const DepthLearnParams& params = {});

  // Adds one frame. Throws std::invalid_argument when its shape differs, all frames are in, or
  // it has an amplitude image when the first frame had none (or the other way round).
  void add(const DepthFrame& frame);
  int frames_added() const { return added_; }
  bool full() const { return added_ == params_.frames; }

  // The model from the frames added so far. Throws std::logic_error when none was added.
  DepthBackgroundModel finish() const;

 private:
  int width_ = 0;
  int height_ = 0;
  DepthLearnParams params_;
  int added_ = 0;
  bool with_amplitude_ = false;           // decided by the first frame
  std::vector<float> samples_;            // pixel-major: samples_[i * frames + f]; NaN = invalid
  std::vector<float> amplitude_samples_;  // same layout
  std::vector<float> filtered_;           // median3x3 scratch
};

struct DepthSegmentParams {
  float k_sigma = 4.0f;        // noise multiples an object must stand in front of the background
  float min_margin_m = 0.03f;  // and at least this much
  bool median3x3 = false;      // range_median.hpp: off by default (erodes small objects)
  bool use_amplitude = true;   // the amplitude cue (above); needs amplitude in model and frames
  float amplitude_k_sigma = 4.0f;
  float amplitude_rel_tolerance = 0.05f;
  MorphologyOptions morphology;
};

class DepthSegmenter {
 public:
  // Precomputes the per-pixel thresholds and allocates the scratch (start-up). Throws
  // std::invalid_argument for an empty or inconsistent model, non-finite or negative k_sigma /
  // min_margin_m / amplitude tolerances, a morphology dilate_px outside 0..8, median3x3
  // differing from the model's, or use_amplitude with a model learned without amplitude.
  DepthSegmenter(const DepthBackgroundModel& model, const DepthSegmentParams& params);

  // Classifies every pixel of `frame` into `classes` (same size). A frame of the wrong shape
  // (with use_amplitude: also a missing amplitude image) is rejected (SegmentStats::ok = false,
  // classes all kInvalid if it has the model's shape).
  // Deterministic, no heap: O(pixels).
  SegmentStats segment(const DepthFrame& frame, ImageView<std::uint8_t> classes);

  // Run-time change of the range margin (the gateway's configuration): recomputes the
  // thresholds in place, no heap. Returns false (nothing changed) for a negative or non-finite
  // value. O(pixels).
  bool set_range_margin(float k_sigma, float min_margin_m);

  int width() const { return width_; }
  int height() const { return height_; }
  const DepthSegmentParams& params() const { return params_; }
  const SegmentCounters& counters() const { return counters_; }
  // Per-pixel background range and noise (0 where unknown), for the later steps (A.c, B.a).
  std::span<const float> background_range() const { return background_; }
  std::span<const float> background_sigma() const { return sigma_; }
  // Per-pixel range below which a pixel is foreground by range (+inf where the background is
  // unknown). The ray segment from it to background_range() is the blind layer: an object
  // surface there is not detected by range (only, perhaps, by amplitude), so a consumer that
  // must be complete (C.a) counts that layer as unknown.
  std::span<const float> foreground_threshold() const { return threshold_; }
  // With median3x3: the filtered range the last segment() compared (0 where unusable); empty
  // otherwise (the frame's own range was compared).
  std::span<const float> filtered_range() const { return filtered_; }

 private:
  int width_ = 0;
  int height_ = 0;
  DepthSegmentParams params_;
  std::vector<float> background_;
  std::vector<float> sigma_;
  std::vector<float> threshold_;  // foreground below; +inf where the background is unknown
  std::vector<std::uint32_t> unknown_pixels_;       // background unknown
  std::vector<float> amplitude_lo_, amplitude_hi_;  // background band; foreground outside
  std::vector<float> filtered_;
  MaskMorphology morphology_;
  SegmentCounters counters_;
};

}  // namespace vigil::pipeline
