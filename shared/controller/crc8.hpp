#pragma once
// CRC-8/SAE-J1850, the CRC of the controller link's end-to-end protection (as AUTOSAR's
// Crc_CalculateCRC8): polynomial 0x1D (x^8 + x^4 + x^3 + x^2 + 1), init 0xFF, not reflected
// (most significant bit first), xor-out 0xFF; check value crc8("123456789") = 0x4B.
// Table-driven, one lookup per byte, no heap, O(n).
#include <cstdint>
#include <span>

namespace vigil::ctl {

inline constexpr std::uint8_t kCrc8Polynomial = 0x1D;
inline constexpr std::uint8_t kCrc8Init = 0xFF;
inline constexpr std::uint8_t kCrc8XorOut = 0xFF;
inline constexpr std::uint8_t kCrc8CheckValue = 0x4B;

// Incremental form: update() over consecutive pieces equals one crc8() over their concatenation.
class Crc8 {
 public:
  void update(std::span<const std::uint8_t> data);
  void update(std::uint8_t byte);
  std::uint8_t value() const { return static_cast<std::uint8_t>(state_ ^ kCrc8XorOut); }

 private:
  std::uint8_t state_ = kCrc8Init;
};

std::uint8_t crc8(std::span<const std::uint8_t> data);

}  // namespace vigil::ctl
