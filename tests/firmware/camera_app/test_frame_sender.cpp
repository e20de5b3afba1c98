#include <gtest/gtest.h>

#include <memory>

#include "fake_link.hpp"
#include "firmware/camera_app/frame_sender.hpp"
#include "shared/wire/payload_image.hpp"
#include "shared/wire/payload_status.hpp"
#include "shared/wire/receiver.hpp"

namespace vigil::firmware {
namespace {

// The gateway's view: an endpoint that accepts this camera's messages.
std::unique_ptr<wire::FixedEndpoint<1 << 20, 1024>> gateway_endpoint(std::uint16_t camera) {
  wire::EndpointConfig c;
  c.own_id = 0;
  c.expected_source = camera;
  c.allowed_types = ~std::uint64_t{0};
  c.limits.max_width = 160;
  c.limits.max_height = 120;
  c.limits.max_objects = 64;
  c.limits.max_points_per_object = 100000;
  c.limits.max_total_points = 100000;
  return std::make_unique<wire::FixedEndpoint<1 << 20, 1024>>(c);
}

TEST(FrameSender, LargeMessageArrivesWholeThroughTheReceiver) {
  test::FakeLink link(1472);
  FrameSender sender(4, 0, 99, 200000, 1472);
  // A raw depth image: 160 x 120 floats, many datagrams.
  std::vector<float> range(160 * 120, 2.0f);
  std::vector<std::uint8_t> valid(160 * 120, 1);
  const auto n = wire::encode_raw_depth(
      {{7, wire::kNoRobotState, 0, wire::CameraKind::kDepth}, 160, 120, wire::BayerPattern::kRggb},
      range, valid, sender.payload_area());
  ASSERT_TRUE(n.ok());
  ASSERT_TRUE(sender.send(link, wire::PayloadType::kRawImage, n.value, 100, 200));
  EXPECT_GT(link.sent.size(), 50u);
  auto gw = gateway_endpoint(4);
  int messages = 0;
  for (const auto& d : link.sent) {
    const auto r = gw->receive(d, 300);
    EXPECT_EQ(r.fault, wire::Fault::kNone);
    if (r.message) {
      ++messages;
      EXPECT_EQ(r.header.type, wire::PayloadType::kRawImage);
      EXPECT_EQ(r.header.capture_ns, 100u);
      EXPECT_EQ(r.header.payload_length, n.value);
    }
  }
  EXPECT_EQ(messages, 1);
  EXPECT_EQ(sender.counters().datagrams, link.sent.size());
}

TEST(FrameSender, RefusedPeerStopsTheMessageAndCounts) {
  test::FakeLink link(1472);
  link.refuse = true;
  FrameSender sender(4, 0, 99, 200000, 1472);
  std::vector<std::uint8_t> bayer(320 * 240, 1);
  const auto n = wire::encode_raw_colour(
      {{1, wire::kNoRobotState, 0, wire::CameraKind::kColour}, 320, 240, wire::BayerPattern::kRggb},
      bayer, sender.payload_area());
  ASSERT_TRUE(n.ok());
  EXPECT_FALSE(sender.send(link, wire::PayloadType::kRawImage, n.value, 1, 2));
  EXPECT_TRUE(sender.peer_refused());
  EXPECT_EQ(sender.counters().refused, 1u);
  EXPECT_GT(sender.counters().datagrams_dropped, 10u);
  EXPECT_EQ(sender.counters().messages, 1u);
}

TEST(FrameSender, PayloadTooLargeForTheBufferIsASealError) {
  test::FakeLink link;
  FrameSender sender(4, 0, 99, 64, 1472);
  EXPECT_FALSE(sender.send(link, wire::PayloadType::kCameraStatus, 65, 1, 2));
  EXPECT_EQ(sender.counters().seal_errors, 1u);
  EXPECT_TRUE(link.sent.empty());
}

}  // namespace
}  // namespace vigil::firmware
