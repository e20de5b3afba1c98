// A camera stamps its captures on the gateway's time base only once it has a time reference
// (PROTOCOL.md 5.8); before that the stamp is its own clock, and the fusion could not grow the
// frame's pieces by their true age. Such frames carry frame flag bit 3: the real camera cycle
// sets it, and the real gateway holds protective stop (fault camera_unsynchronised, camera state
// unsynchronised) while a camera's newest frame is one, with no cycle in monitoring.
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
    std::span<const std::byte> slice;
    return wire::parse_fragment(d, h, slice) == wire::Error::kOk && h.index == 0 &&
           slice.size() > wire::msg_layout::kType &&
           std::to_integer<unsigned>(slice[wire::msg_layout::kType]) ==
               static_cast<unsigned>(wire::PayloadType::kTimeReference);
  }
  hal::DatagramLink& inner_;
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

}  // namespace
}  // namespace vigil::gateway::test
