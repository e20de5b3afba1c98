#pragma once
// CRC-32C (Castagnoli), the integrity check of every datagram and every message:
//   reflected polynomial 0x82F63B78 (normal form 0x1EDC6F41), init 0xFFFFFFFF, input and output
//   reflected, xor-out 0xFFFFFFFF; check value crc32c("123456789") = 0xE3069283.
// Table-driven, one table lookup per byte, no heap, O(n).
#include <cstdint>
#include <span>

namespace vigil::wire {

inline constexpr std::uint32_t kCrc32cPolynomialReflected = 0x82F63B78u;
inline constexpr std::uint32_t kCrc32cCheckValue = 0xE3069283u;

// Incremental form: update() over consecutive pieces equals one crc32c() over their
// concatenation.
class Crc32c {
 public:
  void update(std::span<const std::byte> data);
  std::uint32_t value() const { return state_ ^ 0xFFFFFFFFu; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

std::uint32_t crc32c(std::span<const std::byte> data);

}  // namespace vigil::wire
