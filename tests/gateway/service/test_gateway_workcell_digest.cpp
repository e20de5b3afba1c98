// The workcell a camera runs is checked on the wire (PROTOCOL.md 5.5.1), not only in the
// gateway's copy of its file: the real camera cycles send their digest in every status, and a
// camera that restarts with another cell's digest, or with none, holds the gateway in protective
// stop (fault camera_workcell) from its first status on, until it runs the gateway's cell again.
#include <gtest/gtest.h>

#include <string>

#include "gateway/service/cycle_log.hpp"
#include "tests/gateway/service/gateway_workcell.hpp"

namespace vigil::gateway::test {
namespace {

struct Stretch {
  int cycles = 0;
  int monitoring = 0;
  int workcell_faults = 0;
  int first_fault = -1;  // cycle index (from the run's start) of the first camera_workcell fault
  int stopped_after_fault = 0;  // cycles not in monitoring from the first fault on
  std::string camera1_state;
};

Stretch run(GatewayWorkcell& cell, double seconds) {
  Stretch r;
  for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.01)); ++i) {
    const CycleReport& c = cell.step();
    ++r.cycles;
    if (c.state == SafetyState::kMonitoring) ++r.monitoring;
    if ((c.faults & fault::kCameraWorkcell) != 0) {
      ++r.workcell_faults;
      if (r.first_fault < 0) r.first_fault = i;
    }
    if (r.first_fault >= 0 && c.state != SafetyState::kMonitoring) ++r.stopped_after_fault;
    r.camera1_state = camera_state(c.cameras[1]);
    if (c.has_distance && c.t_ns >= GatewayWorkcell::kStartNs) {
      EXPECT_LE(c.distance_at_send_m, cell.truth_at(c.t_ns) + 1e-6);
    }
  }
  return r;
}

TEST(GatewayWorkcellDigest, ACameraRunningAnotherWorkcellStopsTheRobotUntilItRunsThisOne) {
  // 3 s of scenario: 1 s + 0.6 s + 0.4 s + 0.7 s and two single cycles fit.
  GatewayWorkcell cell(std::string(VIGIL_SOURCE_DIR) +
                       "/tests/gateway/service/scenarios/walking_human.yaml");
  const std::uint32_t own = cell.gateway().config().workcell_digest;
  ASSERT_NE(own, 0u);
  const double frame_period_s = 1.0 / cell.gateway().config().cameras[1].file.model.fps;

  // Every camera runs the gateway's cell: after start-up the gateway monitors.
  const Stretch same = run(cell, 1.0);
  EXPECT_GT(same.monitoring, 20);
  EXPECT_EQ(same.camera1_state, "ok");

  // Camera 1 restarts on another cell's file: from its first status on, protective stop.
  cell.restart_camera(1, nullptr, own ^ 0x00010000u);
  const Stretch other = run(cell, 0.6);
  ASSERT_GE(other.first_fault, 0) << "no camera_workcell fault";
  EXPECT_LE(other.first_fault, static_cast<int>(std::ceil(frame_period_s / 0.01)) + 2)
      << "the first status after the restart comes with the camera's next frame";
  EXPECT_EQ(other.workcell_faults, other.cycles - other.first_fault) << "it stays";
  EXPECT_EQ(other.stopped_after_fault, other.cycles - other.first_fault);
  EXPECT_EQ(other.camera1_state, "other_workcell");
  char line[8192];
  const std::size_t n = format_cycle_json(cell.step(), line, 0);
  ASSERT_GT(n, 0u);
  EXPECT_NE(std::string(line, n).find("camera_workcell"), std::string::npos) << line;

  // A camera that sends no digest (older firmware) is not known to run this cell either.
  cell.restart_camera(1, nullptr, 0u);
  const Stretch none = run(cell, 0.4);
  EXPECT_EQ(none.monitoring, 0);
  EXPECT_EQ(none.camera1_state, "unverified");

  // Back on the gateway's cell: monitoring again (recovery_s is 0 in this workcell).
  cell.restart_camera(1, nullptr, own);
  const Stretch back = run(cell, 0.7);
  EXPECT_GT(back.monitoring, 20);
  EXPECT_EQ(back.camera1_state, "ok");
}

}  // namespace
}  // namespace vigil::gateway::test
