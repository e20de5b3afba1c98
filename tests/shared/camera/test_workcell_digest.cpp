// The workcell digest a camera sends in its status (PROTOCOL.md 5.5.1): the byte layout and the
// digest of the page's example, which an independent implementation (workcell_digest_vector.py:
// struct.pack and the textbook CRC-32C) computes too; what changes it and what must not.
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include "shared/camera/workcell_digest.hpp"
#include "shared/config/error.hpp"
#include "shared/wire/crc32c.hpp"
#include "tests/shared/camera/digest_test_util.hpp"

namespace vigil::cam {
namespace {

constexpr std::string_view kUrdf = "<robot name=\"r\"/>\n";

// PROTOCOL.md 5.5.1's example.
Workcell example() {
  Workcell w;
  w.monitored_volume = {{-2.5, -2.5, 0.0}, {2.5, 2.5, 2.5}};
  Eigen::Matrix3d r;
  r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  w.robot_base.linear() = r;
  w.robot_base.translation() = Eigen::Vector3d(0.1, -0.2, 0.0);
  w.guarded_volumes = {{{0.5, -0.8, 0.0}, {0.8, 0.8, 0.5}}, {{-0.8, -0.8, 0.0}, {0.8, 0.8, 0.5}}};
  return w;
}

using test::i64_at;

TEST(WorkcellDigest, TheProtocolPagesExample) {
  const std::vector<std::byte> b = workcell_digest_bytes(example(), kUrdf);
  ASSERT_EQ(b.size(), 4u + 48 + 96 + 8 + kUrdf.size() + 8 + 2 * 48);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(b.data()), 4), "VWC1");
  EXPECT_EQ(i64_at(b, 4), -2'500'000);           // volume min x, µm
  EXPECT_EQ(i64_at(b, 4 + 5 * 8), 2'500'000);    // volume max z
  EXPECT_EQ(i64_at(b, 52 + 1 * 8), -1'000'000);  // base row 0, column 1
  EXPECT_EQ(i64_at(b, 52 + 3 * 8), 100'000);     // base row 0 translation
  EXPECT_EQ(i64_at(b, 52 + 7 * 8), -200'000);    // base row 1 translation
  EXPECT_EQ(i64_at(b, 148), static_cast<std::int64_t>(kUrdf.size()));
  const std::size_t guards = 156 + kUrdf.size();
  EXPECT_EQ(i64_at(b, guards), 2);
  EXPECT_EQ(i64_at(b, guards + 8), -800'000) << "sorted: the box starting at x = -0.8 first";
  EXPECT_EQ(i64_at(b, guards + 8 + 48), 500'000);
  EXPECT_EQ(workcell_digest(example(), kUrdf), 0xF0A0AE12u);  // workcell_digest_vector.py
  EXPECT_EQ(workcell_digest(example(), kUrdf), wire::crc32c(b));
}

TEST(WorkcellDigest, EachPartOfTheCellCountsAndFileNoiseDoesNot) {
  const std::uint32_t d = workcell_digest(example(), kUrdf);
  Workcell w = example();
  w.monitored_volume.max.z() = 2.4;
  EXPECT_NE(workcell_digest(w, kUrdf), d) << "monitored volume";
  w = example();
  w.robot_base.translation().x() += 0.001;
  EXPECT_NE(workcell_digest(w, kUrdf), d) << "robot base";
  EXPECT_NE(workcell_digest(example(), "<robot name=\"s\"/>\n"), d) << "URDF text";
  w = example();
  w.guarded_volumes.pop_back();
  EXPECT_NE(workcell_digest(w, kUrdf), d) << "a guard fewer";
  w = example();
  w.guarded_volumes[0].max.z() = 0.6;
  EXPECT_NE(workcell_digest(w, kUrdf), d) << "a guard's size";
  // The same cell: guards in another order, values off by rounding noise of a file round trip.
  w = example();
  std::swap(w.guarded_volumes[0], w.guarded_volumes[1]);
  w.monitored_volume.min.x() = -2.5 + 1e-12;
  w.robot_base.linear()(0, 0) = 6.123233995736766e-17;  // cos(pi/2)
  EXPECT_EQ(workcell_digest(w, kUrdf), d);
  // Halves round away from zero (1.5e-6 x 1e6 is 1.5 exactly in binary64).
  w = example();
  w.monitored_volume.min.x() = -1.5e-6;
  w.monitored_volume.max.x() = 1.5e-6;
  const std::vector<std::byte> halves = workcell_digest_bytes(w, kUrdf);
  EXPECT_EQ(i64_at(halves, 4), -2);
  EXPECT_EQ(i64_at(halves, 4 + 3 * 8), 2);
  // The URDF path is not part of it; its content is.
  w = example();
  w.robot_urdf = "/somewhere/else.urdf";
  EXPECT_EQ(workcell_digest(w, kUrdf), d);
}

// 0 on the wire means "no digest", so a cell whose CRC is 0 must digest to 1. Such a cell: the
// CRC is affine in the URDF's last 4 bytes (and invertible in them: a 32-bit CRC detects every
// 32-bit burst), so they are solved for over GF(2).
TEST(WorkcellDigest, ACellWhoseCrcIsZeroDigestsToOne) {
  Workcell w = example();
  w.guarded_volumes.clear();
  std::string urdf = std::string(kUrdf) + "<!--XXXX-->";
  const std::size_t at = urdf.size() - 7;  // the four X
  const auto crc_with = [&](std::uint32_t x) {
    for (int i = 0; i < 4; ++i)
      urdf[at + static_cast<std::size_t>(i)] = static_cast<char>((x >> (8 * i)) & 0xFFu);
    return wire::crc32c(workcell_digest_bytes(w, urdf));
  };
  const std::uint32_t c = crc_with(0);
  std::array<std::uint32_t, 32> col{};  // column i: the CRC's change for bit i of x
  for (int i = 0; i < 32; ++i)
    col[static_cast<std::size_t>(i)] = crc_with(1u << i) ^ c;
  // Gauss-Jordan on rows of [A | c]: row r is bit r of every column, and of c.
  std::array<std::uint64_t, 32> rows{};
  for (int r = 0; r < 32; ++r) {
    for (int i = 0; i < 32; ++i)
      rows[static_cast<std::size_t>(r)] |=
          std::uint64_t{(col[static_cast<std::size_t>(i)] >> r) & 1u} << i;
    rows[static_cast<std::size_t>(r)] |= std::uint64_t{(c >> r) & 1u} << 32;
  }
  for (int i = 0; i < 32; ++i) {
    int pivot = i;
    while (pivot < 32 && ((rows[static_cast<std::size_t>(pivot)] >> i) & 1u) == 0)
      ++pivot;
    ASSERT_LT(pivot, 32) << "not invertible";
    std::swap(rows[static_cast<std::size_t>(i)], rows[static_cast<std::size_t>(pivot)]);
    for (int r = 0; r < 32; ++r) {
      if (r != i && ((rows[static_cast<std::size_t>(r)] >> i) & 1u) != 0)
        rows[static_cast<std::size_t>(r)] ^= rows[static_cast<std::size_t>(i)];
    }
  }
  std::uint32_t x = 0;
  for (int i = 0; i < 32; ++i)
    x |= static_cast<std::uint32_t>((rows[static_cast<std::size_t>(i)] >> 32) & 1u) << i;
  ASSERT_EQ(crc_with(x), 0u);
  EXPECT_EQ(workcell_digest(w, urdf), 1u);
}

TEST(WorkcellDigest, ReadsTheUrdfAndNamesItWhenItCannot) {
  const std::string path =
      "/tmp/vigil_test_workcell_digest_" + std::to_string(::getpid()) + ".urdf";
  {
    std::ofstream f(path, std::ios::binary);
    f << kUrdf;
  }
  Workcell w = example();
  w.robot_urdf = path;
  EXPECT_EQ(workcell_digest(w), workcell_digest(example(), kUrdf));
  std::remove(path.c_str());
  try {
    workcell_digest(w);
    FAIL() << "no error for a missing URDF";
  } catch (const config::Error& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), "robot_urdf");
  }
}

}  // namespace
}  // namespace vigil::cam
