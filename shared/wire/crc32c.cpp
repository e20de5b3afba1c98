#include "shared/wire/crc32c.hpp"

#include <array>

namespace vigil::wire {
namespace {

constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k)
      c = (c & 1u) ? (c >> 1) ^ kCrc32cPolynomialReflected : c >> 1;
    t[i] = c;
  }
  return t;
}

constexpr std::array<std::uint32_t, 256> kTable = make_table();

}  // namespace

void Crc32c::update(std::span<const std::byte> data) {
  std::uint32_t c = state_;
  for (std::byte b : data)
    c = kTable[(c ^ std::to_integer<std::uint32_t>(b)) & 0xFFu] ^ (c >> 8);
  state_ = c;
}

std::uint32_t crc32c(std::span<const std::byte> data) {
  Crc32c c;
  c.update(data);
  return c.value();
}

}  // namespace vigil::wire
