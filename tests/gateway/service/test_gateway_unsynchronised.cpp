// A camera stamps its captures on the gateway's time base only once it has a time reference
// (PROTOCOL.md 5.8); before that the stamp is its own clock, and the fusion could not grow the
// frame's pieces by their true age. Such frames carry frame flag bit 3: the real camera cycle
// sets it, and the real gateway holds protective stop (fault camera_unsynchronised, camera state
// unsynchronised) while a camera's newest frame is one, with no cycle in monitoring. A camera
// whose clock is far from the gateway's (another board, booted at another time) is told the time
// although none of its messages is accepted yet, and then runs normally.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "gateway/service/cycle_log.hpp"
#include "tests/gateway/service/gateway_workcell.hpp"

namespace vigil::gateway::test {
namespace {

const std::string kScenario =
    std::string(VIGIL_SOURCE_DIR) + "/tests/gateway/service/scenarios/walking_human.yaml";
constexpr std::size_t kCamera = 0;  // pmd1

// A camera's link on which the gateway's time references never arrive (lost on the network).
class ReferenceBlocker final : public hal::DatagramLink {
 public:
  explicit ReferenceBlocker(hal::DatagramLink& inner) : inner_(inner) {}
  hal::LinkResult send(std::span<const std::byte> d) override { return inner_.send(d); }
  hal::LinkResult receive(std::span<std::byte> buffer) override {
    for (;;) {
      const hal::LinkResult r = inner_.receive(buffer);
      if (!block || r.status != hal::LinkStatus::kOk || !is_reference(buffer.first(r.size)))
        return r;
      ++blocked;
    }
  }
  std::size_t max_datagram() const override { return inner_.max_datagram(); }
  const hal::LinkStats& stats() const override { return inner_.stats(); }
  std::string_view last_error() const override { return inner_.last_error(); }

  bool block = true;
  long blocked = 0;

 private:
  static bool is_reference(std::span<const std::byte> d) {
    wire::FragmentHeader h;
    return first_fragment_of(d, wire::PayloadType::kTimeReference, h);
  }
  hal::DatagramLink& inner_;
};

// A board whose clock reads `offset_ns` off the gateway's (another boot time): its time and its
// frames' capture stamps.
class BoardClock final : public hal::Clock {
 public:
  BoardClock(hal::Clock& inner, std::int64_t offset_ns) : inner_(inner), offset_(offset_ns) {}
  std::uint64_t now_ns() const override { return shifted(inner_.now_ns(), offset_); }
  void sleep_until(std::uint64_t t_ns) override { inner_.sleep_until(shifted(t_ns, -offset_)); }
  static std::uint64_t shifted(std::uint64_t t, std::int64_t by) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(t) + by);
  }

 private:
  hal::Clock& inner_;
  std::int64_t offset_;
};
class BoardSource final : public hal::FrameSource {
 public:
  BoardSource(hal::FrameSource& inner, std::int64_t offset_ns)
      : inner_(inner), offset_(offset_ns) {}
  const hal::SourceInfo& info() const override { return inner_.info(); }
  hal::CaptureResult dequeue(std::uint64_t timeout_ns) override {
    hal::CaptureResult r = inner_.dequeue(timeout_ns);
    if (r.frame != nullptr) r.frame->capture_ns = BoardClock::shifted(r.frame->capture_ns, offset_);
    return r;
  }
  void enqueue(hal::Frame& frame) override {
    frame.capture_ns = BoardClock::shifted(frame.capture_ns, -offset_);
    inner_.enqueue(frame);
  }
  hal::SourceStats stats() const override { return inner_.stats(); }
  std::string_view last_error() const override { return inner_.last_error(); }

 private:
  hal::FrameSource& inner_;
  std::int64_t offset_;
};

struct Stretch {
  int cycles = 0;
  int monitoring = 0;
  int unsynchronised_faults = 0;
  std::string state;  // the camera's state in the last cycle
};

Stretch run(GatewayWorkcell& cell, double seconds) {
  Stretch r;
  for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.01)); ++i) {
    const CycleReport& c = cell.step();
    ++r.cycles;
    if (c.state == SafetyState::kMonitoring) ++r.monitoring;
    if ((c.faults & fault::kCameraUnsynchronised) != 0) ++r.unsynchronised_faults;
    r.state = camera_state(c.cameras[kCamera]);
    if (c.has_distance && c.t_ns >= GatewayWorkcell::kStartNs) {
      EXPECT_LE(c.distance_at_send_m, cell.truth_at(c.t_ns) + 1e-6);
    }
  }
  std::printf("%.1f s: %d cycles, %d monitoring, %d with camera_unsynchronised; camera %s\n",
              seconds, r.cycles, r.monitoring, r.unsynchronised_faults, r.state.c_str());
  return r;
}

TEST(GatewayUnsynchronised, ACameraWithoutATimeReferenceStopsTheRobotUntilItHasOne) {
  GatewayWorkcell cell(kScenario);
  const Stretch before = run(cell, 1.0);
  EXPECT_GT(before.monitoring, 20);
  EXPECT_EQ(before.state, "ok");

  // Restarted (a new session starts unsynchronised), and no reference reaches it: every frame it
  // sends is stamped with its own clock.
  ReferenceBlocker blocker(cell.camera_link(kCamera));
  cell.restart_camera(kCamera, &blocker);
  (void)run(cell, 0.3);  // the last frame of the old session ages out
  const Stretch blind = run(cell, 0.6);
  EXPECT_GT(blocker.blocked, 30);
  EXPECT_EQ(blind.monitoring, 0);
  EXPECT_EQ(blind.unsynchronised_faults, blind.cycles);
  EXPECT_EQ(blind.state, "unsynchronised");
  char line[8192];
  const std::size_t n = format_cycle_json(cell.step(), line, 0);
  ASSERT_GT(n, 0u);
  EXPECT_NE(std::string(line, n).find("camera_unsynchronised"), std::string::npos) << line;
  EXPECT_NE(std::string(line, n).find("\"unsynchronised\""), std::string::npos) << line;

  // The references get through: its next frame is on the gateway's time base.
  blocker.block = false;
  const Stretch synced = run(cell, 0.8);
  EXPECT_GT(synced.monitoring, 20) << "recovery_s is 0 in this workcell";
  EXPECT_EQ(synced.state, "ok");
}

// The gateway accepts nothing stamped more than 1 s off its clock (the black channel's delay
// check), and a camera is pinned to its address by its first accepted message. A board booted at
// another time than the gateway stamps with its own clock until told the time, so before the
// gateway sent time references only to pinned cameras, neither ever happened: protective stop
// for good. A message valid but for its time now tells the gateway where to send the time.
TEST(GatewayUnsynchronised, ACameraWhoseClockIsFarFromTheGatewaysIsToldTheTime) {
  for (const std::int64_t offset : {std::int64_t{-50'000'000'000}, std::int64_t{50'000'000'000}}) {
    GatewayWorkcell cell(kScenario);
    EXPECT_GT(run(cell, 1.0).monitoring, 20);
    BoardClock clock(cell.clock(), offset);
    BoardSource source(cell.camera_source(kCamera), offset);
    std::string error;
    const auto link =
        hal::UdpLink::open({{127, 0, 0, 1}, 0}, {{127, 0, 0, 1}, cell.gateway_port()}, 1472, error);
    ASSERT_TRUE(link) << error;
    cell.restart_camera_on(kCamera, source, clock, *link);
    const Stretch after = run(cell, 1.0);
    EXPECT_EQ(after.state, "ok") << offset;
    EXPECT_GT(after.monitoring, 20) << offset;
    EXPECT_EQ(cell.gateway().intake().state(kCamera).peer.port, link->local_port()) << offset;
  }
}

}  // namespace
}  // namespace vigil::gateway::test
