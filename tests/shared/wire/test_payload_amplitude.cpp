// Depth amplitude on the wire (PROTOCOL.md 5.2, 5.3): the layouts of types 0..3 with amplitude
// against hand-written bytes, round trips, the documented sizes of a PMD camera, and the
// decoders' rejection of non-finite, negative, misplaced and truncated amplitudes. The
// range-only layouts (a camera without amplitude) stay valid and decode with has_amplitude false.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "shared/wire/payload.hpp"
#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

// ---- sizes (PROTOCOL.md 5.2, 5.3: the PMD 160 x 120 figures) --------------------------------

TEST(PayloadAmplitude, DocumentedSizesOfAPmdCamera) {
  // n = 19200 pixels: range 4n, amplitude 4n, bit planes n / 8 = 2400.
  EXPECT_EQ(raw_image_size(CameraKind::kDepth, 160, 120), 79220u);
  EXPECT_EQ(raw_image_size(CameraKind::kDepth, 160, 120, true), 156020u);
  EXPECT_EQ(segmentation_size(CameraKind::kDepth, 160, 120), 81620u);
  EXPECT_EQ(segmentation_size(CameraKind::kDepth, 160, 120, true), 158420u);
  // Colour payloads do not change.
  EXPECT_EQ(raw_image_size(CameraKind::kColour, 640, 480, true), 20u + 640u * 480u);
  EXPECT_EQ(segmentation_size(CameraKind::kColour, 640, 480, true), 20u + 640u * 480u / 8u);
  // Per pixel: type 2 8 -> 12 bytes, type 3 24 -> 28 bytes (one amplitude per point pair).
  EXPECT_EQ(object_pixels_size(CameraKind::kDepth, 1, 100, true) -
                object_pixels_size(CameraKind::kDepth, 1, 0, true),
            1200u);
  EXPECT_EQ(object_pixels_size(CameraKind::kColour, 1, 100, true),
            object_pixels_size(CameraKind::kColour, 1, 100));
  EXPECT_EQ(object_points_size(1, 200, true) - object_points_size(1, 0, true), 2800u);
}

// ---- type 0 / 1 --------------------------------------------------------------------------------

TEST(PayloadAmplitude, RawDepthLayout) {
  RawImageInfo info;
  info.frame.frame_number = 1;
  info.frame.robot_state_sequence = 2;
  info.width = 3;
  info.height = 1;
  const float range[] = {1.0f, 7.0f, 2.0f};  // 7 is dropped: the pixel is invalid
  const std::uint8_t valid[] = {1, 0, 1};
  const float amplitude[] = {0.5f, 0.25f, 1.0f};  // 0.25 is dropped too
  const Bytes expected = bytes_of(
      {0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // frame info
       0x03, 0x00, 0x01, 0x00,                                                  // 3 x 1
       0x03, 0x00, 0x00, 0x00,  // format depth + amplitude, pattern, reserved
       0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40,  // ranges 1, 0, 2
       0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F,  // amp .5, 0, 1
       0x05});                                                                  // valid bits 101
  Bytes buf(64);
  const Bytes p = encoded(encode_raw_depth(info, range, valid, amplitude, buf), buf);
  EXPECT_EQ(p, expected);
  EXPECT_EQ(p.size(), raw_image_size(CameraKind::kDepth, 3, 1, true));
  RawImageInfo got;
  std::vector<float> r(3), a(3, -1.0f);
  std::vector<std::uint8_t> v(3);
  ASSERT_EQ(decode_raw_image(p, generous_limits(), got, r, v, a, {}), Error::kOk);
  EXPECT_TRUE(got.has_amplitude);
  EXPECT_EQ(a, (std::vector<float>{0.5f, 0.0f, 1.0f}));
  expect_length_exact(PayloadType::kRawImage, p, generous_limits());
}

TEST(PayloadAmplitude, ImagesRoundTrip) {
  std::mt19937 rng(13);
  const Limits limits = generous_limits();
  for (int t = 0; t < 12; ++t) {
    const auto w = static_cast<std::uint16_t>(1 + rng() % 90);
    const auto h = static_cast<std::uint16_t>(1 + rng() % 70);
    const std::size_t n = std::size_t{w} * h;
    std::vector<float> range(n), amplitude(n);
    std::vector<std::uint8_t> valid(n), fg(n);
    for (std::size_t i = 0; i < n; ++i) {
      valid[i] = static_cast<std::uint8_t>(rng() % 3 != 0);
      fg[i] = static_cast<std::uint8_t>(rng() % 4 == 0);
      range[i] = valid[i] ? static_cast<float>(rng() % 100000) * 1e-4f : 0.0f;
      amplitude[i] = valid[i] ? static_cast<float>(rng() % 1000) * 1e-3f : 0.0f;
    }
    RawImageInfo info;
    info.frame.frame_number = static_cast<std::uint32_t>(rng());
    info.width = w;
    info.height = h;
    Bytes buf(raw_image_size(CameraKind::kDepth, w, h, true));
    const Bytes p = encoded(encode_raw_depth(info, range, valid, amplitude, buf), buf);
    EXPECT_EQ(p.size(), buf.size());
    RawImageInfo got;
    std::vector<float> r2(n, -1.0f), a2(n, -1.0f);
    std::vector<std::uint8_t> v2(n, 9);
    ASSERT_EQ(decode_raw_image(p, limits, got, r2, v2, a2, {}), Error::kOk);
    info.has_amplitude = true;
    EXPECT_EQ(got, info);
    EXPECT_EQ(r2, range);
    EXPECT_EQ(v2, valid);
    EXPECT_EQ(a2, amplitude);

    SegmentationInfo sinfo;
    sinfo.frame.frame_number = 5;
    sinfo.width = w;
    sinfo.height = h;
    Bytes sbuf(segmentation_size(CameraKind::kDepth, w, h, true));
    const Bytes s = encoded(encode_segmentation(sinfo, fg, range, valid, amplitude, sbuf), sbuf);
    EXPECT_EQ(s.size(), sbuf.size());
    EXPECT_EQ(std::to_integer<int>(s[16]), 2);  // has depth: range + amplitude
    SegmentationInfo sgot;
    std::vector<std::uint8_t> fg2(n);
    std::fill(a2.begin(), a2.end(), -1.0f);
    ASSERT_EQ(decode_segmentation(s, limits, sgot, fg2, r2, v2, a2), Error::kOk);
    sinfo.has_amplitude = true;
    EXPECT_EQ(sgot, sinfo);
    EXPECT_EQ(fg2, fg);
    EXPECT_EQ(r2, range);
    EXPECT_EQ(a2, amplitude);
    if (t < 2) {
      expect_length_exact(PayloadType::kRawImage, p, limits);
      expect_length_exact(PayloadType::kSegmentationImage, s, limits);
    }
  }
}

TEST(PayloadAmplitude, RangeOnlyImagesStayValid) {
  // A camera without amplitude (a recording without amplitude files) sends the range-only
  // layouts; they decode with has_amplitude false and leave the amplitude span alone.
  RawImageInfo info;
  info.width = 4;
  info.height = 2;
  std::vector<float> range(8, 1.0f), a(8, -1.0f);
  std::vector<std::uint8_t> valid(8, 1), fg(8, 0);
  Bytes buf(256);
  const Bytes p = encoded(encode_raw_depth(info, range, valid, buf), buf);
  EXPECT_EQ(std::to_integer<int>(p[16]), 1);
  RawImageInfo got;
  std::vector<float> r(8);
  std::vector<std::uint8_t> v(8);
  ASSERT_EQ(decode_raw_image(p, generous_limits(), got, r, v, a, {}), Error::kOk);
  EXPECT_FALSE(got.has_amplitude);
  EXPECT_EQ(a, std::vector<float>(8, -1.0f));
  SegmentationInfo sinfo;
  sinfo.width = 4;
  sinfo.height = 2;
  const Bytes s = encoded(encode_segmentation(sinfo, fg, range, valid, buf), buf);
  SegmentationInfo sgot;
  ASSERT_EQ(decode_segmentation(s, generous_limits(), sgot, fg, r, v, a), Error::kOk);
  EXPECT_FALSE(sgot.has_amplitude);
  EXPECT_EQ(s.size(), segmentation_size(CameraKind::kDepth, 4, 2));
}

TEST(PayloadAmplitude, ImageValidation) {
  const Limits limits = generous_limits();
  RawImageInfo info;
  info.width = 4;
  info.height = 3;
  const std::size_t n = 12;
  std::vector<float> range(n, 1.0f), amplitude(n, 0.5f);
  std::vector<std::uint8_t> valid(n, 1), fg(n, 0);
  Bytes buf(512);
  // Encoder: a valid pixel's amplitude must be finite and >= 0; an invalid one's is not sent.
  for (const float bad : {kNaN, kInf, -0.5f}) {
    amplitude[5] = bad;
    EXPECT_EQ(encode_raw_depth(info, range, valid, amplitude, buf).error, Error::kBadArgument);
    EXPECT_EQ(encode_segmentation({info.frame, 4, 3}, fg, range, valid, amplitude, buf).error,
              Error::kBadArgument);
  }
  valid[5] = 0;
  EXPECT_TRUE(encode_raw_depth(info, range, valid, amplitude, buf).ok());
  amplitude[5] = 0.5f;
  EXPECT_EQ(
      encode_raw_depth(info, range, valid, std::span<const float>(amplitude).first(11), buf).error,
      Error::kBadArgument);
  info.frame.camera = CameraKind::kColour;  // a colour camera has no amplitude
  EXPECT_EQ(encode_segmentation({info.frame, 4, 3}, fg, {}, {}, amplitude, buf).error,
            Error::kBadArgument);
  info.frame.camera = CameraKind::kDepth;

  const Bytes raw = encoded(encode_raw_depth(info, range, valid, amplitude, buf), buf);
  const Bytes seg =
      encoded(encode_segmentation({info.frame, 4, 3}, fg, range, valid, amplitude, buf), buf);
  RawImageInfo out;
  SegmentationInfo sout;
  std::vector<float> r(n), a(n);
  std::vector<std::uint8_t> v(n), f(n);
  ASSERT_EQ(decode_raw_image(raw, limits, out, r, v, a, {}), Error::kOk);
  EXPECT_EQ(a[5], 0.0f);                  // invalid: sent as 0
  const std::size_t amp_at = 20 + 4 * n;  // amplitude plane offset (both types)
  for (const Bytes* good : {&raw, &seg}) {
    const PayloadType type =
        good == &raw ? PayloadType::kRawImage : PayloadType::kSegmentationImage;
    for (const float bad : {kNaN, kInf, -0.5f}) {
      Bytes p = *good;
      store_f32(p.data() + amp_at + 4 * 2, bad);  // valid pixel
      EXPECT_EQ(validate_payload(type, p, limits), Error::kBadValue);
    }
    Bytes p = *good;
    store_f32(p.data() + amp_at + 4 * 5, 0.5f);  // invalid pixel with an amplitude
    EXPECT_EQ(validate_payload(type, p, limits), Error::kBadValue);
    expect_length_exact(type, *good, limits);
  }
  Bytes p = raw;
  p[16] = std::byte{4};  // unknown depth format
  EXPECT_EQ(decode_raw_image(p, limits, out, r, v, a, {}), Error::kBadValue);
  p = seg;
  p[16] = std::byte{3};  // unknown has-depth value
  EXPECT_EQ(decode_segmentation(p, limits, sout, f, r, v, a), Error::kBadValue);
  p = seg;
  p[10] = std::byte{1};  // colour camera claiming depth + amplitude
  EXPECT_EQ(validate_payload(PayloadType::kSegmentationImage, p, limits), Error::kBadValue);
  // Output capacity: a too small amplitude span is refused, an empty one skips the copy.
  EXPECT_EQ(decode_raw_image(raw, limits, out, r, v, std::span<float>(a).first(11), {}),
            Error::kCapacity);
  EXPECT_EQ(decode_segmentation(seg, limits, sout, f, r, v, std::span<float>(a).first(3)),
            Error::kCapacity);
  EXPECT_EQ(decode_raw_image(raw, limits, out, r, v, {}), Error::kOk);
}

// ---- type 2 ------------------------------------------------------------------------------------

TEST(PayloadAmplitude, ObjectPixelsLayoutDepth) {
  FrameInfo f;
  const ObjectEntry objects[] = {{2, ObjectKind::kDetected, 0}};
  const PixelSample pixels[] = {{3, 4, 1.0f}, {9, 7, 2.0f}};
  const float amplitude[] = {0.5f, 1.0f};
  const Bytes expected = bytes_of(
      {0x00, 0x00, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x00,  // frame
       0x0A, 0x00, 0x08, 0x00, 0x01, 0x00,                                      // 10 x 8, 1 object
       0x02, 0x00,                                      // range + amplitude, reserved
       0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // entry
       0x03, 0x00, 0x04, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x3F,    // 3 4 1 .5
       0x09, 0x00, 0x07, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0x3F});  // 9 7 2 1
  Bytes buf(128);
  const Bytes p = encoded(encode_object_pixels(f, 10, 8, objects, pixels, amplitude, buf), buf);
  EXPECT_EQ(p, expected);
  EXPECT_EQ(p.size(), object_pixels_size(CameraKind::kDepth, 1, 2, true));
}

TEST(PayloadAmplitude, ObjectPixelsRoundTripAndValidation) {
  std::mt19937 rng(17);
  const Limits limits = generous_limits();
  FrameInfo f;
  f.frame_number = 9;
  std::vector<ObjectEntry> objects = {{3, ObjectKind::kDetected, 0},
                                      {2, ObjectKind::kUnseen, 0},
                                      {4, ObjectKind::kDetected, object_flag::kMerged}};
  std::vector<PixelSample> pixels;
  std::vector<float> amplitude;
  for (int i = 0; i < 9; ++i) {
    pixels.push_back({static_cast<std::uint16_t>(rng() % 160),
                      static_cast<std::uint16_t>(rng() % 120),
                      static_cast<float>(rng() % 5000) * 1e-3f});
    amplitude.push_back(static_cast<float>(rng() % 1000) * 1e-3f);
  }
  Bytes buf(object_pixels_size(CameraKind::kDepth, 3, 9, true));
  const Bytes p = encoded(encode_object_pixels(f, 160, 120, objects, pixels, amplitude, buf), buf);
  EXPECT_EQ(p.size(), buf.size());
  ObjectPixelsInfo info;
  std::vector<ObjectEntry> o2(8);
  std::vector<PixelSample> p2(9);
  std::vector<float> a2(9, -1.0f);
  ASSERT_EQ(decode_object_pixels(p, limits, info, o2, p2, a2), Error::kOk);
  EXPECT_TRUE(info.has_amplitude);
  EXPECT_EQ(info.total_count, 9u);
  EXPECT_TRUE(std::equal(pixels.begin(), pixels.end(), p2.begin()));
  EXPECT_EQ(a2, amplitude);
  expect_length_exact(PayloadType::kObjectPixels, p, limits);

  // Encoder: bad amplitudes, a wrong count, a colour camera with amplitude.
  std::vector<float> bad = amplitude;
  for (const float b : {kNaN, kInf, -1.0f}) {
    bad[4] = b;
    EXPECT_EQ(encode_object_pixels(f, 160, 120, objects, pixels, bad, buf).error,
              Error::kBadArgument);
  }
  EXPECT_EQ(encode_object_pixels(f, 160, 120, objects, pixels,
                                 std::span<const float>(amplitude).first(8), buf)
                .error,
            Error::kBadArgument);
  FrameInfo colour = f;
  colour.camera = CameraKind::kColour;
  EXPECT_EQ(encode_object_pixels(colour, 160, 120, objects, pixels, amplitude, buf).error,
            Error::kBadArgument);
  // Decoder: the first object's second pixel's amplitude sits at 20 + 8 + 12 + 8.
  const std::size_t at = 20 + 8 + 12 + 8;
  for (const float b : {kNaN, kInf, -1.0f}) {
    Bytes q = p;
    store_f32(q.data() + at, b);
    EXPECT_EQ(validate_payload(PayloadType::kObjectPixels, q, limits), Error::kBadValue);
  }
  Bytes q = p;
  q[18] = std::byte{3};  // unknown has-range value
  EXPECT_EQ(validate_payload(PayloadType::kObjectPixels, q, limits), Error::kBadValue);
  q = p;
  q[10] = std::byte{1};  // colour camera claiming range + amplitude
  EXPECT_EQ(validate_payload(PayloadType::kObjectPixels, q, limits), Error::kBadValue);
  EXPECT_EQ(decode_object_pixels(p, limits, info, o2, p2, std::span<float>(a2).first(8)),
            Error::kCapacity);
  EXPECT_EQ(decode_object_pixels(p, limits, info, o2, p2), Error::kOk);  // amplitude not wanted
}

// ---- type 3 (and type 4 keeps its reserved byte) ---------------------------------------------

TEST(PayloadAmplitude, ObjectPointsLayoutDepth) {
  FrameInfo f;
  const ObjectEntry objects[] = {{2, ObjectKind::kDetected, 0}};
  const Point3f points[] = {{1.0f, 2.0f, 0.5f}, {2.0f, 4.0f, 1.0f}};  // near, far
  const float amplitude[] = {0.5f};
  const Bytes expected =
      bytes_of({0x00, 0x00, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x00,  // frame
                0x01, 0x00, 0x01, 0x00,  // 1 object, has amplitude, reserved
                0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,                          // entry
                0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x3F,  // near
                0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0x40, 0x00, 0x00, 0x80, 0x3F,  // far
                0x00, 0x00, 0x00, 0x3F});                                                // .5
  Bytes buf(128);
  const Bytes p = encoded(encode_object_points(f, objects, points, amplitude, buf), buf);
  EXPECT_EQ(p, expected);
  EXPECT_EQ(p.size(), object_points_size(1, 2, true));
}

TEST(PayloadAmplitude, ObjectPointsRoundTripAndValidation) {
  std::mt19937 rng(19);
  const Limits limits = generous_limits();
  FrameInfo f;
  const std::vector<ObjectEntry> objects = {
      {4, ObjectKind::kDetected, 0}, {2, ObjectKind::kUnseen, 0}, {6, ObjectKind::kDetected, 0}};
  std::vector<Point3f> points;
  std::vector<float> amplitude;
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  for (int i = 0; i < 12; ++i)
    points.push_back({u(rng), u(rng), u(rng)});
  for (int i = 0; i < 6; ++i)
    amplitude.push_back(static_cast<float>(rng() % 1000) * 1e-3f);
  Bytes buf(object_points_size(3, 12, true));
  const Bytes p = encoded(encode_object_points(f, objects, points, amplitude, buf), buf);
  EXPECT_EQ(p.size(), buf.size());
  ObjectPointsInfo info;
  std::vector<ObjectEntry> o2(8);
  std::vector<Point3f> p2(12);
  std::vector<float> a2(6, -1.0f);
  ASSERT_EQ(decode_object_points(p, limits, info, o2, p2, a2), Error::kOk);
  EXPECT_TRUE(info.has_amplitude);
  EXPECT_EQ(info.total_count, 12u);
  EXPECT_EQ(p2, points);
  EXPECT_EQ(a2, amplitude);
  expect_length_exact(PayloadType::kObjectPoints, p, limits);

  // Encoder: odd counts (no pixel pairs), wrong amplitude count, bad values, colour, type 4.
  const std::vector<ObjectEntry> odd = {
      {3, ObjectKind::kDetected, 0}, {3, ObjectKind::kUnseen, 0}, {6, ObjectKind::kDetected, 0}};
  EXPECT_EQ(encode_object_points(f, odd, points, amplitude, buf).error, Error::kBadArgument);
  EXPECT_EQ(
      encode_object_points(f, objects, points, std::span<const float>(amplitude).first(5), buf)
          .error,
      Error::kBadArgument);
  std::vector<float> bad = amplitude;
  bad[2] = kNaN;
  EXPECT_EQ(encode_object_points(f, objects, points, bad, buf).error, Error::kBadArgument);
  FrameInfo colour = f;
  colour.camera = CameraKind::kColour;
  EXPECT_EQ(encode_object_points(colour, objects, points, amplitude, buf).error,
            Error::kBadArgument);

  // Decoder. The first pair's amplitude follows its two points: 16 + 8 + 24.
  const std::size_t at = 16 + 8 + 24;
  for (const float b : {kNaN, kInf, -1.0f}) {
    Bytes q = p;
    store_f32(q.data() + at, b);
    EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, q, limits), Error::kBadValue);
  }
  Bytes q = p;
  q[14] = std::byte{2};  // unknown has-amplitude value
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, q, limits), Error::kBadValue);
  q = p;
  q[15] = std::byte{1};  // reserved
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, q, limits), Error::kReservedNonZero);
  q = p;
  q[10] = std::byte{1};  // colour camera with amplitude
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, q, limits), Error::kReservedNonZero);
  // Type 4 has no amplitude: the same byte is reserved there.
  EXPECT_EQ(validate_payload(PayloadType::kHullVertices, p, limits), Error::kReservedNonZero);
  // An odd count with amplitude: the entry of object 0 says 3 points.
  q = p;
  store_u32(q.data() + 16, 3);
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, q, limits), Error::kBadValue);
  EXPECT_EQ(decode_object_points(p, limits, info, o2, p2, std::span<float>(a2).first(5)),
            Error::kCapacity);
  EXPECT_EQ(decode_object_points(p, limits, info, o2, p2), Error::kOk);  // amplitude not wanted
  // Range-only type 3 (no amplitude) decodes as before.
  Bytes plain_buf(object_points_size(3, 12));
  const Bytes plain = encoded(encode_object_points(f, objects, points, plain_buf), plain_buf);
  ASSERT_EQ(decode_object_points(plain, limits, info, o2, p2, a2), Error::kOk);
  EXPECT_FALSE(info.has_amplitude);
}

}  // namespace
}  // namespace vigil::wire::test
