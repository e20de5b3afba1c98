#include "firmware/camera_app/stage_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vigil::firmware {

StageStats::StageStats(std::vector<std::string> names, std::size_t window)
    : names_(std::move(names)), window_(window) {
  if (window_ == 0 || names_.empty()) throw std::invalid_argument("StageStats: empty window");
  samples_.assign(names_.size() * window_, 0);
  count_.assign(names_.size(), 0);
}

void StageStats::record(std::size_t stage, std::uint64_t ns) {
  if (stage >= names_.size()) return;
  const std::size_t i = count_[stage] % window_;
  if (count_[stage] >= window_) wrapped_ = true;
  samples_[stage * window_ + i] = ns;
  ++count_[stage];
}

std::vector<StageSummary> StageStats::summary() const {
  std::vector<StageSummary> out;
  for (std::size_t s = 0; s < names_.size(); ++s) {
    StageSummary r;
    r.name = names_[s];
    const std::size_t n = std::min(count_[s], window_);
    r.samples = count_[s];
    if (n > 0) {
      std::vector<std::uint64_t> v(samples_.begin() + static_cast<std::ptrdiff_t>(s * window_),
                                   samples_.begin() + static_cast<std::ptrdiff_t>(s * window_ + n));
      std::sort(v.begin(), v.end());
      // Nearest rank: the smallest sample with at least p of the samples at or below it.
      auto rank = [&](double p) {
        const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(n)));
        return v[std::clamp<std::size_t>(k, 1, n) - 1];
      };
      r.median_us = static_cast<double>(rank(0.5)) / 1e3;
      r.p99_us = static_cast<double>(rank(0.99)) / 1e3;
      r.max_us = static_cast<double>(v.back()) / 1e3;
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace vigil::firmware
