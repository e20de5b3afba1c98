#include "shared/pipeline/depth_background.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "shared/pipeline/noise_pool.hpp"
#include "shared/pipeline/robust_median.hpp"

#include "shared/pipeline/range_median.hpp"

namespace vigil::pipeline {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// Median and robust sigma (floored) of v[0..k), k >= 1; reorders v. The MAD of k samples
// underestimates: k / (k - 0.8) is its small-sample factor (Croux and Rousseeuw 1992; 1.3 % at
// 64 frames, which the noise pooling measured as the bias of its bins' values).
void robust_stats(float* v, std::size_t k, float min_sigma, float& med, float& sigma) {
  med = median(v, k);
  for (std::size_t j = 0; j < k; ++j)
    v[j] = std::abs(v[j] - med);
  const float small_sample = static_cast<float>(k) / (static_cast<float>(k) - 0.8f);
  sigma = std::max(kMadToSigma * small_sample * median(v, k), min_sigma);
}

std::size_t pixel_count(int width, int height) {
  return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
}

bool frame_matches(const DepthFrame& f, int width, int height, bool amplitude) {
  const std::size_t n = pixel_count(width, height);
  return f.width == width && f.height == height && f.range_m.size() == n && f.valid.size() == n &&
         (!amplitude || f.amplitude.size() == n);
}

bool finite_nonneg(float v) {
  return std::isfinite(v) && v >= 0.0f;
}

struct Counts {
  std::uint32_t foreground = 0, invalid = 0, bad = 0, amplitude_only = 0;
};

// Codes of the first pass: bit 0 foreground, bit 1 invalid (so code & 3 is the class), bit 2
// foreground by amplitude only, bit 3 flagged valid but unusable.
constexpr std::uint8_t kCodeAmplitudeOnly = 4;
constexpr std::uint8_t kCodeBad = 8;

// First pass: a code per pixel. `raw` decides usability (the sensor flag and a finite, positive
// range), `range` (raw or median-filtered) is compared. A NaN amplitude is outside every band:
// foreground, conservative. Branch-free and not inlined: the compiler keeps the __restrict
// promises (and so vectorises) only across a call.
template <bool kAmplitude>
__attribute__((noinline)) void classify(std::size_t n, const float* __restrict raw,
                                        const float* __restrict range,
                                        const std::uint8_t* __restrict valid,
                                        const float* __restrict threshold,
                                        const float* __restrict amp, const float* __restrict lo,
                                        const float* __restrict hi, std::uint8_t* __restrict out) {
  static_assert(kBackground == 0 && kForeground == 1 && kInvalid == 2);
  constexpr float kMax = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < n; ++i) {
    const float r = raw[i];
    const auto flagged = static_cast<std::uint8_t>(valid[i] != 0);
    const auto ok = static_cast<std::uint8_t>(flagged & (r > 0.0f) & (r <= kMax));
    const auto by_range = static_cast<std::uint8_t>(range[i] < threshold[i]);
    std::uint8_t by_amp = 0;
    if constexpr (kAmplitude)
      by_amp = static_cast<std::uint8_t>(!(amp[i] >= lo[i]) | !(amp[i] <= hi[i]));
    const auto fg = static_cast<std::uint8_t>((by_range | by_amp) & ok);
    const auto invalid = static_cast<std::uint8_t>(ok ^ 1u);
    out[i] = static_cast<std::uint8_t>(fg | (invalid << 1) | ((by_amp & ~by_range & ok) << 2) |
                                       ((invalid & flagged) << 3));
  }
}

// Second pass: counts the codes 8 at a time (each bit plane's bytes summed by one multiply)
// and leaves the classes (code & 3).
Counts count_codes(std::uint8_t* codes, std::size_t n) {
  constexpr std::uint64_t kLow = 0x0101010101010101ull;
  auto sum = [](std::uint64_t ones) { return static_cast<std::uint32_t>((ones * kLow) >> 56); };
  Counts k;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, codes + i, 8);
    if (w == 0) continue;  // all background
    k.foreground += sum(w & kLow);
    k.invalid += sum((w >> 1) & kLow);
    k.amplitude_only += sum((w >> 2) & kLow);
    k.bad += sum((w >> 3) & kLow);
    w &= kLow * 3;
    std::memcpy(codes + i, &w, 8);
  }
  for (; i < n; ++i) {
    const std::uint8_t c = codes[i];
    k.foreground += c & 1u;
    k.invalid += (c >> 1) & 1u;
    k.amplitude_only += (c >> 2) & 1u;
    k.bad += (c >> 3) & 1u;
    codes[i] = c & 3u;
  }
  return k;
}

}  // namespace

DepthBackgroundLearner::DepthBackgroundLearner(int width, int height,
                                               const DepthLearnParams& params)
    : width_(width), height_(height), params_(params) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("DepthBackgroundLearner: image size must be positive");
  if (params.frames < 1 || params.frames > 65535)
    throw std::invalid_argument("DepthBackgroundLearner: frames must be in 1..65535, got " +
                                std::to_string(params.frames));
  if (params.min_valid_frames < 1 || params.min_valid_frames > params.frames)
    throw std::invalid_argument("DepthBackgroundLearner: min_valid_frames must be in 1..frames");
  if (!finite_nonneg(params.min_sigma_m) || !finite_nonneg(params.min_sigma_amplitude))
    throw std::invalid_argument(
        "DepthBackgroundLearner: min_sigma_m and min_sigma_amplitude must be finite and >= 0");
  samples_.assign(pixel_count(width, height) * static_cast<std::size_t>(params.frames), kNaN);
  if (params.median3x3) filtered_.assign(pixel_count(width, height), 0.0f);
}

void DepthBackgroundLearner::add(const DepthFrame& frame) {
  const bool amplitude = !frame.amplitude.empty();
  if (!frame_matches(frame, width_, height_, amplitude))
    throw std::invalid_argument("DepthBackgroundLearner::add: frame is " +
                                std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                " with " + std::to_string(frame.range_m.size()) + " ranges, " +
                                std::to_string(frame.valid.size()) + " flags, " +
                                std::to_string(frame.amplitude.size()) + " amplitudes; expected " +
                                std::to_string(width_) + "x" + std::to_string(height_));
  if (full())
    throw std::invalid_argument("DepthBackgroundLearner::add: all " +
                                std::to_string(params_.frames) + " training frames are in");
  if (added_ == 0) {
    with_amplitude_ = amplitude;
    if (amplitude) amplitude_samples_.assign(samples_.size(), kNaN);
  } else if (amplitude != with_amplitude_) {
    throw std::invalid_argument(
        "DepthBackgroundLearner::add: every training frame must have an amplitude image, or "
        "none");
  }
  std::span<const float> range = frame.range_m;
  if (params_.median3x3) {
    median3x3_usable({width_, height_, frame.range_m}, {width_, height_, frame.valid},
                     {width_, height_, std::span<float>(filtered_)});
    range = filtered_;
  }
  const std::size_t frames = static_cast<std::size_t>(params_.frames);
  for (std::size_t i = 0; i < range.size(); ++i) {
    const bool ok = usable_range(frame.range_m[i], frame.valid[i]);
    const std::size_t at = i * frames + static_cast<std::size_t>(added_);
    samples_[at] = ok ? range[i] : kNaN;
    if (amplitude)
      amplitude_samples_[at] = ok && std::isfinite(frame.amplitude[i]) ? frame.amplitude[i] : kNaN;
  }
  ++added_;
}

DepthBackgroundModel DepthBackgroundLearner::finish() const {
  if (added_ == 0) throw std::logic_error("DepthBackgroundLearner::finish: no frame added");
  DepthBackgroundModel m;
  m.width = width_;
  m.height = height_;
  m.median3x3 = params_.median3x3;
  m.frames = added_;
  m.min_valid_frames = std::min(params_.min_valid_frames, added_);
  const std::size_t n = pixel_count(width_, height_);
  m.range_m.assign(n, 0.0f);
  m.sigma_m.assign(n, 0.0f);
  m.valid_frames.assign(n, 0);
  if (with_amplitude_) {
    m.amplitude.assign(n, 0.0f);
    m.amplitude_sigma.assign(n, 0.0f);
  }
  std::vector<float> v(static_cast<std::size_t>(added_));
  const std::size_t frames = static_cast<std::size_t>(params_.frames);
  auto gather = [&](const std::vector<float>& samples, std::size_t i) {
    std::size_t k = 0;
    for (int f = 0; f < added_; ++f) {
      const float s = samples[i * frames + static_cast<std::size_t>(f)];
      if (!std::isnan(s)) v[k++] = s;
    }
    return k;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = gather(samples_, i);
    m.valid_frames[i] = static_cast<std::uint16_t>(k);
    if (static_cast<int>(k) < m.min_valid_frames) continue;
    robust_stats(v.data(), k, params_.min_sigma_m, m.range_m[i], m.sigma_m[i]);
    if (!with_amplitude_) continue;
    const std::size_t ka = gather(amplitude_samples_, i);  // of the same valid samples
    if (ka > 0)
      robust_stats(v.data(), ka, params_.min_sigma_amplitude, m.amplitude[i], m.amplitude_sigma[i]);
  }
  if (with_amplitude_ && params_.pool_noise) {
    NoisePoolParams range_noise;  // sigma_1 / amplitude
    m.pooled_range_sigmas = pool_noise(m.sigma_m, m.amplitude, m.valid_frames, m.min_valid_frames,
                                       params_.min_sigma_m, range_noise)
                                .pooled;
    NoisePoolParams amplitude_noise;
    amplitude_noise.exponent = 0.0;  // the same I/Q noise at every amplitude
    m.pooled_amplitude_sigmas =
        pool_noise(m.amplitude_sigma, m.amplitude, m.valid_frames, m.min_valid_frames,
                   params_.min_sigma_amplitude, amplitude_noise)
            .pooled;
  }
  return m;
}

DepthSegmenter::DepthSegmenter(const DepthBackgroundModel& model, const DepthSegmentParams& params)
    : width_(model.width),
      height_(model.height),
      params_(params),
      morphology_(std::max(model.width, 1), std::max(model.height, 1)) {
  const std::size_t n = pixel_count(std::max(width_, 0), std::max(height_, 0));
  if (width_ <= 0 || height_ <= 0 || model.range_m.size() != n || model.sigma_m.size() != n ||
      model.valid_frames.size() != n || model.min_valid_frames < 1)
    throw std::invalid_argument("DepthSegmenter: inconsistent background model");
  if (!finite_nonneg(params.k_sigma) || !finite_nonneg(params.min_margin_m) ||
      !finite_nonneg(params.amplitude_k_sigma) || !finite_nonneg(params.amplitude_rel_tolerance))
    throw std::invalid_argument(
        "DepthSegmenter: k_sigma, min_margin_m and the amplitude tolerances must be finite, >= 0");
  if (params.morphology.dilate_px < 0 || params.morphology.dilate_px > 8)
    throw std::invalid_argument("DepthSegmenter: morphology.dilate_px must be in 0..8");
  if (params.median3x3 != model.median3x3)
    throw std::invalid_argument(
        "DepthSegmenter: median3x3 differs from the setting the model was learned with");
  if (params.use_amplitude && (model.amplitude.size() != n || model.amplitude_sigma.size() != n))
    throw std::invalid_argument(
        "DepthSegmenter: use_amplitude needs a model learned from frames with amplitude");
  background_.assign(n, 0.0f);
  sigma_.assign(n, 0.0f);
  threshold_.assign(n, kInf);
  if (params.use_amplitude) {
    amplitude_lo_.assign(n, -kInf);  // unknown background: foreground by range already
    amplitude_hi_.assign(n, kInf);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!model.known(i)) {
      unknown_pixels_.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    const float r = model.range_m[i];
    const float s = model.sigma_m[i];
    if (!(std::isfinite(r) && r > 0.0f && finite_nonneg(s)))
      throw std::invalid_argument("DepthSegmenter: background model pixel " + std::to_string(i) +
                                  " has a bad range or noise");
    background_[i] = r;
    sigma_[i] = s;
    threshold_[i] = r - std::max(params.k_sigma * s, params.min_margin_m);
    if (!params.use_amplitude) continue;
    const float a = model.amplitude[i];
    const float sa = model.amplitude_sigma[i];
    if (!(finite_nonneg(a) && finite_nonneg(sa)))
      throw std::invalid_argument("DepthSegmenter: background model pixel " + std::to_string(i) +
                                  " has a bad amplitude or amplitude noise");
    const float tol = params.amplitude_k_sigma * sa + params.amplitude_rel_tolerance * a;
    amplitude_lo_[i] = a - tol;
    amplitude_hi_[i] = a + tol;
  }
  if (params.median3x3) filtered_.assign(n, 0.0f);
}

bool DepthSegmenter::set_range_margin(float k_sigma, float min_margin_m) {
  if (!finite_nonneg(k_sigma) || !finite_nonneg(min_margin_m)) return false;
  params_.k_sigma = k_sigma;
  params_.min_margin_m = min_margin_m;
  for (std::size_t i = 0; i < threshold_.size(); ++i) {
    // background_ is 0 exactly where the background is unknown (threshold stays +inf there).
    if (background_[i] > 0.0f) {
      threshold_[i] = background_[i] - std::max(k_sigma * sigma_[i], min_margin_m);
    }
  }
  return true;
}

SegmentStats DepthSegmenter::segment(const DepthFrame& frame, ImageView<std::uint8_t> classes) {
  SegmentStats st;
  ++counters_.frames;
  const std::size_t n = pixel_count(width_, height_);
  if (!classes.same_shape(width_, height_)) {
    ++counters_.rejected_frames;
    return st;
  }
  if (!frame_matches(frame, width_, height_, params_.use_amplitude)) {
    std::fill(classes.pixels.begin(), classes.pixels.end(), kInvalid);
    st.invalid = static_cast<std::uint32_t>(n);
    ++counters_.rejected_frames;
    return st;
  }
  const float* range = frame.range_m.data();
  if (params_.median3x3) {
    median3x3_usable({width_, height_, frame.range_m}, {width_, height_, frame.valid},
                     {width_, height_, std::span<float>(filtered_)});
    range = filtered_.data();  // 0 exactly where the frame's range is unusable
  }
  std::uint8_t* out = classes.pixels.data();
  if (params_.use_amplitude)
    classify<true>(n, frame.range_m.data(), range, frame.valid.data(), threshold_.data(),
                   frame.amplitude.data(), amplitude_lo_.data(), amplitude_hi_.data(), out);
  else
    classify<false>(n, frame.range_m.data(), range, frame.valid.data(), threshold_.data(), nullptr,
                    nullptr, nullptr, out);
  const Counts k = count_codes(out, n);
  const std::uint32_t fg = k.foreground, inv = k.invalid, bad = k.bad, amp_only = k.amplitude_only;
  std::uint32_t unknown = 0;
  for (const std::uint32_t i : unknown_pixels_)
    unknown += out[i] != kInvalid;
  const MorphologyResult mr = morphology_.apply(classes, params_.morphology);
  st.ok = true;
  st.foreground = fg + mr.added - mr.removed;
  st.invalid = inv;
  st.background = static_cast<std::uint32_t>(n) - st.foreground - inv;
  st.unknown_background = unknown;
  st.bad_values = bad;
  st.amplitude_only = amp_only;
  st.morphology_added = mr.added;
  st.morphology_removed = mr.removed;
  counters_.bad_values += bad;
  counters_.unknown_background_pixels += unknown;
  return st;
}

}  // namespace vigil::pipeline
