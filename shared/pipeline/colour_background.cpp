#include "shared/pipeline/colour_background.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "shared/pipeline/robust_median.hpp"

namespace vigil::pipeline {
namespace {

static_assert(kForeground == 1 && kBackground == 0, "the quad loop writes the flag as the class");

constexpr int kBins = 1024;  // gain histogram: ratio in [0, 2) at 1/512
constexpr double kBinsPerUnit = 512.0;

std::size_t pixel_count(int width, int height) {
  return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
}

// a[i] |= b[i]; the two rows never overlap.
void or_into(std::uint8_t* __restrict a, const std::uint8_t* __restrict b, int n) {
  for (int i = 0; i < n; ++i)
    a[i] = static_cast<std::uint8_t>(a[i] | b[i]);
}

bool frame_matches(const BayerFrame& f, int width, int height) {
  return f.width == width && f.height == height && f.raw.size() == pixel_count(width, height);
}

void check_size(int width, int height, const char* who) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0)
    throw std::invalid_argument(std::string(who) +
                                ": image size must be positive and even (RGGB quads), got " +
                                std::to_string(width) + "x" + std::to_string(height));
}

}  // namespace

GainEstimator::GainEstimator(std::span<const float> reference_dn, int width, int height, int step,
                             float min_dn, float max_dn)
    : histogram_(kBins, 0) {
  // min_dn >= 4 keeps raw * inverse below 2^32 (255 * 2^25 / 4).
  if (step < 1 || !(min_dn >= 4.0f) || !(max_dn >= min_dn))
    throw std::invalid_argument("GainEstimator: step must be >= 1 and 4 <= min_dn <= max_dn");
  for (int qy = 0; qy < height / 2; qy += step) {
    for (int qx = 0; qx < width / 2; qx += step) {
      for (int s = 0; s < 4; ++s) {
        const std::size_t i = static_cast<std::size_t>(2 * qy + s / 2) * width +
                              static_cast<std::size_t>(2 * qx + s % 2);
        const float r = reference_dn[i];
        if (!(r >= min_dn && r <= max_dn)) continue;
        index_.push_back(static_cast<std::uint32_t>(i));
        inverse_.push_back(static_cast<std::uint32_t>(std::lround(kBinsPerUnit * 65536.0 / r)));
      }
    }
  }
}

double GainEstimator::estimate(std::span<const std::uint8_t> raw, bool& reliable) {
  reliable = index_.size() >= kMinSamples;
  if (!reliable) return 1.0;
  std::fill(histogram_.begin(), histogram_.end(), 0u);
  for (std::size_t k = 0; k < index_.size(); ++k) {
    const std::uint32_t bin = (std::uint32_t{raw[index_[k]]} * inverse_[k]) >> 16;
    ++histogram_[std::min<std::uint32_t>(bin, kBins - 1)];
  }
  // The median of the ratios, linearly interpolated inside its bin.
  const double half = 0.5 * static_cast<double>(index_.size());
  double below = 0.0;
  int b = 0;
  for (; b < kBins - 1 && below + histogram_[b] < half; ++b)
    below += histogram_[b];
  const double inside = histogram_[b] > 0 ? (half - below) / histogram_[b] : 0.5;
  return (b + inside) / kBinsPerUnit;
}

ColourBackgroundLearner::ColourBackgroundLearner(int width, int height,
                                                 const ColourLearnParams& params)
    : width_(width), height_(height), params_(params) {
  check_size(width, height, "ColourBackgroundLearner");
  if (params.frames < 1 || params.frames > 65535)
    throw std::invalid_argument("ColourBackgroundLearner: frames must be in 1..65535, got " +
                                std::to_string(params.frames));
  if (!std::isfinite(params.min_sigma_dn) || params.min_sigma_dn < 0.0f)
    throw std::invalid_argument("ColourBackgroundLearner: min_sigma_dn must be finite and >= 0");
  frames_.assign(pixel_count(width, height) * static_cast<std::size_t>(params.frames), 0);
}

void ColourBackgroundLearner::add(const BayerFrame& frame) {
  if (!frame_matches(frame, width_, height_))
    throw std::invalid_argument("ColourBackgroundLearner::add: frame is " +
                                std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                " with " + std::to_string(frame.raw.size()) + " bytes; expected " +
                                std::to_string(width_) + "x" + std::to_string(height_));
  if (full())
    throw std::invalid_argument("ColourBackgroundLearner::add: all " +
                                std::to_string(params_.frames) + " training frames are in");
  std::copy(frame.raw.begin(), frame.raw.end(),
            frames_.begin() +
                static_cast<std::ptrdiff_t>(static_cast<std::size_t>(added_) * frame.raw.size()));
  ++added_;
}

ColourBackgroundModel ColourBackgroundLearner::finish() const {
  if (added_ == 0) throw std::logic_error("ColourBackgroundLearner::finish: no frame added");
  const std::size_t n = pixel_count(width_, height_);
  const std::size_t frames = static_cast<std::size_t>(added_);
  auto sample = [&](std::size_t f, std::size_t i) { return frames_[f * n + i]; };
  std::vector<float> v(frames);

  // First reference: per-site median of the raw samples.
  std::vector<float> reference(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t f = 0; f < frames; ++f)
      v[f] = sample(f, i);
    reference[i] = median(v.data(), frames);
  }
  // Each frame's gain against it; the default gain parameters of the segmenter.
  const ColourSegmentParams defaults;
  GainEstimator gain(reference, width_, height_, defaults.gain_grid_step, defaults.gain_min_dn,
                     defaults.gain_max_dn);
  ColourBackgroundModel m;
  m.width = width_;
  m.height = height_;
  m.training_gain.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    bool reliable = false;
    m.training_gain[f] =
        gain.estimate(std::span<const std::uint8_t>(frames_.data() + f * n, n), reliable);
  }
  // Background and noise from the gain-normalised samples.
  m.mean_dn.resize(n);
  m.sigma_dn.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t f = 0; f < frames; ++f)
      v[f] = static_cast<float>(sample(f, i) / m.training_gain[f]);
    const float med = median(v.data(), frames);
    for (std::size_t f = 0; f < frames; ++f)
      v[f] = std::abs(v[f] - med);
    m.mean_dn[i] = std::min(med, 255.0f);
    m.sigma_dn[i] = std::max(kMadToSigma * median(v.data(), frames), params_.min_sigma_dn);
  }
  return m;
}

ColourSegmenter::ColourSegmenter(const ColourBackgroundModel& model,
                                 const ColourSegmentParams& params)
    : width_(model.width),
      height_(model.height),
      params_(params),
      morphology_(std::max(model.width, 1), std::max(model.height, 1)) {
  check_size(width_, height_, "ColourSegmenter");
  const std::size_t n = pixel_count(width_, height_);
  if (model.mean_dn.size() != n || model.sigma_dn.size() != n)
    throw std::invalid_argument("ColourSegmenter: inconsistent background model");
  auto finite_in = [](float v, float lo, float hi) {
    return std::isfinite(v) && v >= lo && v <= hi;
  };
  if (!finite_in(params.k_sigma, 0.0f, 1e3f) || !finite_in(params.min_margin_dn, 0.0f, 255.0f) ||
      !finite_in(params.rel_tolerance, 0.0f, 1.0f) ||
      !(params.max_gain_change > 0.0f && params.max_gain_change < 1.0f))
    throw std::invalid_argument(
        "ColourSegmenter: k_sigma in [0, 1000], min_margin_dn in [0, 255], rel_tolerance in "
        "[0, 1], max_gain_change in (0, 1) required");
  if (params.morphology.dilate_px < 0 || params.morphology.dilate_px > 8)
    throw std::invalid_argument("ColourSegmenter: morphology.dilate_px must be in 0..8");
  sigma_dn_ = model.sigma_dn;
  upper_q7_.resize(n);
  lower_q7_.resize(n);
  base_thr_q4_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float mean = model.mean_dn[i];
    const float sigma = model.sigma_dn[i];
    if (!finite_in(mean, 0.0f, 255.0f) || !finite_in(sigma, 0.0f, 1e4f))
      throw std::invalid_argument("ColourSegmenter: background model site " + std::to_string(i) +
                                  " has a bad mean or noise");
    upper_q7_[i] =
        static_cast<std::uint16_t>(std::lround(128.0f * mean * (1.0f + params.rel_tolerance)));
    lower_q7_[i] =
        static_cast<std::uint16_t>(std::lround(128.0f * mean * (1.0f - params.rel_tolerance)));
    const float thr = std::min(std::max(params.k_sigma * sigma, params.min_margin_dn), 255.0f);
    base_thr_q4_[i] = static_cast<std::uint16_t>(std::lround(16.0f * thr));
  }
  gain_ = GainEstimator(model.mean_dn, width_, height_, params.gain_grid_step, params.gain_min_dn,
                        params.gain_max_dn);
  row_diff_.assign(2 * static_cast<std::size_t>(width_), 0);
}

bool ColourSegmenter::set_threshold(float k_sigma, float min_margin_dn) {
  if (!(std::isfinite(k_sigma) && k_sigma >= 0.0f && k_sigma <= 1e3f) ||
      !(std::isfinite(min_margin_dn) && min_margin_dn >= 0.0f && min_margin_dn <= 255.0f))
    return false;
  params_.k_sigma = k_sigma;
  params_.min_margin_dn = min_margin_dn;
  for (std::size_t i = 0; i < base_thr_q4_.size(); ++i) {
    const float thr = std::min(std::max(k_sigma * sigma_dn_[i], min_margin_dn), 255.0f);
    base_thr_q4_[i] = static_cast<std::uint16_t>(std::lround(16.0f * thr));
  }
  return true;
}

SegmentStats ColourSegmenter::segment(const BayerFrame& frame, ImageView<std::uint8_t> mask) {
  SegmentStats st;
  ++counters_.frames;
  const std::size_t n = pixel_count(width_, height_);
  if (!mask.same_shape(width_, height_)) {
    ++counters_.rejected_frames;
    return st;
  }
  if (!frame_matches(frame, width_, height_)) {
    std::fill(mask.pixels.begin(), mask.pixels.end(), kInvalid);
    st.invalid = static_cast<std::uint32_t>(n);
    ++counters_.rejected_frames;
    return st;
  }

  bool reliable = false;
  double g = gain_.estimate(frame.raw, reliable);
  const double lo = 1.0 - params_.max_gain_change;
  const double hi = 1.0 + params_.max_gain_change;
  st.gain_unreliable = !reliable;
  st.gain_clamped = g < lo || g > hi;
  g = std::clamp(g, lo, hi);
  st.gain = g;
  counters_.gain_clamped_frames += st.gain_clamped;

  // A site differs when raw is outside [g lower - base, g upper + base], in 1/16 DN: int16
  // lanes throughout (upper_q7 <= 65280 and gain_q13 < 16384, so the product fits 32 bits and
  // the bound 16320 + 4080 fits int16). The products are truncated; +1 on the lower bound
  // rounds both bounds towards foreground.
  const auto gain_q13 = static_cast<std::uint16_t>(std::lround(g * 8192.0));
  const std::uint8_t* raw = frame.raw.data();
  const std::uint16_t* upper = upper_q7_.data();
  const std::uint16_t* lower = lower_q7_.data();
  const std::uint16_t* base = base_thr_q4_.data();
  std::uint8_t* d0 = row_diff_.data();
  std::uint8_t* d1 = d0 + width_;
  // u16 x u16 -> high half: one multiply per lane (the compiler's vector mulhi).
  auto mulhi = [](std::uint16_t a, std::uint16_t b) {
    return static_cast<std::uint16_t>((std::uint32_t{a} * b) >> 16);
  };
  auto differ = [&](std::size_t row, std::uint8_t* __restrict d) {
    const std::uint8_t* __restrict r = raw + row;
    const std::uint16_t* __restrict u = upper + row;
    const std::uint16_t* __restrict l = lower + row;
    const std::uint16_t* __restrict b = base + row;
    for (int x = 0; x < width_; ++x) {
      const auto top = static_cast<std::int16_t>(mulhi(u[x], gain_q13) + b[x]);
      const auto bottom = static_cast<std::int16_t>(mulhi(l[x], gain_q13) + 1 - b[x]);
      const auto v = static_cast<std::int16_t>(r[x] << 4);
      d[x] = static_cast<std::uint8_t>((v > top) | (v < bottom));
    }
  };
  // Quads: OR the two rows, then each byte pair (one little-endian u16: the pair's two columns)
  // becomes 0x0000 or 0x0101 in both rows.
  const int pairs = width_ / 2;
  std::uint32_t fg = 0;
  for (int y = 0; y < height_; y += 2) {
    const std::size_t r0 = static_cast<std::size_t>(y) * width_;
    differ(r0, d0);
    differ(r0 + width_, d1);
    std::uint8_t* m0 = mask.pixels.data() + r0;
    std::uint8_t* m1 = m0 + width_;
    or_into(d0, d1, width_);
    for (int k = 0; k < pairs; ++k) {
      std::uint16_t pair;
      std::memcpy(&pair, d0 + 2 * k, 2);
      const auto q = static_cast<std::uint16_t>((pair | (pair >> 8)) & 1);
      fg += q;
      pair = static_cast<std::uint16_t>(q * 0x0101u);  // kForeground == 1, kBackground == 0
      std::memcpy(m0 + 2 * k, &pair, 2);
      std::memcpy(m1 + 2 * k, &pair, 2);
    }
  }
  fg *= 4;
  const MorphologyResult mr = morphology_.apply(mask, params_.morphology);
  st.ok = true;
  st.foreground = fg + mr.added - mr.removed;
  st.background = static_cast<std::uint32_t>(n) - st.foreground;
  st.morphology_added = mr.added;
  st.morphology_removed = mr.removed;
  return st;
}

}  // namespace vigil::pipeline
