// CRC-8/SAE-J1850 with a table built at compile time (MSB-first shift register).
#include "shared/controller/crc8.hpp"

#include <array>

namespace vigil::ctl {
namespace {

constexpr std::array<std::uint8_t, 256> make_table() {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned r = i;
    for (int b = 0; b < 8; ++b)
      r = (r & 0x80u) ? ((r << 1) ^ kCrc8Polynomial) : (r << 1);
    t[i] = static_cast<std::uint8_t>(r & 0xFFu);
  }
  return t;
}
constexpr std::array<std::uint8_t, 256> kTable = make_table();

}  // namespace

void Crc8::update(std::uint8_t byte) {
  state_ = kTable[static_cast<std::uint8_t>(state_ ^ byte)];
}

void Crc8::update(std::span<const std::uint8_t> data) {
  for (const std::uint8_t b : data)
    update(b);
}

std::uint8_t crc8(std::span<const std::uint8_t> data) {
  Crc8 c;
  c.update(data);
  return c.value();
}

}  // namespace vigil::ctl
