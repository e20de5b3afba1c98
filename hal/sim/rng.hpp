#pragma once
// Deterministic random numbers for the simulated sensors: splitmix64 seeding, xoshiro256**
// generator, uniform and Gaussian variates. No std:: distributions (their output is
// implementation-defined) and no libm: the integer stream and the uniforms are bit-identical on
// every platform; the Gaussian (ziggurat, tables computed at compile time) uses only IEEE
// +, -, *, / and comparisons, so it is bit-identical wherever the compiler does not fuse
// multiply-adds (x86-64 baseline). GCC fuses them on aarch64: there uniform(lo, hi) and the
// rare (~1 %) wedge and tail samples of the Gaussian may differ in the last bit.
#include <array>
#include <cstdint>

namespace vigil::sim {

// splitmix64 step (Steele, Lea, Flood 2014): advances `state` and returns a well-mixed word.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  state += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Seed of one rendered frame: distinct streams per scenario, camera and frame, so frames can be
// rendered in any order (or in parallel) and still reproduce.
constexpr std::uint64_t frame_seed(std::uint64_t scenario_seed, std::uint32_t camera_index,
                                   std::uint64_t frame_index) {
  std::uint64_t s = scenario_seed;
  std::uint64_t h = splitmix64(s);
  s = h ^ (0xA0761D6478BD642Full * (std::uint64_t{camera_index} + 1));
  h = splitmix64(s);
  s = h ^ (0xE7037ED1A0B428DBull * (frame_index + 1));
  return splitmix64(s);
}

namespace detail {

// Compile-time elementary functions for the ziggurat tables and its rare slow paths; plain
// arithmetic only, so the result does not depend on the platform's libm.
constexpr double kLn2 = 0.6931471805599453094;

constexpr double exp_basic(double x) {
  if (x < -700.0) return 0.0;
  if (x > 700.0) x = 700.0;
  const double kf = x / kLn2;
  const long k = static_cast<long>(kf < 0 ? kf - 0.5 : kf + 0.5);
  const double r = x - static_cast<double>(k) * kLn2;  // |r| <= ln2 / 2
  double term = 1.0;
  double sum = 1.0;
  for (int n = 1; n < 24; ++n) {
    term *= r / n;
    sum += term;
  }
  double scale = 1.0;
  for (long i = 0; i < (k < 0 ? -k : k); ++i)
    scale *= 2.0;
  return k < 0 ? sum / scale : sum * scale;
}

constexpr double log_basic(double x) {  // x > 0
  if (!(x > 0.0)) return -1e300;
  int e = 0;
  while (x > 1.4142135623730951) {
    x *= 0.5;
    ++e;
  }
  while (x < 0.7071067811865476) {
    x *= 2.0;
    --e;
  }
  const double s = (x - 1.0) / (x + 1.0);  // log x = 2 atanh(s), |s| <= 0.172
  const double s2 = s * s;
  double power = s;
  double sum = 0.0;
  for (int n = 1; n < 60; n += 2) {
    sum += power / n;
    power *= s2;
  }
  return 2.0 * sum + e * kLn2;
}

constexpr double sqrt_basic(double x) {  // Newton; only used for the tables
  if (!(x > 0.0)) return 0.0;
  double g = x > 1.0 ? x : 1.0;
  for (int i = 0; i < 200; ++i) {
    const double next = 0.5 * (g + x / g);
    if (next == g) break;
    g = next;
  }
  return g;
}

// Ziggurat of Marsaglia & Tsang (2000), 128 layers of equal area v; layer i spans x in
// [0, x[i]] and density values [f(x[i]), f(x[i+1])]; layer 0 is the base strip with the tail.
inline constexpr int kZigLayers = 128;
inline constexpr double kZigR = 3.442619855899;       // start of the tail
inline constexpr double kZigV = 9.91256303526217e-3;  // area of each layer

struct ZigguratTables {
  std::array<double, kZigLayers + 1> x{};
  std::array<double, kZigLayers + 1> f{};  // f(x[i]) = exp(-x[i]^2 / 2)
  std::array<double, kZigLayers> ratio{};  // x[i+1] / x[i]: fast-accept bound
};

constexpr ZigguratTables make_ziggurat() {
  ZigguratTables t;
  const double fr = exp_basic(-0.5 * kZigR * kZigR);
  t.x[0] = kZigV / fr;
  t.x[1] = kZigR;
  for (int i = 1; i < kZigLayers - 1; ++i)
    t.x[i + 1] = sqrt_basic(-2.0 * log_basic(kZigV / t.x[i] + exp_basic(-0.5 * t.x[i] * t.x[i])));
  t.x[kZigLayers] = 0.0;
  for (int i = 0; i <= kZigLayers; ++i)
    t.f[i] = exp_basic(-0.5 * t.x[i] * t.x[i]);
  for (int i = 0; i < kZigLayers; ++i)
    t.ratio[i] = t.x[i + 1] / t.x[i];
  return t;
}

inline constexpr ZigguratTables kZiggurat = make_ziggurat();

}  // namespace detail

// xoshiro256** (Blackman & Vigna 2018), state seeded from one word by splitmix64.
// Copyable value type; a few nanoseconds per variate; allocation-free.
class Rng {
 public:
  explicit constexpr Rng(std::uint64_t seed) {
    for (auto& w : s_)
      w = splitmix64(seed);
  }

  constexpr std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1), 53 random bits (exact on every platform).
  constexpr double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Standard normal variate (ziggurat; ~99 % of draws take one word and one multiply).
  constexpr double gaussian() {
    const auto& z = detail::kZiggurat;
    for (;;) {
      const std::uint64_t w = next_u64();
      const int i = static_cast<int>(w & (detail::kZigLayers - 1));
      const bool negative = ((w >> 7) & 1u) != 0;
      const double u = static_cast<double>(w >> 11) * 0x1.0p-53;  // bits independent of i, sign
      double x = u * z.x[i];
      if (u < z.ratio[i]) return negative ? -x : x;
      if (i == 0) {  // tail beyond r (Marsaglia 1964)
        double a = 0.0;
        double b = 0.0;
        do {
          a = -detail::log_basic(open_uniform()) / detail::kZigR;
          b = -detail::log_basic(open_uniform());
        } while (b + b < a * a);
        x = detail::kZigR + a;
        return negative ? -x : x;
      }
      // Wedge between the layer's rectangle and the density.
      const double y = z.f[i] + uniform() * (z.f[i + 1] - z.f[i]);
      if (y < detail::exp_basic(-0.5 * x * x)) return negative ? -x : x;
    }
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  constexpr double open_uniform() {  // (0, 1): safe for log
    return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53;
  }

  std::array<std::uint64_t, 4> s_{};
};

}  // namespace vigil::sim
