// Noise pooling (shared/pipeline/noise_pool.hpp) on synthetic training frames whose truth is
// known: Gaussian range noise sigma = 5 mm / amplitude, amplitudes spread over the image as on a
// PMD looking into a cell (0.03..1), 64 frames as the learner takes them. The pooled estimate
// must be close to the truth where the per-pixel one scatters, keep what the model does not
// explain, and cut the false foreground of fresh frames to what a Gaussian tail gives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "shared/pipeline/depth_background.hpp"
#include "shared/pipeline/noise_pool.hpp"

namespace vigil::pipeline {
namespace {

constexpr int kW = 160, kH = 120;
constexpr std::size_t kN = static_cast<std::size_t>(kW) * kH;
constexpr float kSigma1 = 0.005f;

struct Cell {
  std::vector<float> range, amplitude, sigma;  // truth per pixel
};

// Amplitude falls from 1 at the image centre to 0.03 in the corners (log-uniform-ish); range 2-5
// m. Pixel noisy_index, if given, has three times the model's noise (a static depth edge).
Cell make_cell(std::size_t noisy_index = kN) {
  Cell c;
  c.range.resize(kN);
  c.amplitude.resize(kN);
  c.sigma.resize(kN);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      const double r =
          std::hypot((x - kW / 2.0) / (kW / 2.0), (y - kH / 2.0) / (kH / 2.0)) / 1.4143;
      c.amplitude[i] = static_cast<float>(std::pow(0.03, r));
      c.range[i] = static_cast<float>(2.0 + 3.0 * r);
      c.sigma[i] = kSigma1 / c.amplitude[i] * (i == noisy_index ? 3.0f : 1.0f);
    }
  }
  return c;
}

struct Frame {
  std::vector<float> range, amplitude;
  std::vector<std::uint8_t> valid;
  DepthFrame view() const { return {kW, kH, range, valid, amplitude}; }
};

Frame noisy_frame(const Cell& c, std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  Frame f{c.range, c.amplitude, std::vector<std::uint8_t>(kN, 1)};
  for (std::size_t i = 0; i < kN; ++i)
    f.range[i] += c.sigma[i] * g(rng);
  return f;
}

DepthBackgroundModel learn(const Cell& c, bool pool, std::uint32_t seed) {
  DepthLearnParams p;
  p.pool_noise = pool;
  DepthBackgroundLearner learner(kW, kH, p);
  std::mt19937 rng(seed);
  while (!learner.full())
    learner.add(noisy_frame(c, rng).view());
  return learner.finish();
}

// Fraction of pixels whose learned sigma is within 5 % of the truth.
double within_5_percent(const DepthBackgroundModel& m, const Cell& c) {
  int ok = 0;
  for (std::size_t i = 0; i < kN; ++i)
    ok += std::abs(m.sigma_m[i] / c.sigma[i] - 1.0f) <= 0.05f;
  return static_cast<double>(ok) / kN;
}

// False foreground pixels per frame over fresh frames of the empty cell (range cue alone).
double false_per_frame(const DepthBackgroundModel& m, const Cell& c, int frames) {
  DepthSegmentParams sp;
  sp.use_amplitude = false;
  sp.min_margin_m = 0.0f;  // the noise threshold alone: 4 sigma
  sp.morphology.closing = false;
  DepthSegmenter seg(m, sp);
  std::vector<std::uint8_t> classes(kN);
  std::mt19937 rng(99);
  long fg = 0;
  for (int k = 0; k < frames; ++k) {
    const Frame f = noisy_frame(c, rng);
    seg.segment(f.view(), {kW, kH, classes});
    for (const std::uint8_t v : classes)
      fg += v == kForeground;
  }
  return static_cast<double>(fg) / frames;
}

TEST(NoisePool, PooledSigmaIsCloseToTheTruthWhereThePixelsOwnScatters) {
  const Cell c = make_cell();
  const DepthBackgroundModel own = learn(c, false, 1);
  const DepthBackgroundModel pooled = learn(c, true, 1);
  const double f_own = within_5_percent(own, c), f_pooled = within_5_percent(pooled, c);
  std::printf("sigma within 5 %% of the truth: own %.3f, pooled %.3f (pooled pixels %u)\n", f_own,
              f_pooled, pooled.pooled_range_sigmas);
  EXPECT_LT(f_own, 0.35);  // 64 frames: 15 % scatter
  EXPECT_GT(f_pooled, 0.97);
  EXPECT_GT(pooled.pooled_range_sigmas, kN * 9 / 10);
  EXPECT_EQ(own.pooled_range_sigmas, 0u);
  // The medians (the background ranges) are untouched.
  EXPECT_EQ(own.range_m, pooled.range_m);
}

TEST(NoisePool, FalseForegroundFallsToTheGaussianTail) {
  const Cell c = make_cell();
  const double own = false_per_frame(learn(c, false, 2), c, 50);
  const double pooled = false_per_frame(learn(c, true, 2), c, 50);
  const double gaussian = 0.5 * std::erfc(4.0 / std::sqrt(2.0)) * kN;  // 0.61 per frame
  std::printf("false foreground per frame at 4 sigma: own %.2f, pooled %.2f, Gaussian tail %.2f\n",
              own, pooled, gaussian);
  EXPECT_GT(own, 3.0 * gaussian);
  EXPECT_LT(pooled, 2.0 * gaussian);
  EXPECT_GT(pooled, 0.3 * gaussian);  // not by raising every threshold far beyond 4 sigma
}

TEST(NoisePool, APixelNoisierThanItsAmplitudeSaysKeepsItsOwnSigma) {
  const std::size_t edge = static_cast<std::size_t>(60) * kW + 80;
  const Cell c = make_cell(edge);
  const DepthBackgroundModel m = learn(c, true, 3);
  EXPECT_NEAR(m.sigma_m[edge] / c.sigma[edge], 1.0, 0.45);  // its own (3x the model's)
  EXPECT_GT(m.sigma_m[edge], 2.0f * kSigma1 / c.amplitude[edge]);
}

TEST(NoisePool, ThinBinsUnknownPixelsAndBadInputAreLeftAlone) {
  // Three pixels of one amplitude: a bin of 3 < 64 pixels, not pooled.
  std::vector<float> sigma{0.010f, 0.012f, 0.008f};
  const std::vector<float> amplitude{0.5f, 0.5f, 0.5f};
  const std::vector<std::uint16_t> samples{64, 64, 64};
  NoisePoolStats st = pool_noise(sigma, amplitude, samples, 16, 0.002f);
  EXPECT_TRUE(st.ok);
  EXPECT_EQ(st.pooled, 0u);
  EXPECT_EQ(st.kept, 3u);
  EXPECT_EQ(sigma, (std::vector<float>{0.010f, 0.012f, 0.008f}));
  // 100 pixels in one bin, one of them with too few samples (unknown background) and one with no
  // amplitude: neither is touched, the others take the bin's value.
  std::vector<float> s2(100, 0.010f), a2(100, 0.5f);
  std::vector<std::uint16_t> k2(100, 64);
  s2[0] = 0.0105f;
  s2[1] = 0.013f;
  k2[1] = 3;
  a2[2] = 0.0f;
  s2[2] = 0.02f;
  st = pool_noise(s2, a2, k2, 16, 0.002f);
  EXPECT_EQ(st.bins, 1);
  EXPECT_EQ(st.pooled, 98u);
  EXPECT_FLOAT_EQ(s2[1], 0.013f);
  EXPECT_FLOAT_EQ(s2[2], 0.02f);
  EXPECT_NEAR(s2[0], 0.010f, 1e-5f);
  // Spans of different sizes, bad parameters: refused, nothing written.
  std::vector<float> s3{0.01f};
  EXPECT_FALSE(pool_noise(s3, amplitude, samples, 16, 0.002f).ok);
  NoisePoolParams bad;
  bad.min_amplitude = 0.0f;
  EXPECT_FALSE(pool_noise(sigma, amplitude, samples, 16, 0.002f, bad).ok);
  bad = {};
  bad.band_sigmas = -1.0;
  EXPECT_FALSE(pool_noise(sigma, amplitude, samples, 16, 0.002f, bad).ok);
}

TEST(NoisePool, ExponentZeroPoolsAConstantNoise) {
  // Amplitude noise: the same at every amplitude; 200 pixels over two bins, estimates scattered.
  std::vector<float> sigma(200), amplitude(200);
  std::vector<std::uint16_t> samples(200, 64);
  std::mt19937 rng(5);
  std::normal_distribution<float> scatter(1.0f, 0.145f);
  for (std::size_t i = 0; i < 200; ++i) {
    amplitude[i] = i < 100 ? 0.2f : 0.8f;
    sigma[i] = 0.004f * scatter(rng);
  }
  NoisePoolParams p;
  p.exponent = 0.0;
  const NoisePoolStats st = pool_noise(sigma, amplitude, samples, 16, 0.001f, p);
  EXPECT_EQ(st.bins, 2);
  EXPECT_GT(st.pooled, 190u);
  EXPECT_NEAR(sigma[10], 0.004f, 0.0003f);
  EXPECT_NEAR(sigma[150], 0.004f, 0.0003f);
}

}  // namespace
}  // namespace vigil::pipeline
