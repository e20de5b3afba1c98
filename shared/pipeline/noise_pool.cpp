#include "shared/pipeline/noise_pool.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "shared/pipeline/robust_median.hpp"

namespace vigil::pipeline {
namespace {

bool params_ok(const NoisePoolParams& p) {
  return std::isfinite(p.exponent) && p.bins_per_decade >= 1 && p.bins_per_decade <= 100 &&
         std::isfinite(p.min_amplitude) && p.min_amplitude > 0.0f && p.min_amplitude < 1.0f &&
         p.min_bin_pixels >= 1 && std::isfinite(p.band_sigmas) && p.band_sigmas > 0.0;
}

}  // namespace

NoisePoolStats pool_noise(std::span<float> sigma, std::span<const float> amplitude,
                          std::span<const std::uint16_t> samples, int min_samples, float floor,
                          const NoisePoolParams& params) {
  NoisePoolStats st;
  const std::size_t n = sigma.size();
  if (amplitude.size() != n || samples.size() != n || !params_ok(params) || min_samples < 1 ||
      !(floor >= 0.0f))
    return st;
  st.ok = true;
  const double decades = -std::log10(static_cast<double>(params.min_amplitude));
  const int bins = std::max(1, static_cast<int>(std::ceil(decades * params.bins_per_decade)));
  // Per eligible pixel: its bin (-1: not eligible) and the model constant x = sigma A^exponent.
  std::vector<int> bin(n, -1);
  std::vector<double> x(n, 0.0);
  std::vector<std::size_t> count(static_cast<std::size_t>(bins) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const float a = amplitude[i];
    if (samples[i] < min_samples || !(sigma[i] > 0.0f) || !std::isfinite(sigma[i]) ||
        !(a >= params.min_amplitude) || !std::isfinite(a))
      continue;
    const double la = std::log10(std::min(static_cast<double>(a), 1.0));
    const int b =
        std::clamp(static_cast<int>((la + decades) * params.bins_per_decade), 0, bins - 1);
    bin[i] = b;
    x[i] = static_cast<double>(sigma[i]) *
           std::pow(std::min(static_cast<double>(a), 1.0), params.exponent);
    ++count[static_cast<std::size_t>(b) + 1];
  }
  // Counting sort of the eligible pixels by bin.
  for (int b = 0; b < bins; ++b)
    count[static_cast<std::size_t>(b) + 1] += count[static_cast<std::size_t>(b)];
  std::vector<std::size_t> order(count.back());
  std::vector<std::size_t> at(count.begin(), count.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (bin[i] >= 0) order[at[static_cast<std::size_t>(bin[i])]++] = i;
  auto rel_error = [&](std::size_t i) {
    return params.band_sigmas * kMadRelativeError / std::sqrt(static_cast<double>(samples[i]));
  };
  std::vector<float> scratch;
  std::vector<double> c(static_cast<std::size_t>(bins), 0.0);  // 0: not pooled
  for (int b = 0; b < bins; ++b) {
    const std::size_t lo = count[static_cast<std::size_t>(b)];
    const std::size_t hi = count[static_cast<std::size_t>(b) + 1];
    if (hi - lo < static_cast<std::size_t>(params.min_bin_pixels)) continue;
    scratch.clear();
    for (std::size_t k = lo; k < hi; ++k)
      scratch.push_back(static_cast<float>(x[order[k]]));
    const double med = median(scratch.data(), scratch.size());
    double sum = 0.0;
    std::size_t members = 0;
    for (std::size_t k = lo; k < hi; ++k) {
      const std::size_t i = order[k];
      if (std::abs(x[i] / med - 1.0) <= rel_error(i)) {
        sum += x[i];
        ++members;
      }
    }
    if (members < static_cast<std::size_t>(params.min_bin_pixels)) continue;
    c[static_cast<std::size_t>(b)] = sum / static_cast<double>(members);
    ++st.bins;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (bin[i] < 0) continue;
    const double cb = c[static_cast<std::size_t>(bin[i])];
    const double model =
        cb / std::pow(std::min(static_cast<double>(amplitude[i]), 1.0), params.exponent);
    if (cb > 0.0 && std::abs(static_cast<double>(sigma[i]) / model - 1.0) <= rel_error(i)) {
      sigma[i] = std::max(static_cast<float>(model), floor);
      ++st.pooled;
    } else {
      ++st.kept;
    }
  }
  return st;
}

}  // namespace vigil::pipeline
