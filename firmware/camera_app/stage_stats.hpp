#pragma once
// Per-stage timing of the camera cycle: a fixed window of the most recent samples per stage,
// taken at start-up, summarised (median, p99) at exit. record() never allocates.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vigil::firmware {

struct StageSummary {
  std::string name;
  std::size_t samples = 0;
  double median_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
};

class StageStats {
 public:
  // window: samples kept per stage (the most recent ones).
  StageStats(std::vector<std::string> names, std::size_t window);
  void record(std::size_t stage, std::uint64_t ns);
  std::size_t stages() const { return names_.size(); }
  // Allocates: call at exit only. Nearest-rank percentiles over the window.
  std::vector<StageSummary> summary() const;
  // Window wrapped: the summary covers the last `window` samples only.
  bool wrapped() const { return wrapped_; }

 private:
  std::vector<std::string> names_;
  std::size_t window_;
  std::vector<std::uint64_t> samples_;  // stage-major: samples_[stage * window_ + i]
  std::vector<std::size_t> count_;      // samples recorded per stage (may exceed window)
  bool wrapped_ = false;
};

}  // namespace vigil::firmware
