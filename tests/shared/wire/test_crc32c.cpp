// CRC-32C against three independent oracles: the catalogue check value, the RFC 3720 (iSCSI)
// appendix B.4 vectors, a bit-at-a-time C++ reference written from the non-reflected definition,
// and a pure-python reference (crc32c_reference.py) run on random buffers.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "shared/wire/crc32c.hpp"

namespace vigil::wire {
namespace {

std::vector<std::byte> as_bytes(const std::string& s) {
  std::vector<std::byte> b;
  for (char c : s)
    b.push_back(static_cast<std::byte>(c));
  return b;
}

std::uint32_t reflect(std::uint32_t v, int bits) {
  std::uint32_t r = 0;
  for (int i = 0; i < bits; ++i)
    r |= ((v >> i) & 1u) << (bits - 1 - i);
  return r;
}

// MSB-first shift register with the normal polynomial; reflection done explicitly.
std::uint32_t crc32c_bitwise(const std::vector<std::byte>& data) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::byte b : data) {
    crc ^= reflect(std::to_integer<std::uint32_t>(b), 8) << 24;
    for (int k = 0; k < 8; ++k)
      crc = (crc & 0x80000000u) ? (crc << 1) ^ 0x1EDC6F41u : crc << 1;
  }
  return reflect(crc, 32) ^ 0xFFFFFFFFu;
}

TEST(Crc32c, CheckValue) {
  EXPECT_EQ(crc32c(as_bytes("123456789")), 0xE3069283u);
  EXPECT_EQ(kCrc32cCheckValue, 0xE3069283u);
  EXPECT_EQ(crc32c({}), 0u);  // init and xor-out cancel on empty input
}

TEST(Crc32c, Rfc3720Vectors) {
  std::vector<std::byte> zeros(32, std::byte{0}), ones(32, std::byte{0xFF}), inc(32), dec(32);
  for (int i = 0; i < 32; ++i) {
    inc[static_cast<std::size_t>(i)] = static_cast<std::byte>(i);
    dec[static_cast<std::size_t>(i)] = static_cast<std::byte>(31 - i);
  }
  EXPECT_EQ(crc32c(zeros), 0x8A9136AAu);
  EXPECT_EQ(crc32c(ones), 0x62A8AB43u);
  EXPECT_EQ(crc32c(inc), 0x46DD794Eu);
  EXPECT_EQ(crc32c(dec), 0x113FDB5Cu);
}

TEST(Crc32c, MatchesBitwiseReferenceAndIsIncremental) {
  std::mt19937 rng(7);
  for (int t = 0; t < 300; ++t) {
    std::vector<std::byte> d(rng() % 3000);
    for (auto& b : d)
      b = static_cast<std::byte>(rng());
    const std::uint32_t expected = crc32c_bitwise(d);
    ASSERT_EQ(crc32c(d), expected) << "length " << d.size();
    const std::size_t cut = d.empty() ? 0 : rng() % d.size();
    Crc32c c;
    c.update(std::span<const std::byte>(d).first(cut));
    c.update(std::span<const std::byte>(d).subspan(cut));
    ASSERT_EQ(c.value(), expected);
  }
}

TEST(Crc32c, MatchesPythonReference) {
  const std::string script =
      std::string(VIGIL_SOURCE_DIR) + "/tests/shared/wire/crc32c_reference.py";
  // python3 is part of the project's set-up (toolchain/setup-debian.sh): its absence is a failure.
  ASSERT_EQ(std::system("python3 -c 'pass' >/dev/null 2>&1"), 0)
      << "python3 is needed for this oracle";
  char tmpl[] = "/tmp/vigil_crc32c_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::filesystem::path dir(tmpl);
  std::mt19937 rng(11);
  std::vector<std::uint32_t> ours;
  std::string cmd = "python3 '" + script + "'";
  for (int i = 0; i < 20; ++i) {
    std::vector<std::byte> d(i == 0 ? 0 : rng() % 2000);
    for (auto& b : d)
      b = static_cast<std::byte>(rng());
    const auto path = dir / ("buf" + std::to_string(i));
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(d.data()), static_cast<std::streamsize>(d.size()));
    ours.push_back(crc32c(d));
    cmd += " '" + path.string() + "'";
  }
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::vector<std::uint32_t> theirs;
  char line[64];
  while (std::fgets(line, sizeof line, p) != nullptr) {
    theirs.push_back(static_cast<std::uint32_t>(std::strtoul(line, nullptr, 16)));
  }
  const int rc = pclose(p);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(rc, 0);
  EXPECT_EQ(theirs, ours);
}

}  // namespace
}  // namespace vigil::wire
