// Zero heap allocations in encode, decode, fragmentation, reassembly and the receiver's checks:
// all memory is the caller's, sized once at start-up.
#define VIGIL_DEFINE_ALLOC_COUNTER
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "shared/wire/receiver.hpp"
#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

using vigil::test::AllocationScope;

TEST(Alloc, CounterCountsAllocations) {
  AllocationScope scope;
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(scope.count(), 1);
}

TEST(Alloc, CodecAllocatesNothing) {
  // Start-up: every buffer sized once.
  const Limits limits = generous_limits();
  constexpr std::size_t kW = 160, kH = 120, kN = kW * kH;
  std::vector<float> range(kN, 1.5f), range_out(kN);
  std::vector<std::uint8_t> valid(kN, 1), mask_out(kN), valid_out(kN), bayer(kN, 7);
  std::vector<ObjectEntry> objects = {{100, ObjectKind::kDetected, 0},
                                      {50, ObjectKind::kUnseen, 0}};
  std::vector<ObjectEntry> objects_out(8);
  std::vector<PixelSample> pixels(150, PixelSample{5, 6, 2.0f}), pixels_out(200);
  std::vector<Point3f> points(150, Point3f{1, 2, 3}), points_out(200);
  const double joints[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  double joints_out[16];
  Bytes msg(kMessageHeaderSize + segmentation_size(CameraKind::kDepth, kW, kH));
  Bytes datagram(kDefaultMaxDatagram);

  AllocationScope scope;
  RawImageInfo ri;
  ri.width = kW;
  ri.height = kH;
  Result<std::size_t> p = encode_raw_depth(ri, range, valid, payload_area(msg));
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(
      decode_raw_image(std::span(msg).subspan(44, p.value), limits, ri, range_out, valid_out, {}),
      Error::kOk);
  ri.frame.camera = CameraKind::kColour;
  p = encode_raw_colour(ri, bayer, payload_area(msg));
  ASSERT_EQ(decode_raw_image(std::span(msg).subspan(44, p.value), limits, ri, {}, {}, mask_out),
            Error::kOk);
  SegmentationInfo si;
  si.width = kW;
  si.height = kH;
  p = encode_segmentation(si, valid, range, valid, payload_area(msg));
  ASSERT_EQ(decode_segmentation(std::span(msg).subspan(44, p.value), limits, si, mask_out,
                                range_out, valid_out),
            Error::kOk);
  FrameInfo f;
  p = encode_object_pixels(f, kW, kH, objects, pixels, payload_area(msg));
  ObjectPixelsInfo opi;
  ASSERT_EQ(decode_object_pixels(std::span(msg).subspan(44, p.value), limits, opi, objects_out,
                                 pixels_out),
            Error::kOk);
  p = encode_hull_vertices(f, objects, points, payload_area(msg));
  ObjectPointsInfo poi;
  ASSERT_EQ(decode_hull_vertices(std::span(msg).subspan(44, p.value), limits, poi, objects_out,
                                 points_out),
            Error::kOk);
  ASSERT_EQ(
      validate_payload(PayloadType::kHullVertices, std::span(msg).subspan(44, p.value), limits),
      Error::kOk);
  MinimumDistance md;
  p = encode_minimum_distance(md, payload_area(msg));
  ASSERT_EQ(decode_minimum_distance(std::span(msg).subspan(44, p.value), md), Error::kOk);
  CameraStatus cs;
  p = encode_camera_status(cs, payload_area(msg));
  ASSERT_EQ(decode_camera_status(std::span(msg).subspan(44, p.value), cs), Error::kOk);
  RobotStateInfo rs;
  p = encode_robot_state(rs, joints, payload_area(msg));
  ASSERT_EQ(decode_robot_state(std::span(msg).subspan(44, p.value), limits, rs, joints_out),
            Error::kOk);
  Configuration cfg;
  cfg.config_id = 1;
  p = encode_configuration(cfg, payload_area(msg));
  ASSERT_EQ(decode_configuration(std::span(msg).subspan(44, p.value), cfg), Error::kOk);
  TimeReference tr;
  p = encode_time_reference(tr, payload_area(msg));
  ASSERT_EQ(decode_time_reference(std::span(msg).subspan(44, p.value), tr), Error::kOk);

  Sender s(3, 1);
  const Result<std::size_t> m = s.seal(PayloadType::kTimeReference, 0, 1, 2, msg, p.value);
  MessageHeader h;
  ASSERT_EQ(open_message(std::span(msg).first(m.value), h), Error::kOk);
  const Result<std::size_t> d =
      write_fragment(std::span(msg).first(m.value), 0, kDefaultMaxDatagram, datagram);
  FragmentHeader fh;
  std::span<const std::byte> data;
  ASSERT_EQ(parse_fragment(std::span(datagram).first(d.value), fh, data), Error::kOk);
  EXPECT_EQ(scope.count(), 0);
}

TEST(Alloc, ReceiverAllocatesNothing) {
  // Start-up: endpoint storage and the sender's buffers.
  EndpointConfig c = camera_endpoint(3);
  c.reassembly_timeout_ns = 1000;
  auto ep = std::make_unique<FixedEndpoint<128 * 1024, 256>>(c);
  Endpoint* eps[] = {ep.get()};
  Receiver rx(eps);
  const Bytes image = depth_image_message(3, 1, 0, 100);
  const std::vector<Bytes> frags = fragments(image);
  Bytes msg(image.size());
  Bytes datagram(kDefaultMaxDatagram);
  Sender s(3, 1);

  AllocationScope scope;
  std::uint64_t now = 1000;
  for (int cycle = 0; cycle < 50; ++cycle) {
    now += 1000;
    // Re-seal the image with this cycle's sequence number, fragment it and receive it, with a
    // duplicate, a corrupt copy and a masquerading datagram thrown in.
    std::copy(image.begin(), image.end(), msg.begin());
    const Result<std::size_t> m =
        s.seal(PayloadType::kRawImage, 0, now - 10, now, msg, image.size() - kMessageHeaderSize);
    ASSERT_TRUE(m.ok());
    const std::size_t n = fragment_count(m.value, kDefaultMaxDatagram);
    Reception last;
    for (std::size_t i = n; i-- > 0;) {  // last fragment first: out of order
      const Result<std::size_t> d = write_fragment(msg, i, kDefaultMaxDatagram, datagram);
      const std::span<const std::byte> dg = std::span(datagram).first(d.value);
      last = rx.receive(0, dg, now);
      if (i == 2) {
        rx.receive(0, dg, now);  // duplicate
        datagram[40] ^= std::byte{1};
        rx.receive(0, dg, now);  // corrupt
      }
    }
    ASSERT_TRUE(last.message);
    rx.receive(0, frags[0], now);  // an old message: repetition / wrong order
    rx.receive(Receiver::kUnknownEndpoint, frags[1], now);
    rx.poll(now + 5000);
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(ep->stats().messages_accepted, 50u);
  EXPECT_EQ(ep->stats().duplicate_fragments, 50u);
  EXPECT_EQ(ep->stats().corrupted, 50u);
}

}  // namespace
}  // namespace vigil::wire::test
