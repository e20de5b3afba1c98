// Payload layouts: byte layouts against hand-written tables (PROTOCOL.md section 5), round trips
// of every type, and the decoders' validation: lengths, values, reserved bits and capacities.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "shared/wire/payload.hpp"
#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

// ---- type 5, minimum distance ------------------------------------------------------------

MinimumDistance example_distance() {
  MinimumDistance d;
  d.frame.frame_number = 0x01020304;
  d.frame.robot_state_sequence = 5;
  d.frame.flags = frame_flag::kDegraded;
  d.distance = 1.5f;
  d.robot_point = {1.0f, 2.0f, 3.0f};
  d.object_point = {-1.0f, 0.5f, 0.0f};
  d.flags = distance_flag::kUnseenSpaceClosest;
  d.object_count = 2;
  d.detected_distance = 2.0f;
  d.detected_point = {0.0f, -2.0f, 1.0f};
  return d;
}

TEST(Payload, MinimumDistanceLayout) {
  const Bytes expected = bytes_of(
      {0x04, 0x03, 0x02, 0x01, 0x05, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00,    // frame info
       0x00, 0x00, 0xC0, 0x3F,                                                    // 1.5
       0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x40, 0x40,    // 1 2 3
       0x00, 0x00, 0x80, 0xBF, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00, 0x00,    // -1 .5 0
       0x01, 0x00, 0x02, 0x00,                                                    // flags, count
       0x00, 0x00, 0x00, 0x40,                                                    // detected 2
       0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xC0, 0x00, 0x00, 0x80, 0x3F});  // 0 -2 1
  Bytes buf(64);
  const Bytes p = encoded(encode_minimum_distance(example_distance(), buf), buf);
  EXPECT_EQ(p, expected);
  EXPECT_EQ(p.size(), kMinimumDistanceSize);
  MinimumDistance d;
  ASSERT_EQ(decode_minimum_distance(p, d), Error::kOk);
  EXPECT_EQ(d, example_distance());
  expect_length_exact(PayloadType::kMinimumDistance, p, Limits{});
}

TEST(Payload, MinimumDistanceValues) {
  Bytes buf(64);
  MinimumDistance d = example_distance();
  for (float bad : {kNaN, -0.5f, kInf}) {
    d.distance = bad;
    EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument) << bad;
  }
  d.distance = kInf;
  d.flags = distance_flag::kNoObject;  // +inf exactly when nothing is occupied
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);  // a detected object?
  d.flags = distance_flag::kNoObject | distance_flag::kNoDetectedObject;
  d.detected_distance = kInf;
  EXPECT_TRUE(encode_minimum_distance(d, buf).ok());
  d.distance = 2.0f;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  // The detected minimum: finite and not below the overall one, or +inf exactly when flagged.
  d = example_distance();
  for (float bad : {kNaN, -0.5f, kInf, 1.0f}) {
    d.detected_distance = bad;
    EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument) << bad;
  }
  d.detected_distance = kInf;
  d.flags = distance_flag::kUnseenSpaceClosest | distance_flag::kNoDetectedObject;
  EXPECT_TRUE(encode_minimum_distance(d, buf).ok());  // only unseen space in view
  d.detected_distance = 2.0f;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  d = example_distance();
  d.detected_point.z = kInf;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  // A detected object closest (bit 0 clear): the detected fields repeat distance and point.
  d = example_distance();
  d.flags = 0;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  d.detected_distance = d.distance;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  d.detected_point = d.object_point;
  EXPECT_TRUE(encode_minimum_distance(d, buf).ok());
  d.flags = distance_flag::kNoDetectedObject;  // contradicts bit 0 clear
  d.detected_distance = kInf;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  d = example_distance();
  d.object_point.y = kNaN;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  d = example_distance();
  d.flags = 0x4;
  EXPECT_EQ(encode_minimum_distance(d, buf).error, Error::kBadArgument);
  EXPECT_EQ(encode_minimum_distance(example_distance(), std::span<std::byte>(buf).first(43)).error,
            Error::kNoSpace);

  // The decoder checks the same rules on bytes it did not produce.
  const Bytes good = encoded(encode_minimum_distance(example_distance(), buf), buf);
  MinimumDistance out;
  Bytes p = good;
  store_f32(p.data() + 12, kNaN);
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kBadValue);
  p = good;
  store_f32(p.data() + 12, -1.0f);
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kBadValue);
  p = good;
  store_u16(p.data() + 40, 0x8000);
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kReservedNonZero);
  p = good;
  store_f32(p.data() + 44, 1.0f);  // detected below the overall minimum
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kBadValue);
  p = good;
  store_f32(p.data() + 52, kNaN);  // detected point
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kBadValue);
  p = good;
  store_u16(p.data() + 8, 0x0100);  // undefined frame flag
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kReservedNonZero);
  p = good;
  p[11] = std::byte{7};  // a depth camera's thresholds generation (revision 3)
  ASSERT_EQ(p[10], std::byte{0});
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kOk);
  EXPECT_EQ(out.frame.thresholds, 7);
  p[10] = std::byte{1};  // a colour camera has no thresholds
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kBadValue);
  p = good;
  p[10] = std::byte{2};  // camera kind
  EXPECT_EQ(decode_minimum_distance(p, out), Error::kBadValue);
}

// ---- type 0 / 1, images ------------------------------------------------------------------

TEST(Payload, RawDepthLayout) {
  RawImageInfo info;
  info.frame.frame_number = 1;
  info.frame.robot_state_sequence = 2;
  info.width = 3;
  info.height = 1;
  const float range[] = {1.0f, 7.0f, 2.0f};  // 7 is dropped: the pixel is invalid
  const std::uint8_t valid[] = {1, 0, 1};
  const Bytes expected = bytes_of(
      {0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // frame info
       0x03, 0x00, 0x01, 0x00,                                                  // 3 x 1
       0x01, 0x00, 0x00, 0x00,  // format depth, pattern, reserved
       0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40,  // ranges 1, 0, 2
       0x05});                                                                  // valid bits 101
  Bytes buf(64);
  const Bytes p = encoded(encode_raw_depth(info, range, valid, buf), buf);
  EXPECT_EQ(p, expected);
  EXPECT_EQ(p.size(), raw_image_size(CameraKind::kDepth, 3, 1));
}

TEST(Payload, RawImagesRoundTrip) {
  std::mt19937 rng(3);
  const Limits limits = generous_limits();
  for (int t = 0; t < 20; ++t) {
    const auto w = static_cast<std::uint16_t>(1 + rng() % 90);
    const auto h = static_cast<std::uint16_t>(1 + rng() % 70);
    const std::size_t n = std::size_t{w} * h;
    RawImageInfo info;
    info.frame.frame_number = static_cast<std::uint32_t>(rng());
    info.frame.flags = static_cast<std::uint16_t>(rng() % 16);
    info.width = w;
    info.height = h;
    std::vector<float> range(n);
    std::vector<std::uint8_t> valid(n), bayer(n);
    for (std::size_t i = 0; i < n; ++i) {
      valid[i] = static_cast<std::uint8_t>(rng() % 3 != 0);
      range[i] = valid[i] ? static_cast<float>(rng() % 100000) * 1e-4f : 0.0f;
      bayer[i] = static_cast<std::uint8_t>(rng());
    }
    Bytes buf(raw_image_size(CameraKind::kDepth, w, h));
    const Bytes p = encoded(encode_raw_depth(info, range, valid, buf), buf);
    RawImageInfo got;
    std::vector<float> r2(n, -1.0f);
    std::vector<std::uint8_t> v2(n, 9);
    ASSERT_EQ(decode_raw_image(p, limits, got, r2, v2, {}), Error::kOk);
    EXPECT_EQ(got, info);
    EXPECT_EQ(r2, range);
    EXPECT_EQ(v2, valid);

    info.frame.camera = CameraKind::kColour;
    info.pattern = static_cast<BayerPattern>(rng() % 4);
    Bytes cbuf(raw_image_size(CameraKind::kColour, w, h));
    const Bytes c = encoded(encode_raw_colour(info, bayer, cbuf), cbuf);
    std::vector<std::uint8_t> b2(n);
    ASSERT_EQ(decode_raw_image(c, limits, got, {}, {}, b2), Error::kOk);
    EXPECT_EQ(got, info);
    EXPECT_EQ(b2, bayer);
    if (t < 3) {
      expect_length_exact(PayloadType::kRawImage, p, limits);
      expect_length_exact(PayloadType::kRawImage, c, limits);
    }
  }
}

TEST(Payload, RawImageValidation) {
  const Limits limits = generous_limits();
  RawImageInfo info;
  info.width = 4;
  info.height = 3;  // 12 pixels: the bit plane has 4 padding bits
  std::vector<float> range(12, 1.0f);
  std::vector<std::uint8_t> valid(12, 1);
  Bytes buf(256);
  EXPECT_TRUE(encode_raw_depth(info, range, valid, buf).ok());
  range[5] = kNaN;
  EXPECT_EQ(encode_raw_depth(info, range, valid, buf).error, Error::kBadArgument);
  valid[5] = 0;  // an invalid pixel's range does not matter to the encoder: it sends 0
  EXPECT_TRUE(encode_raw_depth(info, range, valid, buf).ok());
  EXPECT_EQ(encode_raw_depth(info, std::span<const float>(range).first(11), valid, buf).error,
            Error::kBadArgument);
  info.frame.camera = CameraKind::kColour;
  EXPECT_EQ(encode_raw_depth(info, range, valid, buf).error, Error::kBadArgument);
  info.frame.camera = CameraKind::kDepth;

  const Bytes good = encoded(encode_raw_depth(info, range, valid, buf), buf);
  RawImageInfo out;
  std::vector<float> r(12);
  std::vector<std::uint8_t> v(12);
  ASSERT_EQ(decode_raw_image(good, limits, out, r, v, {}), Error::kOk);
  EXPECT_EQ(r[5], 0.0f);
  EXPECT_EQ(v[5], 0);

  Bytes p = good;
  store_f32(p.data() + 20 + 4 * 5, 3.0f);  // invalid pixel with a range
  EXPECT_EQ(decode_raw_image(p, limits, out, r, v, {}), Error::kBadValue);
  p = good;
  store_f32(p.data() + 20 + 4 * 2, -1.0f);  // valid pixel, negative range
  EXPECT_EQ(decode_raw_image(p, limits, out, r, v, {}), Error::kBadValue);
  p = good;
  p[20 + 48 + 1] |= std::byte{0x10};  // padding bit 12 of the valid plane
  EXPECT_EQ(decode_raw_image(p, limits, out, r, v, {}), Error::kReservedNonZero);
  p = good;
  p[16] = std::byte{2};  // Bayer format for a depth camera
  EXPECT_EQ(decode_raw_image(p, limits, out, r, v, {}), Error::kBadValue);
  // Frame flags (PROTOCOL.md 5.1, byte 8): bit 3 (revision 5: not time-synchronised) is defined,
  // bit 4 is not.
  p = good;
  p[8] = std::byte{0x08};
  ASSERT_EQ(decode_raw_image(p, limits, out, r, v, {}), Error::kOk);
  EXPECT_EQ(out.frame.flags, frame_flag::kNotSynchronised);
  p[8] = std::byte{0x10};
  EXPECT_EQ(decode_raw_image(p, limits, out, r, v, {}), Error::kReservedNonZero);
  p = good;
  store_u16(p.data() + 12, 0);  // zero width
  EXPECT_EQ(decode_raw_image(p, limits, out, r, v, {}), Error::kBadValue);

  // Capacities: image larger than the receiver's maximum, output spans too small.
  Limits small = limits;
  small.max_width = 3;
  EXPECT_EQ(decode_raw_image(good, small, out, r, v, {}), Error::kCapacity);
  small = limits;
  small.max_height = 2;
  EXPECT_EQ(validate_payload(PayloadType::kRawImage, good, small), Error::kCapacity);
  EXPECT_EQ(decode_raw_image(good, limits, out, std::span<float>(r).first(11), v, {}),
            Error::kCapacity);
  EXPECT_EQ(decode_raw_image(good, limits, out, r, {}, {}), Error::kCapacity);
}

TEST(Payload, SegmentationRoundTripBothCameras) {
  std::mt19937 rng(5);
  const Limits limits = generous_limits();
  for (CameraKind kind : {CameraKind::kDepth, CameraKind::kColour}) {
    SegmentationInfo info;
    info.frame.camera = kind;
    info.frame.frame_number = 77;
    info.width = 37;
    info.height = 11;
    const std::size_t n = 37 * 11;
    std::vector<std::uint8_t> fg(n), valid(n);
    std::vector<float> range(n);
    for (std::size_t i = 0; i < n; ++i) {
      fg[i] = static_cast<std::uint8_t>(rng() % 4 == 0);
      valid[i] = static_cast<std::uint8_t>(rng() % 5 != 0);
      range[i] = valid[i] ? 0.25f * static_cast<float>(rng() % 40) : 0.0f;
    }
    const bool depth = kind == CameraKind::kDepth;
    Bytes buf(segmentation_size(kind, 37, 11));
    const std::span<const float> rin =
        depth ? std::span<const float>(range) : std::span<const float>{};
    const std::span<const std::uint8_t> vin =
        depth ? std::span<const std::uint8_t>(valid) : std::span<const std::uint8_t>{};
    const Bytes p = encoded(encode_segmentation(info, fg, rin, vin, buf), buf);
    EXPECT_EQ(p.size(), buf.size());
    SegmentationInfo got;
    std::vector<std::uint8_t> fg2(n), v2(n);
    std::vector<float> r2(n);
    ASSERT_EQ(decode_segmentation(p, limits, got, fg2, r2, v2), Error::kOk);
    EXPECT_EQ(got, info);
    EXPECT_EQ(fg2, fg);
    if (depth) {
      EXPECT_EQ(r2, range);
      EXPECT_EQ(v2, valid);
    }
    expect_length_exact(PayloadType::kSegmentationImage, p, limits);
    // A colour camera sends no depth; a depth camera must.
    EXPECT_EQ(
        encode_segmentation(
            info, fg, depth ? std::span<const float>{} : std::span<const float>(range),
            depth ? std::span<const std::uint8_t>{} : std::span<const std::uint8_t>(valid), buf)
            .error,
        Error::kBadArgument);
    Bytes q = p;
    q[16] = static_cast<std::byte>(depth ? 0 : 1);  // has_depth disagrees with camera kind
    EXPECT_EQ(validate_payload(PayloadType::kSegmentationImage, q, limits), Error::kBadValue);
  }
}

// ---- type 2 / 3 / 4, object lists ----------------------------------------------------------

TEST(Payload, ObjectPixelsLayoutColour) {
  FrameInfo f;
  f.camera = CameraKind::kColour;
  const ObjectEntry objects[] = {{2, ObjectKind::kDetected, 0}};
  const PixelSample pixels[] = {{3, 4, 0.0f}, {9, 7, 0.0f}};
  const Bytes expected = bytes_of({0x00, 0x00, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF,
                                   0x00, 0x00, 0x01, 0x00,              // frame info (colour)
                                   0x0A, 0x00, 0x08, 0x00, 0x01, 0x00,  // 10 x 8, 1 object
                                   0x00, 0x00,                          // no range, reserved
                                   0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // entry
                                   0x03, 0x00, 0x04, 0x00, 0x09, 0x00, 0x07, 0x00});
  Bytes buf(64);
  const Bytes p = encoded(encode_object_pixels(f, 10, 8, objects, pixels, buf), buf);
  EXPECT_EQ(p, expected);
  EXPECT_EQ(p.size(), object_pixels_size(CameraKind::kColour, 1, 2));
}

struct RandomList {
  std::vector<ObjectEntry> objects;
  std::vector<PixelSample> pixels;
  std::vector<Point3f> points;
};

RandomList random_list(std::mt19937& rng, std::size_t max_objects, std::uint16_t w, std::uint16_t h,
                       bool depth) {
  RandomList l;
  const std::size_t n = rng() % (max_objects + 1);
  for (std::size_t i = 0; i < n; ++i) {
    ObjectEntry o;
    o.count = static_cast<std::uint32_t>(1 + rng() % 40);
    o.kind = static_cast<ObjectKind>(rng() % 3);
    o.flags = static_cast<std::uint8_t>(rng() % 2);
    l.objects.push_back(o);
    for (std::uint32_t j = 0; j < o.count; ++j) {
      PixelSample p;
      p.x = static_cast<std::uint16_t>(rng() % w);
      p.y = static_cast<std::uint16_t>(rng() % h);
      p.range = depth ? static_cast<float>(rng() % 5000) * 1e-3f : 0.0f;
      l.pixels.push_back(p);
      std::uniform_real_distribution<float> u(-5.0f, 5.0f);
      l.points.push_back({u(rng), u(rng), u(rng)});
    }
  }
  return l;
}

TEST(Payload, ObjectListsRoundTrip) {
  std::mt19937 rng(9);
  const Limits limits = generous_limits();
  for (int t = 0; t < 50; ++t) {
    const bool depth = t % 2 == 0;
    FrameInfo f;
    f.camera = depth ? CameraKind::kDepth : CameraKind::kColour;
    f.frame_number = static_cast<std::uint32_t>(t);
    f.robot_state_sequence = static_cast<std::uint32_t>(rng());
    const RandomList l = random_list(rng, 8, 160, 120, depth);

    Bytes buf(object_pixels_size(f.camera, l.objects.size(), l.pixels.size()));
    const Bytes p = encoded(encode_object_pixels(f, 160, 120, l.objects, l.pixels, buf), buf);
    EXPECT_EQ(p.size(), buf.size());
    ObjectPixelsInfo info;
    std::vector<ObjectEntry> objects(64);
    std::vector<PixelSample> pixels(l.pixels.size() + 3);
    ASSERT_EQ(decode_object_pixels(p, limits, info, objects, pixels), Error::kOk);
    EXPECT_EQ(info.frame, f);
    EXPECT_EQ(info.width, 160);
    EXPECT_EQ(info.height, 120);
    ASSERT_EQ(info.object_count, l.objects.size());
    ASSERT_EQ(info.total_count, l.pixels.size());
    EXPECT_TRUE(std::equal(l.objects.begin(), l.objects.end(), objects.begin()));
    EXPECT_TRUE(std::equal(l.pixels.begin(), l.pixels.end(), pixels.begin()));

    for (PayloadType type : {PayloadType::kObjectPoints, PayloadType::kHullVertices}) {
      Bytes pbuf(object_points_size(l.objects.size(), l.points.size()));
      const Result<std::size_t> r = type == PayloadType::kObjectPoints
                                        ? encode_object_points(f, l.objects, l.points, pbuf)
                                        : encode_hull_vertices(f, l.objects, l.points, pbuf);
      const Bytes q = encoded(r, pbuf);
      ObjectPointsInfo pinfo;
      std::vector<Point3f> points(l.points.size());
      const Error e = type == PayloadType::kObjectPoints
                          ? decode_object_points(q, limits, pinfo, objects, points)
                          : decode_hull_vertices(q, limits, pinfo, objects, points);
      ASSERT_EQ(e, Error::kOk);
      EXPECT_EQ(pinfo.frame, f);
      ASSERT_EQ(pinfo.object_count, l.objects.size());
      EXPECT_TRUE(std::equal(l.objects.begin(), l.objects.end(), objects.begin()));
      EXPECT_EQ(points, l.points);
      if (t < 4) expect_length_exact(type, q, limits);
    }
    if (t < 4) expect_length_exact(PayloadType::kObjectPixels, p, limits);
  }
}

TEST(Payload, ObjectListCapacitiesAreEnforced) {
  FrameInfo f;
  const std::vector<ObjectEntry> objects = {{3, ObjectKind::kDetected, 0},
                                            {5, ObjectKind::kUnseen, 0},
                                            {2, ObjectKind::kRobot, object_flag::kMerged}};
  std::vector<Point3f> points(10, Point3f{1, 2, 3});
  Bytes buf(object_points_size(3, 10));
  const Bytes p = encoded(encode_object_points(f, objects, points, buf), buf);
  Limits l = generous_limits();
  ObjectPointsInfo info;
  std::vector<ObjectEntry> out(3);
  std::vector<Point3f> pts(10);
  ASSERT_EQ(decode_object_points(p, l, info, out, pts), Error::kOk);

  Limits tight = l;
  tight.max_objects = 2;
  EXPECT_EQ(decode_object_points(p, tight, info, out, pts), Error::kCapacity);
  tight = l;
  tight.max_points_per_object = 4;
  EXPECT_EQ(decode_object_points(p, tight, info, out, pts), Error::kCapacity);
  tight = l;
  tight.max_total_points = 9;
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, p, tight), Error::kCapacity);
  tight.max_total_points = 10;
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, p, tight), Error::kOk);
  EXPECT_EQ(decode_object_points(p, l, info, std::span<ObjectEntry>(out).first(2), pts),
            Error::kCapacity);
  EXPECT_EQ(decode_object_points(p, l, info, out, std::span<Point3f>(pts).first(9)),
            Error::kCapacity);

  // A huge claimed count is refused by the capacity check (or the bytes left), cheaply.
  Bytes q = p;
  store_u32(q.data() + kObjectPointsPrefixSize, 0xFFFFFFFFu);
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, q, l), Error::kCapacity);
  l.max_points_per_object = 0xFFFFFFFFu;
  l.max_total_points = 0xFFFFFFFFu;
  EXPECT_EQ(validate_payload(PayloadType::kObjectPoints, q, l), Error::kTruncated);
}

TEST(Payload, ObjectListValidation) {
  const Limits limits = generous_limits();
  FrameInfo f;  // depth
  const std::vector<ObjectEntry> objects = {{2, ObjectKind::kDetected, 0}};
  std::vector<PixelSample> px = {{1, 2, 1.0f}, {159, 119, 2.0f}};
  Bytes buf(128);
  EXPECT_TRUE(encode_object_pixels(f, 160, 120, objects, px, buf).ok());
  px[1].x = 160;
  EXPECT_EQ(encode_object_pixels(f, 160, 120, objects, px, buf).error, Error::kBadArgument);
  px[1].x = 0;
  px[1].range = kNaN;
  EXPECT_EQ(encode_object_pixels(f, 160, 120, objects, px, buf).error, Error::kBadArgument);
  px[1].range = 1.0f;
  EXPECT_EQ(
      encode_object_pixels(f, 160, 120, objects, std::span<const PixelSample>(px).first(1), buf)
          .error,
      Error::kBadArgument);  // counts do not add up
  const std::vector<ObjectEntry> empty_object = {{0, ObjectKind::kDetected, 0}};
  EXPECT_EQ(encode_object_pixels(f, 160, 120, empty_object, {}, buf).error, Error::kBadArgument);

  const Bytes good = encoded(encode_object_pixels(f, 160, 120, objects, px, buf), buf);
  auto check = [&](std::size_t offset, auto value, Error expected) {
    Bytes p = good;
    if constexpr (sizeof(value) == 1) p[offset] = static_cast<std::byte>(value);
    if constexpr (sizeof(value) == 2)
      store_u16(p.data() + offset, static_cast<std::uint16_t>(value));
    if constexpr (sizeof(value) == 4) store_f32(p.data() + offset, static_cast<float>(value));
    EXPECT_EQ(validate_payload(PayloadType::kObjectPixels, p, limits), expected)
        << "offset " << offset;
  };
  const std::size_t first = kObjectPixelsPrefixSize + kObjectEntrySize;
  check(first, std::uint16_t{160}, Error::kBadValue);                     // x outside the image
  check(first + 2, std::uint16_t{120}, Error::kBadValue);                 // y outside the image
  check(first + 4, -1.0f, Error::kBadValue);                              // negative range
  check(first + 4, kInf, Error::kBadValue);                               // infinite range
  check(kObjectPixelsPrefixSize + 4, std::uint8_t{3}, Error::kBadValue);  // kind
  check(kObjectPixelsPrefixSize + 5, std::uint8_t{2}, Error::kReservedNonZero);  // flags
  check(kObjectPixelsPrefixSize + 6, std::uint16_t{1}, Error::kReservedNonZero);
  check(18, std::uint8_t{0}, Error::kBadValue);  // has_range 0 for a depth camera
  check(19, std::uint8_t{1}, Error::kReservedNonZero);
  check(16, std::uint16_t{2}, Error::kTruncated);  // claims a second object
  check(16, std::uint16_t{0}, Error::kTrailingBytes);
  Limits small = limits;
  small.max_width = 100;
  EXPECT_EQ(validate_payload(PayloadType::kObjectPixels, good, small), Error::kCapacity);

  std::vector<Point3f> pts = {{1, 2, 3}, {kNaN, 0, 0}};
  EXPECT_EQ(encode_hull_vertices(f, objects, pts, buf).error, Error::kBadArgument);
  pts[1] = {4, 5, 6};
  Bytes h = encoded(encode_hull_vertices(f, objects, pts, buf), buf);
  store_f32(h.data() + kObjectPointsPrefixSize + kObjectEntrySize + 12 + 8, kInf);
  EXPECT_EQ(validate_payload(PayloadType::kHullVertices, h, limits), Error::kBadValue);
}

// ---- status and gateway -> camera ----------------------------------------------------------

TEST(Payload, CameraStatusRoundTripAndValidation) {
  CameraStatus s;
  s.level = 5;
  s.camera = CameraKind::kColour;
  s.flags = status_flag::kDegraded | status_flag::kNotSynchronised;
  s.config_id = 42;
  s.frames_captured = 1000;
  s.frames_dropped = 3;
  s.overflow_count = 2;
  s.robot_state_sequence = 999;
  s.wire_faults = 7;
  s.cycle_time_us = 250;
  s.workcell_digest = 0xF0A0AE12u;
  s.calibration_digest = 0x1234ABCDu;
  Bytes buf(64);
  const Bytes p = encoded(encode_camera_status(s, buf), buf);
  EXPECT_EQ(p.size(), kCameraStatusSize);
  EXPECT_EQ(load_u32(p.data() + 4), 42u);           // config id at offset 4
  EXPECT_EQ(load_u32(p.data() + 28), 250u);         // cycle time
  EXPECT_EQ(load_u32(p.data() + 32), 0xF0A0AE12u);  // workcell digest
  EXPECT_EQ(load_u32(p.data() + 36), 0x1234ABCDu);  // calibration digest last
  CameraStatus got;
  ASSERT_EQ(decode_camera_status(p, got), Error::kOk);
  EXPECT_EQ(got, s);
  // Without the calibration digest: the revision-4 layout, read back as calibration 0.
  CameraStatus no_calibration = s;
  no_calibration.calibration_digest = 0;
  const Bytes p4 = encoded(encode_camera_status(no_calibration, buf), buf);
  EXPECT_EQ(p4.size(), kCameraStatusSizeNoCalibration);
  EXPECT_TRUE(std::equal(p4.begin(), p4.end(), p.begin()));
  ASSERT_EQ(decode_camera_status(p4, got), Error::kOk);
  EXPECT_EQ(got, no_calibration);
  // Without either digest: the revision-3 layout, read back as digests 0.
  CameraStatus none = no_calibration;
  none.workcell_digest = 0;
  const Bytes p3 = encoded(encode_camera_status(none, buf), buf);
  EXPECT_EQ(p3.size(), kCameraStatusSizeNoDigest);
  EXPECT_TRUE(std::equal(p3.begin(), p3.end(), p.begin()));
  ASSERT_EQ(decode_camera_status(p3, got), Error::kOk);
  EXPECT_EQ(got, none);
  // A calibration digest needs a workcell digest before it (the layouts are prefixes).
  none.calibration_digest = 5;
  EXPECT_EQ(encode_camera_status(none, buf).error, Error::kBadArgument);
  // A digest field of 0 is not canonical (that is the shorter layout); other lengths: truncated.
  Bytes q = p;
  store_u32(q.data() + 32, 0);
  EXPECT_EQ(decode_camera_status(q, got), Error::kBadValue);
  q = p;
  store_u32(q.data() + 36, 0);
  EXPECT_EQ(decode_camera_status(q, got), Error::kBadValue);
  for (std::size_t n = 0; n < kCameraStatusSize; ++n) {
    if (n == kCameraStatusSizeNoDigest || n == kCameraStatusSizeNoCalibration) continue;
    EXPECT_EQ(decode_camera_status(std::span(p).first(n), got), Error::kTruncated) << n;
  }
  q = p;
  q.push_back(std::byte{0});
  EXPECT_EQ(decode_camera_status(q, got), Error::kTrailingBytes);
  q = p;
  q[0] = std::byte{6};
  EXPECT_EQ(decode_camera_status(q, got), Error::kBadValue);
  q = p;
  store_u16(q.data() + 2, 0x20);
  EXPECT_EQ(decode_camera_status(q, got), Error::kReservedNonZero);
  s.level = 6;
  EXPECT_EQ(encode_camera_status(s, buf).error, Error::kBadArgument);
}

TEST(Payload, RobotStateLayoutRoundTripAndCapacity) {
  RobotStateInfo info;
  info.measured_ns = 0x0102030405060708ull;
  info.sequence = 9;
  const double joints[] = {1.0, -2.0};
  const Bytes expected = bytes_of({0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,    // measured
                                   0x09, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00,    // seq, n
                                   0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F,    // 1.0
                                   0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xC0});  // -2.0
  Bytes buf(64);
  const Bytes p = encoded(encode_robot_state(info, joints, buf), buf);
  EXPECT_EQ(p, expected);
  Limits l;
  l.max_joints = 6;
  RobotStateInfo got;
  double out[6] = {};
  ASSERT_EQ(decode_robot_state(p, l, got, out), Error::kOk);
  EXPECT_EQ(got.measured_ns, info.measured_ns);
  EXPECT_EQ(got.sequence, 9u);
  EXPECT_EQ(got.joint_count, 2u);
  EXPECT_EQ(out[0], 1.0);
  EXPECT_EQ(out[1], -2.0);
  expect_length_exact(PayloadType::kRobotState, p, l);
  l.max_joints = 1;
  EXPECT_EQ(decode_robot_state(p, l, got, out), Error::kCapacity);
  l.max_joints = 6;
  EXPECT_EQ(decode_robot_state(p, l, got, std::span<double>(out).first(1)), Error::kCapacity);
  Bytes q = p;
  store_f64(q.data() + 24, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(decode_robot_state(q, l, got, out), Error::kBadValue);
  q = p;
  q[12] = std::byte{0};
  EXPECT_EQ(validate_payload(PayloadType::kRobotState, q, l), Error::kBadValue);
  EXPECT_EQ(encode_robot_state(info, {}, buf).error, Error::kBadArgument);
}

TEST(Payload, ConfigurationAndTimeReference) {
  Configuration c;
  c.config_id = 12;
  c.level = 3;
  c.depth_noise_factor = 2.5f;
  c.depth_min_margin_m = 0.04f;
  c.colour_threshold = 25.0f;
  c.min_object_pixels = 16;
  c.safety_margin_m = 0.1f;
  Bytes buf(64);
  const Bytes p = encoded(encode_configuration(c, buf), buf);
  EXPECT_EQ(p.size(), kConfigurationSize);
  EXPECT_EQ(std::to_integer<int>(p[4]), 3);  // level at offset 4
  Configuration got;
  ASSERT_EQ(decode_configuration(p, got), Error::kOk);
  EXPECT_EQ(got, c);
  expect_length_exact(PayloadType::kConfiguration, p, Limits{});
  Bytes q = p;
  q[4] = std::byte{6};
  EXPECT_EQ(decode_configuration(q, got), Error::kBadValue);
  q = p;
  store_f32(q.data() + 8, 0.0f);  // noise factor must be > 0
  EXPECT_EQ(decode_configuration(q, got), Error::kBadValue);
  q = p;
  store_f32(q.data() + 24, kNaN);
  EXPECT_EQ(decode_configuration(q, got), Error::kBadValue);
  q = p;
  q[6] = std::byte{1};
  EXPECT_EQ(decode_configuration(q, got), Error::kReservedNonZero);
  c.config_id = 0;
  EXPECT_EQ(encode_configuration(c, buf).error, Error::kBadArgument);

  TimeReference t{0x1122334455667788ull, 3, 500};
  const Bytes tr = encoded(encode_time_reference(t, buf), buf);
  EXPECT_EQ(tr.size(), kTimeReferenceSize);
  EXPECT_EQ(load_u64(tr.data()), 0x1122334455667788ull);
  TimeReference tg;
  ASSERT_EQ(decode_time_reference(tr, tg), Error::kOk);
  EXPECT_EQ(tg, t);
  expect_length_exact(PayloadType::kTimeReference, tr, Limits{});
}

TEST(Payload, GarbageNeverValidatesByAccidentAndNeverCrashes) {
  std::mt19937 rng(1);
  const Limits limits = generous_limits();
  const PayloadType types[] = {PayloadType::kRawImage,      PayloadType::kSegmentationImage,
                               PayloadType::kObjectPixels,  PayloadType::kObjectPoints,
                               PayloadType::kHullVertices,  PayloadType::kMinimumDistance,
                               PayloadType::kCameraStatus,  PayloadType::kRobotState,
                               PayloadType::kConfiguration, PayloadType::kTimeReference};
  int accepted = 0;
  for (int t = 0; t < 20000; ++t) {
    Bytes p(rng() % 80);
    for (auto& b : p)
      b = static_cast<std::byte>(rng());
    for (PayloadType type : types) {
      if (validate_payload(type, p, limits) == Error::kOk) ++accepted;
    }
  }
  // Only the time reference has no redundancy (any 16 bytes are one: ~20000 / 80 = 250
  // expected); the others have reserved fields, exact lengths and value ranges.
  EXPECT_LT(accepted, 400);
  EXPECT_EQ(validate_payload(static_cast<PayloadType>(7), {}, limits), Error::kUnknownType);
}

}  // namespace
}  // namespace vigil::wire::test
