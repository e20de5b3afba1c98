// PGM and .npy parsing of replay frame files: what the recorder writes is accepted (the .npy
// header from hal/sim/recorder.hpp's npy_header_f32), as are other valid writers' variants
// (comments in PGM headers, other key order and quotes in .npy dicts); every corruption is
// refused with a message that says what is wrong. Files written by numpy and OpenCV
// themselves are read in test_replay.cpp (ReplayNumpyOpenCv, driven by a Python script).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "hal/replay/frame_files.hpp"
#include "hal/sim/recorder.hpp"
#include "tests/hal/sim/sim_test_util.hpp"

namespace vigil::replay {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) {
  return {s.begin(), s.end()};
}

std::string pgm8(int w, int h, const std::string& header_extra = "") {
  std::string s = "P5\n" + header_extra + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int i = 0; i < w * h; ++i)
    s += static_cast<char>(i * 7);
  return s;
}

struct Parsed {
  bool ok = false;
  std::string error;
  std::span<const std::uint8_t> samples;
};

Parsed pgm(const std::vector<std::uint8_t>& f, int w, int h, int maxval) {
  Parsed p;
  Message m;
  p.ok = parse_pgm(f, w, h, maxval, p.samples, m);
  p.error = std::string(m.view());
  return p;
}

Parsed npy(const std::vector<std::uint8_t>& f, int rows, int cols) {
  Parsed p;
  Message m;
  p.ok = parse_npy_f32(f, rows, cols, p.samples, m);
  p.error = std::string(m.view());
  return p;
}

TEST(FrameFiles, Pgm8AndComments) {
  const auto f = bytes(pgm8(4, 3, "# written by hand\n"));
  const Parsed p = pgm(f, 4, 3, 255);
  ASSERT_TRUE(p.ok) << p.error;
  ASSERT_EQ(p.samples.size(), 12u);
  EXPECT_EQ(p.samples[5], 35);
  // Tabs, CR LF and comments between every field are all Netpbm.
  const auto g = bytes("P5\t4 #w\r\n 3\n#max\n255\n" + std::string(12, 'x'));
  EXPECT_TRUE(pgm(g, 4, 3, 255).ok) << pgm(g, 4, 3, 255).error;
}

TEST(FrameFiles, Pgm16IsBigEndian) {
  std::string s = "P5\n2 1\n65535\n";
  s += std::string("\x12\x34\xAB\xCD", 4);
  const auto f = bytes(s);
  const Parsed p = pgm(f, 2, 1, 65535);
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(load_u16_be(p.samples, 0), 0x1234);
  EXPECT_EQ(load_u16_be(p.samples, 1), 0xABCD);
}

TEST(FrameFiles, PgmCorruptions) {
  EXPECT_EQ(pgm(bytes("P2\n4 3\n255\n"), 4, 3, 255).error,
            "not a binary PGM: magic 'P2', expected 'P5'");
  EXPECT_EQ(pgm(bytes(std::string("\x93NUMPY", 6)), 4, 3, 255).error,
            "not a binary PGM: magic 0x93 0x4e, expected 'P5'");
  EXPECT_EQ(pgm(bytes("P"), 4, 3, 255).error, "truncated: 1 bytes, no PGM header");
  EXPECT_EQ(pgm(bytes("P5\n4 3\n"), 4, 3, 255).error,
            "bad PGM header: expected width, height and maxval");
  EXPECT_EQ(pgm(bytes("P5\n4 3\n255"), 4, 3, 255).error,
            "bad PGM header: no whitespace after maxval");
  EXPECT_EQ(pgm(bytes(pgm8(5, 3)), 4, 3, 255).error, "size 5x3 != 4x3");
  std::string wrong_max = pgm8(4, 3);
  wrong_max.replace(wrong_max.find("255"), 3, "1000");
  EXPECT_EQ(pgm(bytes(wrong_max), 4, 3, 255).error, "maxval 1000 != 255 (8-bit image expected)");
  EXPECT_EQ(pgm(bytes(pgm8(4, 3)), 4, 3, 65535).error,
            "maxval 255 != 65535 (16-bit image expected)");
  std::string truncated = pgm8(4, 3);
  truncated.resize(truncated.size() - 5);
  EXPECT_EQ(pgm(bytes(truncated), 4, 3, 255).error, "truncated: 7 of 12 sample bytes");
  EXPECT_EQ(pgm(bytes(pgm8(4, 3) + "xy"), 4, 3, 255).error, "2 bytes after the 12 sample bytes");
  EXPECT_FALSE(pgm(bytes("P5\n99999999999 3\n255\n"), 4, 3, 255).ok);  // no overflow
}

std::vector<std::uint8_t> npy_file(const std::string& header_dict, std::size_t floats,
                                   std::uint8_t major = 1) {
  std::string h = header_dict;
  const std::size_t unpadded = 10 + h.size() + 1;
  h.append((64 - unpadded % 64) % 64, ' ');
  h += '\n';
  std::string s = "\x93NUMPY";
  s += static_cast<char>(major);
  s += '\0';
  s += static_cast<char>(h.size() & 0xFF);
  s += static_cast<char>(h.size() >> 8);
  s += h;
  for (std::size_t i = 0; i < floats; ++i) {
    const float v = 0.25f * static_cast<float>(i);
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    for (int b = 0; b < 4; ++b)
      s += static_cast<char>((u >> (8 * b)) & 0xFF);
  }
  return bytes(s);
}

TEST(FrameFiles, NpyAsTheRecorderWritesIt) {
  std::string s = sim::npy_header_f32(3, 4);
  for (int i = 0; i < 12; ++i) {
    const float v = 0.25f * static_cast<float>(i);
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    for (int b = 0; b < 4; ++b)
      s += static_cast<char>((u >> (8 * b)) & 0xFF);
  }
  const auto file = bytes(s);  // outlives p: p.samples points into it
  const Parsed p = npy(file, 3, 4);
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(load_f32_le(p.samples, 11), 2.75f);
}

TEST(FrameFiles, NpyDictVariants) {
  // Any key order, double quotes, no trailing comma, no space.
  const auto a = npy_file("{\"shape\":(3,4),\"fortran_order\":False,\"descr\":\"<f4\"}", 12);
  EXPECT_TRUE(npy(a, 3, 4).ok) << npy(a, 3, 4).error;
}

TEST(FrameFiles, NpyCorruptions) {
  const std::string good = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }";
  EXPECT_EQ(
      npy(npy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 5), }", 15), 3, 4).error,
      "shape (3, 5) != (3, 4)");
  EXPECT_EQ(
      npy(npy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (12,), }", 12), 3, 4).error,
      "1-dimensional array, expected shape (3, 4)");
  EXPECT_EQ(
      npy(npy_file("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }", 24), 3, 4).error,
      "dtype '<f8' != '<f4' (little-endian float32)");
  EXPECT_EQ(
      npy(npy_file("{'descr': '>f4', 'fortran_order': False, 'shape': (3, 4), }", 12), 3, 4).error,
      "dtype '>f4' != '<f4' (little-endian float32)");
  EXPECT_EQ(
      npy(npy_file("{'descr': '<f4', 'fortran_order': True, 'shape': (3, 4), }", 12), 3, 4).error,
      "fortran_order True: expected C order (False)");
  EXPECT_EQ(npy(npy_file("{'descr': '<f4', 'shape': (3, 4), }", 12), 3, 4).error,
            "bad .npy header: missing fortran_order");
  EXPECT_EQ(
      npy(npy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), 'x': 1}", 12), 3, 4)
          .error,
      "bad .npy header: unknown key 'x'");
  EXPECT_EQ(npy(npy_file(good, 12, 2), 3, 4).error, "unsupported .npy version 2.0 (expected 1.0)");
  auto magic = npy_file(good, 12);
  magic[1] = 'n';
  EXPECT_EQ(npy(magic, 3, 4).error, "not a .npy file: bad magic (expected \\x93NUMPY)");
  auto truncated = npy_file(good, 12);
  truncated.resize(truncated.size() - 6);
  EXPECT_EQ(npy(truncated, 3, 4).error, "truncated: 42 of 48 data bytes");
  auto longer = npy_file(good, 13);
  EXPECT_EQ(npy(longer, 3, 4).error, "4 bytes after the 48 data bytes");
  auto header_cut = npy_file(good, 0);
  header_cut.resize(30);
  EXPECT_EQ(npy(header_cut, 3, 4).error, "truncated: header of 118 bytes, file of 30");
  EXPECT_EQ(npy(bytes("\x93NUM"), 3, 4).error, "truncated: 4 bytes, no .npy header");
  EXPECT_EQ(npy(npy_file("{'descr': '<f4' 'fortran_order': False}", 12), 3, 4).error,
            "bad .npy header at byte 26: expected ',' or '}'");
}

TEST(FrameFiles, ReadFileReportsOpenErrorsAndOversizedFiles) {
  sim::test_util::TempDir dir("vigil_frame_files_");
  std::vector<std::uint8_t> buffer(16);
  std::size_t size = 0;
  Message m;
  EXPECT_FALSE(read_file((dir.path() / "missing.pgm").c_str(), buffer, size, m));
  EXPECT_EQ(m.view(), "cannot open: No such file or directory");
  dir.write("small", "0123456789");
  EXPECT_TRUE(read_file((dir.path() / "small").c_str(), buffer, size, m));
  EXPECT_EQ(size, 10u);
  EXPECT_EQ(buffer[9], '9');
  dir.write("big", std::string(16, 'x'));  // the buffer is one larger than any valid file
  EXPECT_FALSE(read_file((dir.path() / "big").c_str(), buffer, size, m));
  EXPECT_EQ(m.view(), "larger than 15 bytes: not a frame of this camera");
  EXPECT_FALSE(read_file(dir.path().c_str(), buffer, size, m));  // a directory
  EXPECT_EQ(m.view(), "cannot read: Is a directory");
}

TEST(FrameFiles, MessageIsCutNotOverflowed) {
  Message m;
  const std::string longer(2000, 'a');
  m.set("%s", longer.c_str());
  EXPECT_EQ(m.view().size(), 767u);
}

}  // namespace
}  // namespace vigil::replay
