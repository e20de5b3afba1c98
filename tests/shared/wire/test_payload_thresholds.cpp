// Type 6, foreground thresholds, and the frame info's thresholds generation (PROTOCOL.md 5.1,
// 5.9, revision 3): round trip, the hand-written layout, and every rejection.
#include <gtest/gtest.h>

#include <vector>

#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

Limits limits_for(std::uint16_t w, std::uint16_t h) {
  Limits l;
  l.max_width = w;
  l.max_height = h;
  return l;
}

TEST(PayloadThresholds, RoundTripAndLayout) {
  const std::vector<float> t{0.5f, 1.25f, kInf, 0.0f, 7.5f, -0.25f};
  Bytes buf(64);
  const Bytes p = encoded(encode_thresholds({9, 3, 2}, t, buf), buf);
  ASSERT_EQ(p.size(), thresholds_size(3, 2));
  ASSERT_EQ(p.size(), 8u + 4u * 6u);
  // Hand-written layout: u8 generation, u8 kind, u16 reserved, u16 width, u16 height, f32 x n.
  EXPECT_EQ(load_u8(p.data()), 9);
  EXPECT_EQ(load_u8(p.data() + 1), 0);
  EXPECT_EQ(load_u16(p.data() + 2), 0);
  EXPECT_EQ(load_u16(p.data() + 4), 3);
  EXPECT_EQ(load_u16(p.data() + 6), 2);
  EXPECT_EQ(load_f32(p.data() + 8 + 4 * 2), kInf);
  EXPECT_EQ(load_f32(p.data() + 8 + 4 * 4), 7.5f);

  ThresholdsInfo info;
  std::vector<float> out(6, -1.0f);
  ASSERT_EQ(decode_thresholds(p, limits_for(3, 2), info, out), Error::kOk);
  EXPECT_EQ(info, (ThresholdsInfo{9, 3, 2}));
  EXPECT_EQ(out, t);
  expect_length_exact(PayloadType::kForegroundThresholds, p, limits_for(3, 2));
}

TEST(PayloadThresholds, EncoderRefusesBadInput) {
  Bytes buf(64);
  const std::vector<float> t(6, 1.0f);
  EXPECT_EQ(encode_thresholds({0, 3, 2}, t, buf).error, Error::kBadArgument);  // generation 0
  EXPECT_EQ(encode_thresholds({1, 2, 2}, t, buf).error, Error::kBadArgument);  // size mismatch
  EXPECT_EQ(encode_thresholds({1, 0, 2}, {}, buf).error, Error::kBadArgument);
  for (const float bad : {kNaN, -kInf}) {
    std::vector<float> b = t;
    b[4] = bad;
    EXPECT_EQ(encode_thresholds({1, 3, 2}, b, buf).error, Error::kBadArgument) << bad;
  }
  Bytes small(8 + 4 * 5);
  EXPECT_EQ(encode_thresholds({1, 3, 2}, t, small).error, Error::kNoSpace);
}

TEST(PayloadThresholds, DecoderRejectsEveryBadField) {
  Bytes buf(64);
  const std::vector<float> t(6, 2.0f);
  const Bytes good = encoded(encode_thresholds({4, 3, 2}, t, buf), buf);
  const Limits lim = limits_for(3, 2);
  ThresholdsInfo info;
  std::vector<float> out(6, -1.0f);
  auto decode = [&](const Bytes& p) { return decode_thresholds(p, lim, info, out); };
  Bytes p = good;
  p[0] = std::byte{0};  // generation 0
  EXPECT_EQ(decode(p), Error::kBadValue);
  p = good;
  p[1] = std::byte{1};  // colour cameras send none
  EXPECT_EQ(decode(p), Error::kBadValue);
  p = good;
  p[3] = std::byte{1};  // reserved
  EXPECT_EQ(decode(p), Error::kReservedNonZero);
  p = good;
  store_u16(p.data() + 4, 0);
  EXPECT_EQ(decode(p), Error::kBadValue);
  p = good;
  store_u16(p.data() + 4, 4);  // wider than the receiver's image
  EXPECT_EQ(decode(p), Error::kCapacity);
  for (const float bad : {kNaN, -kInf}) {
    p = good;
    store_f32(p.data() + 8 + 4 * 5, bad);
    std::fill(out.begin(), out.end(), -1.0f);
    EXPECT_EQ(decode(p), Error::kBadValue) << bad;
    EXPECT_EQ(out[0], -1.0f) << "a rejected payload is not copied";
  }
  std::vector<float> wrong(5);
  EXPECT_EQ(decode_thresholds(good, lim, info, wrong), Error::kBadArgument);
  EXPECT_EQ(decode_thresholds(good, lim, info, {}), Error::kOk);  // validate only
}

TEST(PayloadThresholds, FrameInfoCarriesTheGeneration) {
  // A depth frame names its thresholds' generation; a colour frame must not name any.
  SegmentationInfo si;
  si.frame.thresholds = 200;
  si.width = 2;
  si.height = 1;
  const std::vector<std::uint8_t> fg{1, 0}, valid{1, 1};
  const std::vector<float> range{1.0f, 2.0f};
  Bytes buf(128);
  const Bytes p = encoded(encode_segmentation(si, fg, range, valid, buf), buf);
  EXPECT_EQ(load_u8(p.data() + 11), 200);
  SegmentationInfo back;
  std::vector<std::uint8_t> f2(2), v2(2);
  std::vector<float> r2(2);
  ASSERT_EQ(decode_segmentation(p, limits_for(2, 1), back, f2, r2, v2), Error::kOk);
  EXPECT_EQ(back.frame.thresholds, 200);

  SegmentationInfo colour;
  colour.frame.camera = CameraKind::kColour;
  colour.frame.thresholds = 1;
  colour.width = 2;
  colour.height = 1;
  EXPECT_EQ(encode_segmentation(colour, fg, {}, {}, buf).error, Error::kBadArgument);
  colour.frame.thresholds = 0;
  Bytes c = encoded(encode_segmentation(colour, fg, {}, {}, buf), buf);
  c[11] = std::byte{1};
  EXPECT_EQ(validate_payload(PayloadType::kSegmentationImage, c, limits_for(2, 1)),
            Error::kBadValue);
}

}  // namespace
}  // namespace vigil::wire::test
