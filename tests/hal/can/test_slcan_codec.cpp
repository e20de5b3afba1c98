// SLCAN text: hand-written Lawicel lines parse to the frames they describe and our formatter
// writes exactly those lines; replies (CR, BEL, z), other hosts' commands and malformed lines
// are told apart.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "hal/can/slcan_codec.hpp"

namespace vigil::hal {
namespace {

std::string fmt(const ctl::CanFrame& f) {
  char b[kSlcanMaxLine];
  const std::size_t n = slcan_format(f, b);
  return std::string(b, n);
}

TEST(SlcanCodec, FormatsLawicelLines) {
  ctl::CanFrame f;
  f.id = 0x100;
  f.dlc = 8;
  f.data = {0xAD, 0x03, 0x88, 0x13, 0xE2, 0x04, 0x00, 0x00};
  EXPECT_EQ(fmt(f), "t1008AD038813E2040000\r");
  f.id = 0x1ABCDEF;
  f.extended = true;
  f.dlc = 1;
  EXPECT_EQ(fmt(f), "T01ABCDEF1AD\r");
  f.remote = true;
  f.dlc = 4;
  EXPECT_EQ(fmt(f), "R01ABCDEF4\r");
  f.extended = false;
  f.id = 0x7;
  EXPECT_EQ(fmt(f), "r0074\r");
  f.remote = false;
  f.dlc = 0;
  EXPECT_EQ(fmt(f), "t0070\r");
  f.id = 0x800;  // not an 11-bit id
  EXPECT_EQ(fmt(f), "");
}

TEST(SlcanCodec, ParsesFramesWithAndWithoutTimestamps) {
  ctl::CanFrame f;
  ASSERT_EQ(slcan_parse("t1232ab0F", false, f), SlcanLine::kFrame);
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_EQ(f.dlc, 2);
  EXPECT_EQ(f.data[0], 0xAB);
  EXPECT_EQ(f.data[1], 0x0F);
  EXPECT_FALSE(f.extended);
  ASSERT_EQ(slcan_parse("t1232AB0F1A2B", false, f), SlcanLine::kFrame);  // + timestamp
  EXPECT_EQ(f.data[1], 0x0F);
  ASSERT_EQ(slcan_parse("T1FFFFFFF0", false, f), SlcanLine::kFrame);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x1FFFFFFFu);
  ASSERT_EQ(slcan_parse("r1008", false, f), SlcanLine::kFrame);
  EXPECT_TRUE(f.remote);
  EXPECT_EQ(f.dlc, 8);
}

TEST(SlcanCodec, TellsRepliesCommandsAndGarbageApart) {
  ctl::CanFrame f;
  EXPECT_EQ(slcan_parse("", false, f), SlcanLine::kAck);
  EXPECT_EQ(slcan_parse("", true, f), SlcanLine::kError);
  EXPECT_EQ(slcan_parse("z", false, f), SlcanLine::kTxAck);
  EXPECT_EQ(slcan_parse("Z", false, f), SlcanLine::kTxAck);
  for (const char* c : {"O", "C", "S6", "V1013", "N1234", "Z1"}) {
    EXPECT_EQ(slcan_parse(c, false, f), SlcanLine::kCommand) << c;
  }
  for (const char* bad : {"t", "t12", "t1239", "t123G", "t1232AB", "t1232ABCDE", "tXYZ0",
                          "T1234567", "T2FFFFFFF0", "t1232AB0F1A2", "t1232AB0F1A2G"}) {
    EXPECT_EQ(slcan_parse(bad, false, f), SlcanLine::kMalformed) << bad;
  }
}

TEST(SlcanCodec, RandomFramesRoundTrip) {
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) {
    ctl::CanFrame f;
    f.extended = rng() & 1u;
    f.remote = (rng() % 8u) == 0;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? 0x1FFFFFFFu : 0x7FFu);
    f.dlc = static_cast<std::uint8_t>(rng() % 9u);
    for (std::uint8_t k = 0; k < f.dlc && !f.remote; ++k)
      f.data[k] = static_cast<std::uint8_t>(rng());
    const std::string line = fmt(f);
    ASSERT_FALSE(line.empty());
    ASSERT_EQ(line.back(), '\r');
    ctl::CanFrame g;
    ASSERT_EQ(slcan_parse(std::string_view(line).substr(0, line.size() - 1), false, g),
              SlcanLine::kFrame)
        << line;
    EXPECT_EQ(g, f) << line;
  }
}

TEST(SlcanCodec, BitrateCodes) {
  EXPECT_EQ(slcan_bitrate_code(10000), '0');
  EXPECT_EQ(slcan_bitrate_code(500000), '6');
  EXPECT_EQ(slcan_bitrate_code(1000000), '8');
  EXPECT_FALSE(slcan_bitrate_code(300000));
}

}  // namespace
}  // namespace vigil::hal
