#include <gtest/gtest.h>

#include <array>

#include "fake_link.hpp"
#include "firmware/camera_app/control_link.hpp"
#include "firmware_test_util.hpp"
#include "hal/posix/manual_clock.hpp"

namespace vigil::firmware {
namespace {

using test::FakeLink;
using test::gateway_datagrams;

constexpr std::uint16_t kCamera = 3;
constexpr std::uint16_t kGateway = 0;

void queue(FakeLink& link, const std::vector<test::Bytes>& datagrams) {
  for (const auto& d : datagrams)
    link.inbox.push_back(d);
}

std::vector<test::Bytes> robot_state(wire::Sender& s, std::uint32_t seq, double q0,
                                     std::size_t joints = 6) {
  return gateway_datagrams(s, wire::PayloadType::kRobotState, kCamera, 1000,
                           [&](std::span<std::byte> out) {
                             std::vector<double> q(joints, 0.25);
                             q[0] = q0;
                             return wire::encode_robot_state({5000, seq, 0}, q, out);
                           });
}

// A time reference sealed and read as `gateway_now` on the gateway's clock, time base `base`.
void queue_reference(FakeLink& link, wire::Sender& gw, std::uint64_t gateway_now,
                     std::uint32_t base) {
  queue(link, gateway_datagrams(gw, wire::PayloadType::kTimeReference, kCamera, gateway_now,
                                [&](std::span<std::byte> out) {
                                  return wire::encode_time_reference({gateway_now, base, 0}, out);
                                }));
}

TEST(ControlLink, TakesRobotStateConfigurationAndTime) {
  FakeLink link;
  ControlLink control(kCamera, kGateway, 1472, 6);
  wire::Sender gw(kGateway, 77);
  queue(link, robot_state(gw, 11, 1.5));
  wire::Configuration c;
  c.config_id = 9;
  c.level = 2;
  queue(link, gateway_datagrams(
                  gw, wire::PayloadType::kConfiguration, kCamera, 1000,
                  [&](std::span<std::byte> out) { return wire::encode_configuration(c, out); }));
  queue(link, gateway_datagrams(gw, wire::PayloadType::kTimeReference, kCamera, 1000,
                                [&](std::span<std::byte> out) {
                                  return wire::encode_time_reference({2'000'000, 1, 100}, out);
                                }));
  EXPECT_FALSE(control.synchronised());
  control.poll(link, posix::ManualClock(500'000));
  ASSERT_TRUE(control.has_robot());
  EXPECT_EQ(control.robot().sequence, 11u);
  EXPECT_EQ(control.robot().measured_ns, 5000u);
  EXPECT_EQ(control.robot().dof, 6);
  EXPECT_DOUBLE_EQ(control.robot().q[0], 1.5);
  EXPECT_DOUBLE_EQ(control.robot().q[5], 0.25);
  ASSERT_TRUE(control.configuration_pending());
  EXPECT_EQ(control.take_configuration(), c);
  EXPECT_FALSE(control.configuration_pending());
  ASSERT_TRUE(control.synchronised());
  // The reference less its stated uncertainty (100 ns), read at local 500 us.
  EXPECT_EQ(control.to_system_time(500'000), 1'999'900u);
  EXPECT_EQ(control.to_local_time(1'999'910), 500'010u);
  EXPECT_EQ(control.wire_faults(), 0u);
}

TEST(ControlLink, RejectsMasqueradeCorruptionRepetitionAndWrongJointCount) {
  FakeLink link;
  ControlLink control(kCamera, kGateway, 1472, 6);
  wire::Sender impostor(42, 5);  // not the gateway
  queue(link, robot_state(impostor, 1, 9.0));
  wire::Sender gw(kGateway, 77);
  auto good = robot_state(gw, 1, 0.5);
  auto corrupt = good;
  corrupt[0][40] ^= std::byte{0x01};
  queue(link, corrupt);
  queue(link, good);
  queue(link, good);                        // repetition
  queue(link, robot_state(gw, 2, 0.7, 5));  // 5 joints for a 6-joint robot
  control.poll(link, posix::ManualClock(1000));
  ASSERT_TRUE(control.has_robot());
  EXPECT_DOUBLE_EQ(control.robot().q[0], 0.5);
  EXPECT_EQ(control.robot().sequence, 1u);
  const auto& st = control.wire_stats();
  EXPECT_EQ(st.masquerades, 1u);
  EXPECT_EQ(st.corrupted, 1u);
  EXPECT_EQ(st.repetitions, 1u);
  // Too many joints for the receiver's capacity is rejected by the wire layer (oversize); fewer
  // passes the wire and is refused by the camera.
  EXPECT_EQ(control.counters().bad_joint_count + st.oversize + st.malformed, 1u);
  EXPECT_GE(control.wire_faults(), 3u);
}

// Gateway time = local + 1 s exactly. Each reference is read some time after it was sealed (the
// wait until the camera's next frame); the camera must keep the tightest of the lower bounds they
// give, never a bound above the true offset, and forget them when the time base restarts.
TEST(ControlLink, TimeOffsetIsTheTightestLowerBound) {
  constexpr std::uint64_t kTrue = 1'000'000'000;
  FakeLink link;
  ControlLink control(kCamera, kGateway, 1472, 6);
  wire::Sender gw(kGateway, 77);
  auto reference = [&](std::uint64_t sealed_local, std::uint64_t read_local, std::uint32_t base) {
    const std::uint64_t ref = sealed_local + kTrue;
    queue(link, gateway_datagrams(gw, wire::PayloadType::kTimeReference, kCamera, ref,
                                  [&](std::span<std::byte> out) {
                                    return wire::encode_time_reference({ref, base, 0}, out);
                                  }));
    control.poll(link, posix::ManualClock(read_local));
  };
  auto error_at = [&](std::uint64_t local) {  // estimate - truth (<= 0: a frame looks older)
    return static_cast<std::int64_t>(control.to_system_time(local)) -
           static_cast<std::int64_t>(local + kTrue);
  };
  const std::uint64_t s = 1'000'000'000;
  // Before any reference: the local clock as it is, however long the camera has been running
  // (CLOCK_MONOTONIC counts from boot).
  EXPECT_EQ(control.to_system_time(100'000 * s), 100'000 * s);
  reference(10 * s, 10 * s + 90'000'000, 7);  // read 90 ms late
  EXPECT_EQ(error_at(10 * s + 90'000'000), -90'000'000);
  reference(11 * s, 11 * s + 2'000'000, 7);  // 2 ms late: tighter
  const std::int64_t e = error_at(11 * s + 2'000'000);
  EXPECT_EQ(e, -2'000'000);
  reference(12 * s, 12 * s + 60'000'000, 7);  // 60 ms late: the 2 ms bound stays, less drift
  const std::int64_t drift = static_cast<std::int64_t>(
      (58'000'000 + s) / (1'000'000 / ControlLink::kClockDriftPpm));  // 1.058 s at 200 ppm
  EXPECT_EQ(error_at(12 * s + 60'000'000), e - drift);
  EXPECT_LE(error_at(12 * s + 60'000'000), 0);
  // Between references the bound keeps decaying at the drift rate, both ways in time.
  EXPECT_LT(error_at(20 * s), error_at(12 * s + 60'000'000));
  EXPECT_LT(error_at(11 * s), error_at(12 * s + 60'000'000));
  // A new time base (the gateway restarted): its first reference alone counts.
  reference(13 * s, 13 * s + 80'000'000, 8);
  EXPECT_EQ(error_at(13 * s + 80'000'000), -80'000'000);
  EXPECT_EQ(control.counters().time_references, 4u);
}

// A link whose every receive takes 10 ms of the camera's clock (a busy board, a preemption).
class SlowLink : public FakeLink {
 public:
  explicit SlowLink(posix::ManualClock& clock) : clock_(clock) {}
  hal::LinkResult receive(std::span<std::byte> buffer) override {
    clock_.advance(10'000'000);
    return FakeLink::receive(buffer);
  }

 private:
  posix::ManualClock& clock_;
};

// A gateway restarted on a rebooted host stamps on a clock that began again near 0: its new
// session looks older than the last accepted message, and the receiver takes it for a late
// message of the old session (wrong order). Three of its time references with rising sequence
// numbers, while the old session is silent, are evidence of a live gateway: the camera then takes
// the new session and its time.
TEST(ControlLink, AGatewayRestartedOnAClockThatWentBackIsTakenAfterThreeReferences) {
  FakeLink link;
  ControlLink control(kCamera, kGateway, 1472, 6);
  auto reference = [&](wire::Sender& gw, std::uint64_t gateway_now, std::uint32_t base) {
    queue_reference(link, gw, gateway_now, base);
  };
  wire::Sender before(kGateway, 77);
  reference(before, 50'000'000'000, 1);  // the gateway ran 50 s; the camera's clock reads 1 s
  control.poll(link, posix::ManualClock(1'000'000'000));
  ASSERT_TRUE(control.synchronised());
  EXPECT_EQ(control.to_system_time(1'000'000'000), 50'000'000'000u);

  // Rebooted: 3 s on its clock while the camera's reads 2 s.
  wire::Sender after(kGateway, 78);
  reference(after, 3'000'000'000, 2);
  reference(after, 3'010'000'000, 2);
  control.poll(link, posix::ManualClock(2'000'000'000));
  EXPECT_EQ(control.counters().gateway_restarts, 0u);
  EXPECT_EQ(control.counters().time_references, 1u) << "still the old time base";
  // A stray late message of yet another session does not count towards it.
  wire::Sender stray(kGateway, 79);
  reference(stray, 2'500'000'000, 3);
  reference(after, 3'020'000'000, 2);  // the count starts over at 1
  reference(after, 3'030'000'000, 2);
  control.poll(link, posix::ManualClock(2'030'000'000));
  EXPECT_EQ(control.counters().gateway_restarts, 0u);
  reference(after, 3'040'000'000, 2);  // third in a row: the old session is forgotten
  control.poll(link, posix::ManualClock(2'040'000'000));
  EXPECT_EQ(control.counters().gateway_restarts, 1u);
  EXPECT_FALSE(control.synchronised()) << "the old offset is not the new gateway's";
  EXPECT_EQ(control.to_system_time(2'040'000'000), 2'040'000'000u);
  wire::Sender earlier(kGateway, 80);  // a late message of a session before both: not taken
  reference(earlier, 60'000'000'000, 4);
  reference(after, 3'050'000'000, 2);  // taken as the new session's first
  control.poll(link, posix::ManualClock(2'050'000'000));
  EXPECT_EQ(control.counters().time_references, 2u);
  EXPECT_EQ(control.to_system_time(2'050'000'000), 3'050'000'000u);
  // The old session is retired: a late message of it, stamped later on the old clock (which the
  // receiver would otherwise take for yet another restart), is out of order.
  reference(before, 50'100'000'000, 1);
  control.poll(link, posix::ManualClock(2'060'000'000));
  EXPECT_EQ(control.counters().time_references, 2u);
  EXPECT_EQ(control.to_system_time(2'050'000'000), 3'050'000'000u);
}

// A gateway in a restart loop: the session the camera chose dies before it spoke again, and the
// next one gives the same evidence; the camera must not wait for the dead one for ever.
TEST(ControlLink, AGatewayThatRestartsAgainIsTakenToo) {
  FakeLink link;
  ControlLink control(kCamera, kGateway, 1472, 6);
  auto reference = [&](wire::Sender& gw, std::uint64_t gateway_now, std::uint32_t base) {
    queue_reference(link, gw, gateway_now, base);
  };
  wire::Sender first(kGateway, 77);
  reference(first, 50'000'000'000, 1);
  control.poll(link, posix::ManualClock(1'000'000'000));
  ASSERT_TRUE(control.synchronised());
  wire::Sender crashed(kGateway, 78);  // three references, then it dies
  for (int i = 0; i < 3; ++i)
    reference(crashed, 3'000'000'000 + static_cast<std::uint64_t>(i) * 10'000'000, 2);
  control.poll(link, posix::ManualClock(2'000'000'000));
  EXPECT_EQ(control.counters().gateway_restarts, 1u);
  wire::Sender next(kGateway, 79);
  for (int i = 0; i < 4; ++i)
    reference(next, 5'000'000'000 + static_cast<std::uint64_t>(i) * 10'000'000, 3);
  control.poll(link, posix::ManualClock(3'000'000'000));
  EXPECT_EQ(control.counters().gateway_restarts, 2u);
  ASSERT_TRUE(control.synchronised());
  EXPECT_EQ(control.to_system_time(3'000'000'000), 5'030'000'000u);
}

// A gateway that restarted normally (its clock went on): late or repeated messages of its old
// session look like that evidence too, but the current session is not silent, so it stays.
TEST(ControlLink, LateMessagesOfAnOldSessionDoNotRetireALiveGateway) {
  FakeLink link;
  ControlLink control(kCamera, kGateway, 1472, 6);
  auto reference = [&](wire::Sender& gw, std::uint64_t gateway_now, std::uint32_t base) {
    queue_reference(link, gw, gateway_now, base);
  };
  wire::Sender old_session(kGateway, 77);
  wire::Sender live(kGateway, 78);
  reference(live, 10'000'000'000, 2);
  control.poll(link, posix::ManualClock(1'000'000'000));
  ASSERT_TRUE(control.synchronised());
  for (int i = 0; i < 5; ++i) {  // a burst of the old session's, 10 ms apart
    reference(old_session, 9'000'000'000 + static_cast<std::uint64_t>(i) * 10'000'000, 1);
    control.poll(link,
                 posix::ManualClock(1'100'000'000 + static_cast<std::uint64_t>(i) * 10'000'000));
  }
  EXPECT_EQ(control.counters().gateway_restarts, 0u);
  reference(live, 10'200'000'000, 2);
  control.poll(link, posix::ManualClock(1'200'000'000));
  EXPECT_EQ(control.counters().time_references, 2u) << "the live session is still taken";
}

// Two references in one drain, the second sealed while the first was being read: each is dated
// when it was read, so neither bound exceeds the true offset. Dated by one reading before the
// drain, the second's bound would lie 10 ms above it, and the camera keeps the largest.
TEST(ControlLink, EachReferenceIsDatedWhenItWasRead) {
  constexpr std::uint64_t kTrue = 1'000'000'000;
  posix::ManualClock clock(5'000'000'000);
  SlowLink link(clock);
  ControlLink control(kCamera, kGateway, 1472, 6);
  wire::Sender gw(kGateway, 77);
  for (const std::uint64_t sealed_local : {5'000'000'000ull, 5'010'000'000ull}) {
    const std::uint64_t ref = sealed_local + kTrue;
    queue(link, gateway_datagrams(gw, wire::PayloadType::kTimeReference, kCamera, ref,
                                  [&](std::span<std::byte> out) {
                                    return wire::encode_time_reference({ref, 1, 0}, out);
                                  }));
  }
  control.poll(link, clock);
  ASSERT_EQ(control.counters().time_references, 2u);
  const std::uint64_t now = clock.now_ns();
  EXPECT_LE(control.to_system_time(now), now + kTrue);
  // Both were read 10 ms after they were sealed (less the drift allowance since: 2 us).
  const std::int64_t error = static_cast<std::int64_t>(control.to_system_time(now)) -
                             static_cast<std::int64_t>(now + kTrue);
  EXPECT_LE(error, -10'000'000);
  EXPECT_GE(error, -10'010'000);
}

TEST(ControlLink, GarbageNeverCrashes) {
  FakeLink link;
  ControlLink control(kCamera, kGateway, 1472, 6);
  std::uint32_t x = 12345;
  for (int i = 0; i < 500; ++i) {
    test::Bytes d(static_cast<std::size_t>(i % 200));
    for (auto& b : d) {
      x = x * 1664525u + 1013904223u;
      b = static_cast<std::byte>(x >> 24);
    }
    link.inbox.push_back(d);
  }
  for (int i = 0; i < 3; ++i)
    control.poll(link, posix::ManualClock(1000));
  EXPECT_FALSE(control.has_robot());
  EXPECT_EQ(control.wire_stats().datagrams, 500u);
  EXPECT_EQ(control.wire_faults(), 500u);
}

}  // namespace
}  // namespace vigil::firmware
