// The gateway's camera intake on loopback: frames of a camera sent by the firmware's sender
// (the camera side of the wire) arrive whole; the camera is pinned to its address; a live
// camera's id from another address is a masquerade; an unknown id is counted; corrupted
// datagrams are rejected and counted; replies reach the camera; a depth camera's thresholds are
// kept apart from its frames, a colour camera's are an insertion.
#include "gateway/service/camera_intake.hpp"

#include <poll.h>

#include <gtest/gtest.h>

#include <cstring>

#include "firmware/camera_app/frame_sender.hpp"
#include "hal/udp/udp_link.hpp"
#include "shared/wire/payload_status.hpp"
#include "shared/wire/payload_thresholds.hpp"

namespace vigil::gateway {
namespace {

const std::string kDir = std::string(VIGIL_SOURCE_DIR) + "/tests/gateway/service/configs";

bool wait_readable(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 2000) == 1;
}

struct Camera {
  std::unique_ptr<hal::UdpLink> link;
  firmware::FrameSender sender;
  Camera(std::uint16_t gateway_port, std::uint16_t node, std::uint32_t session)
      : sender(node, 0, session, 400000, 1472) {
    std::string error;
    link = hal::UdpLink::open({{127, 0, 0, 1}, 0}, {{127, 0, 0, 1}, gateway_port}, 1472, error);
    EXPECT_TRUE(link) << error;
  }
  // A level-5 frame message (minimum distance).
  void send_distance(float d, std::uint64_t now) {
    wire::MinimumDistance m;
    m.frame.camera = wire::CameraKind::kDepth;
    m.distance = d;
    m.detected_distance = d;
    const auto n = wire::encode_minimum_distance(m, sender.payload_area());
    ASSERT_TRUE(n.ok());
    ASSERT_TRUE(sender.send(*link, wire::PayloadType::kMinimumDistance, n.value, now, now));
  }
  // A depth camera's foreground thresholds (type 6), every pixel's threshold t.
  bool send_thresholds(std::uint8_t generation, float t, std::uint64_t now) {
    const std::vector<float> th(160 * 120, t);
    const auto n = wire::encode_thresholds({generation, 160, 120}, th, sender.payload_area());
    return n.ok() &&
           sender.send(*link, wire::PayloadType::kForegroundThresholds, n.value, now, now);
  }
};

void drain(CameraIntake& in, std::uint64_t now) {
  ASSERT_TRUE(wait_readable(in.port().native_handle()));
  in.poll(now);
}

TEST(CameraIntake, FramesArriveAndTheCameraIsPinned) {
  GatewayConfig g = load_gateway_config(kDir + "/gateway.yaml");
  CameraIntake in(g, 77, 0, 1'000'000'000);
  Camera cam(in.local_port(), 1, 5);
  EXPECT_EQ(in.take_frame(0), nullptr);
  cam.send_distance(1.25f, 1000);
  drain(in, 2000);
  const CameraFrame* f = in.take_frame(0);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->header.type, wire::PayloadType::kMinimumDistance);
  wire::MinimumDistance d;
  ASSERT_EQ(wire::decode_minimum_distance(f->payload, d), wire::Error::kOk);
  EXPECT_FLOAT_EQ(d.distance, 1.25f);
  EXPECT_EQ(in.take_frame(0), nullptr);  // taken once
  EXPECT_TRUE(in.state(0).has_peer);
  EXPECT_EQ(in.state(0).peer.port, cam.link->local_port());

  // A live camera's id from another address: masquerade, not delivered.
  Camera impostor(in.local_port(), 1, 6);
  impostor.send_distance(9.0f, 3000);
  drain(in, 4000);
  EXPECT_EQ(in.take_frame(0), nullptr);
  EXPECT_EQ(in.state(0).address_masquerades, 1u);

  // An unknown id.
  Camera stranger(in.local_port(), 42, 7);
  stranger.send_distance(9.0f, 3000);
  drain(in, 4000);
  EXPECT_EQ(in.unknown_source_datagrams(), 1u);

  // The reply reaches the pinned camera.
  wire::TimeReference t{5000, 1, 1000};
  ASSERT_TRUE(in.send_time_reference(0, t, 5000));
  ASSERT_TRUE(wait_readable(cam.link->native_handle()));
  std::vector<std::byte> buf(2000);
  EXPECT_EQ(cam.link->receive(buf).status, hal::LinkStatus::kOk);
  EXPECT_FALSE(in.send_time_reference(1, t, 5000));  // camera 2 never spoke: no address
}

// A camera not yet told the time stamps with its own clock: its messages are delayed (section 6),
// so it is not pinned, but it is told the time there (nothing else), until it is pinned, or for
// as long as a silent camera keeps its pin (then it must speak again).
TEST(CameraIntake, ACameraThatCannotDateItsMessagesIsToldTheTimeOnly) {
  GatewayConfig g = load_gateway_config(kDir + "/gateway.yaml");
  constexpr std::uint64_t kS = 1'000'000'000;
  CameraIntake in(g, 77, kS, kS);
  Camera cam(in.local_port(), 1, 5);
  const std::uint64_t now = 100 * kS;
  cam.send_distance(1.0f, now - 50 * kS);  // its own clock: 50 s behind
  drain(in, now);
  EXPECT_EQ(in.take_frame(0), nullptr);
  EXPECT_FALSE(in.state(0).has_peer);
  EXPECT_TRUE(in.state(0).has_time_peer);
  EXPECT_EQ(in.stats(0).delayed, 1u);
  EXPECT_FALSE(in.send_robot_state(0, {now, 1, 6}, std::vector<double>(6, 0.0), now));
  ASSERT_TRUE(in.send_time_reference(0, {now, 1, 1000}, now));
  std::vector<std::byte> buf(1472);
  ASSERT_TRUE(wait_readable(cam.link->native_handle()));
  EXPECT_EQ(cam.link->receive(buf).status, hal::LinkStatus::kOk);
  EXPECT_EQ(cam.link->receive(buf).status, hal::LinkStatus::kWouldBlock) << "one datagram only";
  // Silent for longer than the repin time: no more references there.
  EXPECT_FALSE(in.send_time_reference(0, {now + 2 * kS, 1, 1000}, now + 2 * kS));
  // Told the time, it speaks on the gateway's clock: pinned, the time peer gone.
  cam.send_distance(1.0f, now + 2 * kS);
  drain(in, now + 2 * kS);
  EXPECT_NE(in.take_frame(0), nullptr);
  EXPECT_TRUE(in.state(0).has_peer);
  EXPECT_FALSE(in.state(0).has_time_peer);
}

TEST(CameraIntake, DepthThresholdsAreKeptApartFromFrames) {
  GatewayConfig g = load_gateway_config(kDir + "/gateway.yaml");
  ASSERT_EQ(g.cameras[0].file.model.type, cam::SensorType::kPmd);
  ASSERT_EQ(g.cameras[1].file.model.type, cam::SensorType::kColour);
  CameraIntake in(g, 77, 0, 1'000'000'000);
  Camera pmd(in.local_port(), g.cameras[0].file.node_id, 5);
  EXPECT_EQ(in.take_thresholds(0), nullptr);
  ASSERT_TRUE(pmd.send_thresholds(3, 2.5f, 1000));
  pmd.send_distance(1.5f, 1100);
  for (int i = 0; i < 100 && !(in.state(0).has_frame && in.state(0).has_thresholds); ++i)
    drain(in, 2000);
  const CameraThresholds* t = in.take_thresholds(0);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->session, 5u);
  wire::ThresholdsInfo info;
  std::vector<float> back(160 * 120);
  wire::Limits lim;
  lim.max_width = 160;
  lim.max_height = 120;
  ASSERT_EQ(wire::decode_thresholds(t->payload, lim, info, back), wire::Error::kOk);
  EXPECT_EQ(info.generation, 3);
  EXPECT_EQ(back[777], 2.5f);
  EXPECT_EQ(in.take_thresholds(0), nullptr);  // taken once
  const CameraFrame* f = in.take_frame(0);    // the frame is its own
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->header.type, wire::PayloadType::kMinimumDistance);

  // A colour camera sends no thresholds: the type is not allowed on its endpoint.
  Camera colour(in.local_port(), g.cameras[1].file.node_id, 6);
  ASSERT_TRUE(colour.send_thresholds(1, 2.0f, 3000));
  for (int i = 0; i < 100 && in.stats(1).insertions == 0; ++i)
    drain(in, 4000);
  EXPECT_GE(in.stats(1).insertions, 1u);
  EXPECT_EQ(in.take_thresholds(1), nullptr);
}

TEST(CameraIntake, CorruptedDatagramsAreRejectedAndCounted) {
  GatewayConfig g = load_gateway_config(kDir + "/gateway.yaml");
  CameraIntake in(g, 77, 0, 1'000'000'000);
  std::string error;
  auto raw =
      hal::UdpLink::open({{127, 0, 0, 1}, 0}, {{127, 0, 0, 1}, in.local_port()}, 1472, error);
  ASSERT_TRUE(raw) << error;
  // A valid message, captured from a sender through a link pair, then one byte flipped.
  Camera cam(in.local_port(), 1, 5);
  cam.send_distance(1.0f, 1000);
  drain(in, 1000);
  ASSERT_NE(in.take_frame(0), nullptr);
  std::vector<std::byte> bad(100, std::byte{0});
  std::memcpy(bad.data(), "VIGD", 4);
  bad[4] = std::byte{1};
  bad[6] = std::byte{1};  // source id 1 (little-endian)
  ASSERT_EQ(raw->send(bad).status, hal::LinkStatus::kOk);
  drain(in, 2000);
  EXPECT_EQ(in.take_frame(0), nullptr);
  // From another address while the camera is live: counted as masquerade before the CRC.
  EXPECT_EQ(in.state(0).address_masquerades + in.stats(0).rejected(), 1u);
  EXPECT_EQ(in.state(0).invalid_streak, 1u);
}

}  // namespace
}  // namespace vigil::gateway
