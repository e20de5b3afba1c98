#pragma once
// A.a segmentation of colour frames (raw 8-bit Bayer RGGB) against a per-site background model,
// robust to small global illumination changes (flicker, daylight drift).
//
// Works on the mosaic itself (no demosaicing): every Bayer site is compared with the background
// of the same site, which is what the sensor measured, at full resolution and without the colour
// interpolation's smearing.
//
// Training (start-up): N frames of the empty cell. Per site the median over the frames gives a
// first reference; each frame's global gain against it is estimated (median ratio, below); the
// background of a site is the median of its gain-normalised samples and its noise 1.4826 x their
// median absolute deviation, floored at min_sigma_dn.
//
// Per frame: the global gain g is the median of raw / background over a fixed sparse grid of
// sites of usable brightness (an object covering less than half of the grid cannot move it),
// limited to [1 - max_gain_change, 1 + max_gain_change] (beyond: flagged). A site differs when
//   |raw - g * background| > max(k_sigma * sigma, min_margin_dn) + rel_tolerance * g * background
// (the relative term absorbs the non-global part of an illumination change). An object differs
// from the background in at least one channel, so a 2x2 RGGB quad is foreground when any of its
// four sites differs: the mask is full resolution with 2x2 granularity, a superset of the
// per-site differences (conservative), and an object coloured unlike the background in a single
// channel is not seen as a checkerboard. Then the mask morphology (closing by default).
#include <cstdint>
#include <span>
#include <vector>

#include "shared/pipeline/image.hpp"
#include "shared/pipeline/mask_morphology.hpp"
#include "shared/pipeline/segment_stats.hpp"

namespace vigil::pipeline {

// A colour frame as the HAL lends it: raw RGGB mosaic (row 0: R G R G..., row 1: G B G B...).
struct BayerFrame {
  int width = 0;
  int height = 0;
  std::span<const std::uint8_t> raw;
};

struct ColourLearnParams {
  int frames = 16;            // training frames; memory frames x pixels bytes while training
  float min_sigma_dn = 1.0f;  // floor of the noise estimate
};

struct ColourBackgroundModel {
  int width = 0;
  int height = 0;
  std::vector<float> mean_dn;         // background per site at gain 1 (DN)
  std::vector<float> sigma_dn;        // robust noise per site (DN)
  std::vector<double> training_gain;  // gain of each training frame (diagnostics)
};

// Collects training frames (start-up only: allocates frames x pixels bytes).
class ColourBackgroundLearner {
 public:
  // Throws std::invalid_argument for a non-positive or odd size (the RGGB quads), frames
  // outside 1..65535, or a negative / non-finite min_sigma_dn.
  ColourBackgroundLearner(int width, int height, const ColourLearnParams& params = {});

  // Adds one frame. Throws std::invalid_argument when its shape differs or all frames are in.
  void add(const BayerFrame& frame);
  int frames_added() const { return added_; }
  bool full() const { return added_ == params_.frames; }

  // The model from the frames added so far. Throws std::logic_error when none was added.
  ColourBackgroundModel finish() const;

 private:
  int width_ = 0;
  int height_ = 0;
  ColourLearnParams params_;
  int added_ = 0;
  std::vector<std::uint8_t> frames_;  // frame-major
};

struct ColourSegmentParams {
  float k_sigma = 5.0f;
  float min_margin_dn = 6.0f;
  float rel_tolerance = 0.04f;    // of the expected value
  float max_gain_change = 0.25f;  // |g - 1| limit, in (0, 1)
  int gain_grid_step = 4;         // gain samples: every step-th quad in x and y (all 4 sites)
  float gain_min_dn = 16.0f;      // sites darker (noise-dominated) or brighter (near
  float gain_max_dn = 200.0f;     // saturation at the largest gain) are not gain samples
  MorphologyOptions morphology;
};

// Robust global gain (median of raw / reference over a fixed set of sites), by a 1024-bin
// histogram of the ratio in [0, 2): resolution 1/512 before in-bin interpolation. Allocation-free
// per frame.
class GainEstimator {
 public:
  GainEstimator() = default;
  // Samples: every step-th 2x2 quad in x and y whose sites' reference lies in [min_dn, max_dn].
  GainEstimator(std::span<const float> reference_dn, int width, int height, int step, float min_dn,
                float max_dn);
  // Median ratio; `reliable` false (result 1) with fewer than kMinSamples samples.
  double estimate(std::span<const std::uint8_t> raw, bool& reliable);
  std::size_t samples() const { return index_.size(); }
  static constexpr std::size_t kMinSamples = 64;

 private:
  std::vector<std::uint32_t> index_;
  std::vector<std::uint32_t> inverse_;  // 512 * 65536 / reference, rounded
  std::vector<std::uint32_t> histogram_;
};

class ColourSegmenter {
 public:
  // Precomputes per-site fixed-point background and thresholds, the gain samples and the
  // scratch (start-up). Throws std::invalid_argument for an empty, odd-sized or inconsistent
  // model, or parameters out of range.
  ColourSegmenter(const ColourBackgroundModel& model, const ColourSegmentParams& params);

  // Writes kForeground / kBackground for every pixel of `frame` into `mask` (same size). A
  // frame of the wrong shape is rejected (ok = false; mask all kInvalid if it has the model's
  // shape). Deterministic, no heap: O(pixels).
  SegmentStats segment(const BayerFrame& frame, ImageView<std::uint8_t> mask);

  // Run-time change of the difference threshold (the gateway's configuration): recomputes the
  // per-site thresholds in place, no heap. Returns false (nothing changed) for values outside
  // k_sigma in [0, 1000], min_margin_dn in [0, 255]. O(pixels).
  bool set_threshold(float k_sigma, float min_margin_dn);

  int width() const { return width_; }
  int height() const { return height_; }
  const ColourSegmentParams& params() const { return params_; }
  const SegmentCounters& counters() const { return counters_; }
  std::size_t gain_samples() const { return gain_.samples(); }

 private:
  int width_ = 0;
  int height_ = 0;
  ColourSegmentParams params_;
  // Fixed point (segment()): background x (1 +- rel_tolerance) x 128, and
  // max(k_sigma * sigma, min_margin_dn) x 16.
  std::vector<std::uint16_t> upper_q7_, lower_q7_;
  std::vector<std::uint16_t> base_thr_q4_;
  std::vector<float> sigma_dn_;         // the model's noise, kept for set_threshold()
  std::vector<std::uint8_t> row_diff_;  // two rows of per-site differences
  GainEstimator gain_;
  MaskMorphology morphology_;
  SegmentCounters counters_;
};

}  // namespace vigil::pipeline
