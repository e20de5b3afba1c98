#pragma once
// Median used by the background learners (start-up only: it reorders its input in place).
#include <algorithm>
#include <cstddef>

namespace vigil::pipeline {

inline constexpr float kMadToSigma = 1.4826f;  // sigma of a Gaussian = 1.4826 x its MAD

// Median of v[0..n), n >= 1 (reorders v); the mean of the two middle values for even n.
inline float median(float* v, std::size_t n) {
  const std::size_t mid = n / 2;
  std::nth_element(v, v + mid, v + n);
  const float upper = v[mid];
  if (n % 2 == 1) return upper;
  const float lower = *std::max_element(v, v + mid);
  return 0.5f * (lower + upper);
}

}  // namespace vigil::pipeline
