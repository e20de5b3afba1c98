// Codecs: values round-trip to the signals' resolution, the byte layout is the documented one
// (CONTROLLER_LINK.md; hand-computed bytes), values that cannot be represented are sent as the
// safe or "unavailable" code, and decoders refuse out-of-range values, unknown enums and set
// reserved bits.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "shared/controller/e2e.hpp"
#include "shared/controller/messages.hpp"

namespace vigil::ctl {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Messages, TableIsConsistent) {
  std::set<std::uint16_t> ids, codes;
  for (std::size_t i = 0; i < kMessages.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(kMessages[i].id), i);
    EXPECT_LE(kMessages[i].can_id, kMaxStandardId);
    ids.insert(kMessages[i].can_id);
    codes.insert(kMessages[i].data_code);
  }
  EXPECT_EQ(ids.size(), kMessageCount);
  EXPECT_EQ(codes.size(), kMessageCount);
  EXPECT_EQ(data_id(MessageId::kSpeedLimit), 0x5610);
  EXPECT_EQ(data_id(MessageId::kHeartbeat, 0x01), 0x0140);
}

TEST(Messages, SpeedLimitLayout) {
  const CanFrame f = encode_speed_limit({0.5, 1.25, LimitReason::kCameraTimeout});
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(f.dlc, 8);
  // 0.5 -> 5000 = 0x1388; 1.25 m/s -> 1250 = 0x04E2; reason 2.
  EXPECT_EQ(f.data, (std::array<std::uint8_t, 8>{0, 0, 0x88, 0x13, 0xE2, 0x04, 2, 0}));
  SpeedLimit v;
  ASSERT_TRUE(decode_speed_limit(f, v));
  EXPECT_DOUBLE_EQ(v.override_fraction, 0.5);
  EXPECT_DOUBLE_EQ(v.max_tool_speed_mps, 1.25);
  EXPECT_EQ(v.reason, LimitReason::kCameraTimeout);
}

TEST(Messages, WorkedExampleOfControllerLinkMd) {
  // CONTROLLER_LINK.md section 3.3: override 0.5, 1.25 m/s, separation, counter 3, link 0x56.
  CanFrame f = encode_speed_limit({0.5, 1.25, LimitReason::kSeparation});
  e2e_protect(f, data_id(MessageId::kSpeedLimit, 0x56), 3);
  EXPECT_EQ(f.data, (std::array<std::uint8_t, 8>{0xAD, 0x03, 0x88, 0x13, 0xE2, 0x04, 0, 0}));
}

TEST(Messages, SpeedLimitUnrepresentableValuesEncodeSafely) {
  SpeedLimit v;
  ASSERT_TRUE(decode_speed_limit(encode_speed_limit({kNaN, kNaN, LimitReason::kSeparation}), v));
  EXPECT_EQ(v.override_fraction, 0.0);
  EXPECT_EQ(v.max_tool_speed_mps, 0.0);
  ASSERT_TRUE(decode_speed_limit(encode_speed_limit({-0.3, -1, LimitReason::kSeparation}), v));
  EXPECT_EQ(v.override_fraction, 0.0);
  ASSERT_TRUE(decode_speed_limit(encode_speed_limit({7.0, 1e9, LimitReason::kSeparation}), v));
  EXPECT_EQ(v.override_fraction, 1.0);
  EXPECT_DOUBLE_EQ(v.max_tool_speed_mps, 65.535);
}

TEST(Messages, SpeedLimitDecoderRefusesBadValues) {
  const CanFrame good = encode_speed_limit({0.25, 1.0, LimitReason::kSeparation});
  SpeedLimit v;
  CanFrame f = good;
  f.data[2] = 0x11;  // 10001 > 1.0
  f.data[3] = 0x27;
  EXPECT_FALSE(decode_speed_limit(f, v));
  f = good;
  f.data[6] = 8;  // unknown reason
  EXPECT_FALSE(decode_speed_limit(f, v));
  f = good;
  f.data[7] = 1;  // reserved
  EXPECT_FALSE(decode_speed_limit(f, v));
  f = good;
  f.data[1] = 0x10;  // reserved nibble
  EXPECT_FALSE(decode_speed_limit(f, v));
  f = good;
  f.id = 0x101;
  EXPECT_FALSE(decode_speed_limit(f, v));
  EXPECT_TRUE(decode_speed_limit(good, v));
}

TEST(Messages, JointStateRoundTripAndUnavailable) {
  JointState q;
  q.q = {0.0, -1.5, 2.61799, 4.71, -1.83, -4.71};
  const CanFrame a = encode_joint_state_a(q);
  const CanFrame b = encode_joint_state_b(q);
  EXPECT_EQ(a.id, 0x180u);
  EXPECT_EQ(b.id, 0x181u);
  // -1.5 rad / 0.0002 = -7500 = 0xE2B4 (two's complement, little-endian).
  EXPECT_EQ(a.data[4], 0xB4);
  EXPECT_EQ(a.data[5], 0xE2);
  JointState r;
  ASSERT_TRUE(decode_joint_state_a(a, r));
  ASSERT_TRUE(decode_joint_state_b(b, r));
  for (std::size_t i = 0; i < kJoints; ++i)
    EXPECT_NEAR(r.q[i], q.q[i], kJointScale / 2 + 1e-12);
  JointState bad = q;
  bad.q[4] = kNaN;
  EXPECT_FALSE(decode_joint_state_b(encode_joint_state_b(bad), r));
  bad.q[4] = 7.0;  // beyond +-6.5534 rad: not wrapped, not clamped
  EXPECT_FALSE(decode_joint_state_b(encode_joint_state_b(bad), r));
  EXPECT_TRUE(decode_joint_state_a(encode_joint_state_a(bad), r));
}

TEST(Messages, ControllerStatusRoundTripAndRanges) {
  ControllerStatus s{ControllerMode::kProtectiveStop, StopReason::kLimitTimeout,
                     WatchdogState::kExpired, 17, 0.1234};
  const CanFrame f = encode_controller_status(s);
  EXPECT_EQ(f.data[2], 2);
  EXPECT_EQ(f.data[3], 1);
  EXPECT_EQ(f.data[4], 2);
  EXPECT_EQ(f.data[5], 17);
  ControllerStatus r;
  ASSERT_TRUE(decode_controller_status(f, r));
  EXPECT_EQ(r.mode, s.mode);
  EXPECT_EQ(r.stop_reason, s.stop_reason);
  EXPECT_EQ(r.watchdog, s.watchdog);
  EXPECT_NEAR(r.applied_override, 0.1234, 1e-9);
  for (int at : {2, 3, 4}) {
    CanFrame g = f;
    g.data[at] = 9;
    EXPECT_FALSE(decode_controller_status(g, r)) << at;
  }
}

TEST(Messages, ConfigRoundTripAndConservativeSaturation) {
  ConfigRequest rq;
  ASSERT_TRUE(decode_config_request(encode_config_request({42, ConfigItem::kStopping}), rq));
  EXPECT_EQ(rq.token, 42);
  CanFrame bad_item = encode_config_request({42, ConfigItem::kStopping});
  bad_item.data[3] = 1;
  EXPECT_FALSE(decode_config_request(bad_item, rq));

  ConfigResponse rs;
  ASSERT_TRUE(decode_config_response(
      encode_config_response({42, RobotType::kStaubliRx160, 0.35, 0.42}), rs));
  EXPECT_EQ(rs.token, 42);
  EXPECT_EQ(rs.robot, RobotType::kStaubliRx160);
  EXPECT_DOUBLE_EQ(rs.stop_time_s, 0.35);
  EXPECT_DOUBLE_EQ(rs.stop_distance_m, 0.42);
  // Unknown or absurd stopping figures are never reported shorter than they may be.
  ASSERT_TRUE(
      decode_config_response(encode_config_response({1, RobotType::kUnknown, kNaN, -1}), rs));
  EXPECT_DOUBLE_EQ(rs.stop_time_s, 65.535);
  EXPECT_DOUBLE_EQ(rs.stop_distance_m, 65.535);
  ASSERT_TRUE(
      decode_config_response(encode_config_response({1, RobotType::kUnknown, 100, 100}), rs));
  EXPECT_DOUBLE_EQ(rs.stop_time_s, 65.535);
}

TEST(Messages, HeartbeatRoundTrip) {
  const CanFrame f = encode_heartbeat({NodeState::kOperational, 0x01020304u});
  EXPECT_EQ(f.id, 0x701u);
  EXPECT_EQ(f.data, (std::array<std::uint8_t, 8>{0, 0, 1, 0, 4, 3, 2, 1}));
  Heartbeat h;
  ASSERT_TRUE(decode_heartbeat(f, h));
  EXPECT_EQ(h.uptime_ms, 0x01020304u);
  CanFrame g = f;
  g.data[2] = 3;
  EXPECT_FALSE(decode_heartbeat(g, h));
}

}  // namespace
}  // namespace vigil::ctl
