#pragma once
// The robot's recent joint states as received from the controller, so that each camera frame's
// robot suppression (B.a) uses the configuration nearest its capture time. Fixed ring, no heap.
#include <array>
#include <cstddef>
#include <cstdint>

#include "shared/pipeline/camera_pipeline.hpp"

namespace vigil::gateway {

class JointHistory {
 public:
  static constexpr std::size_t kCapacity = 128;  // 1.28 s at the controller's 10 ms

  // Appends a sample (times must not decrease; an older one is ignored). O(1).
  void push(const pipeline::RobotJoints& j) {
    if (count_ > 0 && j.measured_ns < newest().measured_ns) return;
    ring_[head_] = j;
    head_ = (head_ + 1) % kCapacity;
    if (count_ < kCapacity) ++count_;
  }
  bool empty() const { return count_ == 0; }
  const pipeline::RobotJoints& newest() const { return at(count_ - 1); }
  // The sample nearest t (null when empty). O(capacity).
  const pipeline::RobotJoints* nearest(std::uint64_t t_ns) const {
    const pipeline::RobotJoints* best = nullptr;
    std::uint64_t best_gap = ~std::uint64_t{0};
    for (std::size_t i = 0; i < count_; ++i) {
      const pipeline::RobotJoints& j = at(i);
      const std::uint64_t gap = j.measured_ns > t_ns ? j.measured_ns - t_ns : t_ns - j.measured_ns;
      if (gap < best_gap) {
        best_gap = gap;
        best = &j;
      }
    }
    return best;
  }

 private:
  // i = 0: oldest kept.
  const pipeline::RobotJoints& at(std::size_t i) const {
    return ring_[(head_ + kCapacity - count_ + i) % kCapacity];
  }
  std::array<pipeline::RobotJoints, kCapacity> ring_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

}  // namespace vigil::gateway
