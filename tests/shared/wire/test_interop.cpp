// Interoperability with an independent sender written from PROTOCOL.md alone
// (protocol_reference.py: struct.pack and a textbook CRC, no code shared with shared/wire/):
// its datagrams must be accepted and decode to the values it states (also the revision-2 layouts
// with depth amplitude).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include <unistd.h>

#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

TEST(Interop, AcceptsAnIndependentSendersDatagrams) {
  // python3 is part of the project's set-up (toolchain/setup-debian.sh): its absence is a failure.
  ASSERT_EQ(std::system("python3 -c 'pass' >/dev/null 2>&1"), 0)
      << "python3 is needed for this oracle";
  char tmpl[] = "/tmp/vigil_wire_interop_XXXXXX";
  const int fd = mkstemp(tmpl);
  ASSERT_GE(fd, 0);
  close(fd);
  const std::string cmd = std::string("python3 '") + VIGIL_SOURCE_DIR +
                          "/tests/shared/wire/protocol_reference.py' '" + tmpl + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream f(tmpl, std::ios::binary);
  const std::vector<char> raw((std::istreambuf_iterator<char>(f)),
                              std::istreambuf_iterator<char>());
  std::remove(tmpl);

  EndpointConfig c = camera_endpoint(5);
  c.allowed_types |= type_bit(PayloadType::kObjectPixels) | type_bit(PayloadType::kRawImage) |
                     type_bit(PayloadType::kObjectPoints) |
                     type_bit(PayloadType::kForegroundThresholds) |
                     type_bit(PayloadType::kSegmentationImage);
  auto ep = std::make_unique<FixedEndpoint<4096, 64>>(c);
  std::vector<Reception> got;
  std::vector<Bytes> payloads;
  for (std::size_t at = 0; at + 2 <= raw.size();) {
    const std::size_t n = static_cast<unsigned char>(raw[at]) |
                          static_cast<std::size_t>(static_cast<unsigned char>(raw[at + 1])) << 8;
    ASSERT_LE(at + 2 + n, raw.size());
    const auto* d = reinterpret_cast<const std::byte*>(raw.data() + at + 2);
    const Reception r = ep->receive(std::span<const std::byte>(d, n), 10000);
    ASSERT_EQ(r.fault, Fault::kNone) << to_string(r.fault) << " " << to_string(r.error);
    if (r.message) {
      got.push_back(r);
      payloads.emplace_back(r.payload.begin(), r.payload.end());
    }
    at += 2 + n;
  }
  ASSERT_EQ(got.size(), 7u);
  EXPECT_EQ(ep->stats().fragments_stored, ep->stats().datagrams - 7);
  EXPECT_EQ(got[0].header.sequence, 40u);
  EXPECT_EQ(got[0].header.capture_ns, 1000u);
  EXPECT_EQ(got[0].header.send_ns, 2000u);
  EXPECT_EQ(got[0].header.session, 0x1234u);
  EXPECT_EQ(got[2].lost_before, 1u);  // 42 was never sent

  const Limits limits = generous_limits();
  RawImageInfo ri;
  std::vector<float> range(40);
  std::vector<std::uint8_t> valid(40);
  ASSERT_EQ(decode_raw_image(payloads[0], limits, ri, range, valid, {}), Error::kOk);
  EXPECT_EQ(ri.width, 8);
  EXPECT_EQ(ri.height, 5);
  EXPECT_EQ(ri.frame.frame_number, 1u);
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(valid[i], i % 3 != 0 ? 1 : 0) << i;
    EXPECT_EQ(range[i], i % 3 != 0 ? 0.25f * static_cast<float>(i) : 0.0f) << i;
  }

  ObjectPixelsInfo pi;
  std::vector<ObjectEntry> objects(4);
  std::vector<PixelSample> pixels(8);
  ASSERT_EQ(decode_object_pixels(payloads[1], limits, pi, objects, pixels), Error::kOk);
  ASSERT_EQ(pi.object_count, 2u);
  EXPECT_EQ(objects[0], (ObjectEntry{2, ObjectKind::kDetected, 0}));
  EXPECT_EQ(objects[1], (ObjectEntry{1, ObjectKind::kUnseen, object_flag::kMerged}));
  EXPECT_EQ(pixels[0], (PixelSample{1, 2, 0.5f}));
  EXPECT_EQ(pixels[1], (PixelSample{3, 4, 1.5f}));
  EXPECT_EQ(pixels[2], (PixelSample{7, 7, 0.0f}));

  MinimumDistance d;
  ASSERT_EQ(decode_minimum_distance(payloads[2], d), Error::kOk);
  EXPECT_EQ(d.distance, 0.875f);
  EXPECT_EQ(d.robot_point, (Point3f{1, 2, 3}));
  EXPECT_EQ(d.object_point, (Point3f{-1, 0.5f, 0.25f}));
  EXPECT_EQ(d.flags, distance_flag::kUnseenSpaceClosest);
  EXPECT_EQ(d.object_count, 2);
  EXPECT_EQ(d.detected_distance, 1.5f);
  EXPECT_EQ(d.detected_point, (Point3f{0.5f, -0.5f, 1}));
  EXPECT_EQ(d.frame.flags, frame_flag::kDegraded);
  EXPECT_EQ(d.frame.robot_state_sequence, 9u);

  // Revision 2: depth amplitude (PROTOCOL.md 5.2, 5.3).
  std::vector<float> amplitude(40, -1.0f);
  ASSERT_EQ(decode_raw_image(payloads[3], limits, ri, range, valid, amplitude, {}), Error::kOk);
  EXPECT_TRUE(ri.has_amplitude);
  EXPECT_EQ(ri.frame.frame_number, 4u);
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(range[i], i % 3 != 0 ? 0.25f * static_cast<float>(i) : 0.0f) << i;
    EXPECT_EQ(amplitude[i], i % 3 != 0 ? 0.125f * static_cast<float>(i % 8) : 0.0f) << i;
  }
  ObjectPointsInfo oi;
  std::vector<Point3f> points(2);
  std::vector<float> pair_amplitude(1);
  ASSERT_EQ(decode_object_points(payloads[4], limits, oi, objects, points, pair_amplitude),
            Error::kOk);
  EXPECT_TRUE(oi.has_amplitude);
  ASSERT_EQ(oi.object_count, 1u);
  EXPECT_EQ(objects[0], (ObjectEntry{2, ObjectKind::kDetected, 0}));
  EXPECT_EQ(points[0], (Point3f{1, 2, 3}));
  EXPECT_EQ(points[1], (Point3f{2, 4, 6}));
  EXPECT_EQ(pair_amplitude[0], 0.75f);

  // Revision 3: foreground thresholds and the frame's generation (PROTOCOL.md 5.1, 5.9).
  ThresholdsInfo ti;
  std::vector<float> threshold(12, -1.0f);
  ASSERT_EQ(decode_thresholds(payloads[5], limits, ti, threshold), Error::kOk);
  EXPECT_EQ(ti, (ThresholdsInfo{3, 4, 3}));
  for (std::size_t i = 0; i < 12; ++i)
    EXPECT_EQ(threshold[i], i == 5 ? kInf : 0.5f * static_cast<float>(i)) << i;
  SegmentationInfo si;
  std::vector<float> seg_range(12), seg_amplitude(12);
  std::vector<std::uint8_t> seg_valid(12), foreground(12);
  ASSERT_EQ(
      decode_segmentation(payloads[6], limits, si, foreground, seg_range, seg_valid, seg_amplitude),
      Error::kOk);
  EXPECT_EQ(si.frame.thresholds, 3);
  EXPECT_EQ(si.frame.frame_number, 6u);
  EXPECT_TRUE(si.has_amplitude);
  EXPECT_EQ(seg_range[11], 12.0f);
  EXPECT_EQ(foreground[2], 1);
  EXPECT_EQ(foreground[3], 0);
}

}  // namespace
}  // namespace vigil::wire::test
