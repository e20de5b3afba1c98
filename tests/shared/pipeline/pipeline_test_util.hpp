#pragma once
// Test helpers shared by the pipeline's unit tests.
#include <cmath>
#include <cstdint>
#include <random>

namespace vigil::pipeline::testutil {

// Platform-independent Gaussian (Box-Muller on mt19937's integers: std:: distributions are
// implementation-defined, so seeded test data would differ between standard libraries).
class Gauss {
 public:
  explicit Gauss(std::uint32_t seed) : rng_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(rng_() >> 8) + 0.5) / 16777216.0;
    const double u2 = (static_cast<double>(rng_() >> 8) + 0.5) / 16777216.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::mt19937 rng_;
};

}  // namespace vigil::pipeline::testutil
