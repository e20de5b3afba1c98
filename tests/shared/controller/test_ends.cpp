// The two ends of the link together: what one transmitter sends the other receiver accepts;
// insertion (ids nobody expects, own frames echoed back, extended ids), masquerade (another
// cell's link id), pairing of the joint-state halves and receive timeouts are detected and
// counted; and steady-state transmit + receive allocates nothing.
#define VIGIL_DEFINE_ALLOC_COUNTER
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <array>

#include "shared/controller/controller_end.hpp"
#include "shared/controller/gateway_end.hpp"

namespace vigil::ctl {
namespace {

constexpr std::uint64_t kMs = 1'000'000;

JointState pose(double base) {
  JointState q;
  for (std::size_t i = 0; i < kJoints; ++i)
    q.q[i] = base + 0.1 * static_cast<double>(i);
  return q;
}

TEST(Ends, SpeedLimitsReachTheController) {
  GatewayTransmitter tx;
  ControllerReceiver rx({});
  for (int i = 0; i < 20; ++i) {
    const auto t = static_cast<std::uint64_t>(i) * 10 * kMs;
    const ControllerRx r = rx.receive(tx.speed_limit({0.05 * i, 1.0, LimitReason::kSeparation}), t);
    ASSERT_EQ(r.kind, ControllerRx::Kind::kSpeedLimit) << i << " " << to_string(r.fault);
    EXPECT_NEAR(r.speed_limit.override_fraction, 0.05 * i, 1e-4);
    EXPECT_FALSE(rx.poll(t));
  }
  const ControllerRx c = rx.receive(tx.config_request({9, ConfigItem::kStopping}), 200 * kMs);
  ASSERT_EQ(c.kind, ControllerRx::Kind::kConfigRequest);
  EXPECT_EQ(c.config_request.token, 9);
  EXPECT_EQ(rx.rejected(), 0u);
}

TEST(Ends, JointStateHalvesArePairedByCounter) {
  ControllerTransmitter tx;
  GatewayReceiver rx({});
  auto f = tx.joint_state(pose(0.5));
  EXPECT_EQ(rx.receive(f[0], 0).kind, GatewayRx::Kind::kNone);  // A waits for its B
  const GatewayRx r = rx.receive(f[1], 0);
  ASSERT_EQ(r.kind, GatewayRx::Kind::kJointState);
  for (std::size_t i = 0; i < kJoints; ++i)
    EXPECT_NEAR(r.joint_state.q[i], pose(0.5).q[i], 1e-4);
  // A of one sample with B of the next (A2 lost): not a sample.
  auto g = tx.joint_state(pose(0.6));
  auto h = tx.joint_state(pose(0.7));
  EXPECT_EQ(rx.receive(g[0], 10 * kMs).kind, GatewayRx::Kind::kNone);
  EXPECT_EQ(rx.receive(h[1], 20 * kMs).kind, GatewayRx::Kind::kNone);
  EXPECT_EQ(rx.unpaired_joint_frames(), 1u);
  EXPECT_EQ(rx.stats(MessageId::kJointStateB).lost_frames, 1u);
}

TEST(Ends, AStaleJointStateAIsNotPairedAfterTheCounterWraps) {
  ControllerTransmitter tx;
  GatewayReceiver rx({});
  std::uint64_t t = 0;
  auto first = tx.joint_state(pose(0.1));
  rx.receive(first[0], t);  // its B is lost
  // 16 samples later the counter is back to the A's value; everything in between is lost.
  std::array<CanFrame, 2> later{};
  for (int i = 0; i < 16; ++i) {
    later = tx.joint_state(pose(0.2));
    t += 10'000'000;
  }
  ASSERT_EQ(e2e_counter(later[1]), e2e_counter(first[0]));
  EXPECT_EQ(rx.receive(later[1], t).kind, GatewayRx::Kind::kNone);
}

TEST(Ends, ControllerFramesReachTheGateway) {
  ControllerTransmitter tx;
  GatewayReceiver rx({});
  const GatewayRx s = rx.receive(
      tx.status({ControllerMode::kRunning, StopReason::kNone, WatchdogState::kOk, 0, 0.75}), 0);
  ASSERT_EQ(s.kind, GatewayRx::Kind::kControllerStatus);
  EXPECT_EQ(s.status.mode, ControllerMode::kRunning);
  const GatewayRx c = rx.receive(tx.config_response({9, RobotType::kStaubliRx160, 0.3, 0.25}), 0);
  ASSERT_EQ(c.kind, GatewayRx::Kind::kConfigResponse);
  EXPECT_EQ(c.config_response.token, 9);
  const GatewayRx h = rx.receive(tx.heartbeat({NodeState::kOperational, 1234}), 0);
  ASSERT_EQ(h.kind, GatewayRx::Kind::kHeartbeat);
  EXPECT_EQ(h.heartbeat.uptime_ms, 1234u);
}

TEST(Ends, InsertionUnknownIdsEchoesAndExtendedIds) {
  GatewayTransmitter gtx;
  ControllerTransmitter ctx;
  ControllerReceiver crx({});
  GatewayReceiver grx({});
  CanFrame unknown;
  unknown.id = 0x123;
  unknown.dlc = 8;
  EXPECT_EQ(crx.receive(unknown, 0).fault, E2EFault::kInsertion);
  EXPECT_EQ(grx.receive(unknown, 0).fault, E2EFault::kInsertion);
  // Each end's own frames (a loop-back, or a second gateway on the bus) are not for it.
  EXPECT_EQ(crx.receive(ctx.heartbeat({}), 0).fault, E2EFault::kInsertion);
  EXPECT_EQ(grx.receive(gtx.speed_limit({1, 1, LimitReason::kSeparation}), 0).fault,
            E2EFault::kInsertion);
  CanFrame ext = gtx.speed_limit({1, 1, LimitReason::kSeparation});
  ext.extended = true;
  EXPECT_EQ(crx.receive(ext, 0).fault, E2EFault::kInsertion);
  EXPECT_EQ(crx.insertions(), 3u);
  EXPECT_EQ(grx.insertions(), 2u);
  EXPECT_EQ(crx.stats(MessageId::kSpeedLimit).accepted, 0u);
}

TEST(Ends, AnotherCellsGatewayIsAMasquerade) {
  GatewayTransmitter ours(0x56);
  GatewayTransmitter theirs(0x57);
  const std::array<std::uint16_t, 1> known{data_id(MessageId::kSpeedLimit, 0x57)};
  ControllerRxConfig cfg;
  cfg.foreign_data_ids = known;
  ControllerReceiver rx(cfg);
  ASSERT_EQ(rx.receive(ours.speed_limit({0.2, 1, LimitReason::kSeparation}), 0).kind,
            ControllerRx::Kind::kSpeedLimit);
  // Same CAN id, plausible content, valid for its own link: rejected here.
  const ControllerRx r = rx.receive(theirs.speed_limit({1, 5, LimitReason::kSeparation}), 1);
  EXPECT_EQ(r.kind, ControllerRx::Kind::kNone);
  EXPECT_EQ(r.fault, E2EFault::kMasquerade);
  EXPECT_EQ(rx.stats(MessageId::kSpeedLimit).masquerades, 1u);
}

TEST(Ends, TimeoutsPerMessage) {
  ControllerTransmitter ctx;
  GatewayReceiver grx({}, 0);
  EXPECT_FALSE(grx.poll(30 * kMs).any());
  const GatewayTimeouts t = grx.poll(36 * kMs);
  EXPECT_TRUE(t.joint_state);
  EXPECT_FALSE(t.status);
  for (const CanFrame& f : ctx.joint_state(pose(0)))
    grx.receive(f, 40 * kMs);
  EXPECT_FALSE(grx.poll(41 * kMs).joint_state);
  EXPECT_TRUE(grx.poll(400 * kMs).heartbeat);

  GatewayTransmitter gtx;
  ControllerReceiver crx({}, 0);
  crx.receive(gtx.speed_limit({1, 1, LimitReason::kSeparation}), 0);
  EXPECT_FALSE(crx.poll(30 * kMs));
  EXPECT_TRUE(crx.poll(31 * kMs));
  EXPECT_EQ(crx.stats(MessageId::kSpeedLimit).timeouts, 1u);
}

TEST(Ends, SteadyStateAllocatesNothing) {
  GatewayTransmitter gtx;
  ControllerTransmitter ctx;
  ControllerReceiver crx({});
  GatewayReceiver grx({});
  test::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) {
    const auto t = static_cast<std::uint64_t>(i) * 10 * kMs;
    crx.receive(gtx.speed_limit({0.5, 1, LimitReason::kSeparation}), t);
    for (const CanFrame& f : ctx.joint_state(pose(0.01 * i)))
      grx.receive(f, t);
    CanFrame bad = gtx.speed_limit({0.5, 1, LimitReason::kSeparation});
    bad.data[3] ^= 0x40;
    crx.receive(bad, t);
    crx.poll(t);
    grx.poll(t);
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(crx.stats(MessageId::kSpeedLimit).accepted, 1000u);
  EXPECT_EQ(crx.stats(MessageId::kSpeedLimit).corrupted, 1000u);
}

}  // namespace
}  // namespace vigil::ctl
