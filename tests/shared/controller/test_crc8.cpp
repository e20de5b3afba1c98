// CRC-8/SAE-J1850 against its catalogue check value, AUTOSAR's published test vectors and a
// bit-by-bit textbook implementation (independent of the table).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "shared/controller/crc8.hpp"

namespace vigil::ctl {
namespace {

std::uint8_t bitwise(const std::vector<std::uint8_t>& d) {
  unsigned crc = 0xFF;
  for (std::uint8_t b : d) {
    crc ^= b;
    for (int i = 0; i < 8; ++i)
      crc = (crc & 0x80) ? ((crc << 1) ^ 0x1D) & 0xFF : (crc << 1) & 0xFF;
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

TEST(Crc8, CheckValue) {
  const std::vector<std::uint8_t> s{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc8(s), 0x4B);
  EXPECT_EQ(kCrc8CheckValue, 0x4B);
}

TEST(Crc8, AutosarVectors) {
  // AUTOSAR SWS CRC Library, CRC8 (SAE-J1850) examples.
  EXPECT_EQ(crc8(std::vector<std::uint8_t>{0x00, 0x00, 0x00, 0x00}), 0x59);
  EXPECT_EQ(crc8(std::vector<std::uint8_t>{0xF2, 0x01, 0x83}), 0x37);
  EXPECT_EQ(crc8(std::vector<std::uint8_t>{0x0F, 0xAA, 0x00, 0x55}), 0x79);
  EXPECT_EQ(crc8(std::vector<std::uint8_t>{0x00, 0xFF, 0x55, 0x11}), 0xB8);
  EXPECT_EQ(crc8(std::vector<std::uint8_t>{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}),
            0xCB);
  EXPECT_EQ(crc8(std::vector<std::uint8_t>{0x92, 0x6B, 0x55}), 0x8C);
  EXPECT_EQ(crc8(std::vector<std::uint8_t>{0xFF, 0xFF, 0xFF, 0xFF}), 0x74);
}

TEST(Crc8, MatchesBitwiseAndIsIncremental) {
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    std::vector<std::uint8_t> d(static_cast<std::size_t>(n % 17));
    for (auto& b : d)
      b = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(crc8(d), bitwise(d));
    Crc8 c;
    const std::size_t half = d.size() / 2;
    c.update(std::span<const std::uint8_t>(d.data(), half));
    c.update(std::span<const std::uint8_t>(d.data() + half, d.size() - half));
    EXPECT_EQ(c.value(), crc8(d));
  }
}

TEST(Crc8, DetectsEverySingleBitError) {
  std::vector<std::uint8_t> d{0x56, 0x10, 0x03, 0x88, 0x13, 0xE8, 0x03, 0x00, 0x00};
  const std::uint8_t good = crc8(d);
  for (std::size_t byte = 0; byte < d.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      d[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_NE(crc8(d), good) << byte << ":" << bit;
      d[byte] ^= static_cast<std::uint8_t>(1u << bit);
    }
  }
}

}  // namespace
}  // namespace vigil::ctl
