// The workcell a camera runs (PROTOCOL.md 5.5.1) and its calibration (5.5.2) are checked on the
// wire, not only in the gateway's copy of its file: the real camera cycles send their digests in
// every status. A camera that restarts with another cell's or calibration's digest, with none, or
// whose new session's statuses do not arrive (its old session's status says nothing about the
// file it runs now) holds the gateway in protective stop (fault camera_workcell or
// camera_calibration) from its new session's first frame on, until a status of that session
// shows the gateway's own.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "gateway/service/cycle_log.hpp"
#include "shared/camera/calibration_digest.hpp"
#include "tests/gateway/service/gateway_workcell.hpp"

namespace vigil::gateway::test {
namespace {

const std::string kScenario =
    std::string(VIGIL_SOURCE_DIR) + "/tests/gateway/service/scenarios/walking_human.yaml";
constexpr std::size_t kCamera = 1;  // pmd2 (level 5, 10 fps)

struct Stretch {
  int cycles = 0;
  int monitoring = 0;
  // From the first cycle that used a frame of the camera's new session (after a restart).
  int after_new_frame = 0;
  int monitoring_after_new_frame = 0;
  int workcell_faults_after_new_frame = 0;
  std::string state;  // the camera's state in the last cycle
};

// `restarted`: the stretch begins with a restart of kCamera, so its first fresh frame is the new
// session's.
Stretch run(GatewayWorkcell& cell, double seconds, bool restarted) {
  Stretch r;
  bool new_frame = false;
  for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.01)); ++i) {
    const CycleReport& c = cell.step();
    ++r.cycles;
    const bool monitoring = c.state == SafetyState::kMonitoring;
    if (monitoring) ++r.monitoring;
    new_frame = new_frame || (restarted && c.cameras[kCamera].fresh);
    if (new_frame) {
      ++r.after_new_frame;
      if (monitoring) ++r.monitoring_after_new_frame;
      if ((c.faults & fault::kCameraWorkcell) != 0) ++r.workcell_faults_after_new_frame;
    }
    r.state = camera_state(c.cameras[kCamera]);
    if (c.has_distance && c.t_ns >= GatewayWorkcell::kStartNs) {
      EXPECT_LE(c.distance_at_send_m, cell.truth_at(c.t_ns) + 1e-6);
    }
  }
  std::printf(
      "%.1f s: %d cycles, %d monitoring; %d after the new session's first frame, %d of "
      "them monitoring; camera %s\n",
      seconds, r.cycles, r.monitoring, r.after_new_frame, r.monitoring_after_new_frame,
      r.state.c_str());
  return r;
}

// Each test stays within the scenario's 3 s.
TEST(GatewayWorkcellDigest, ACameraRunningAnotherWorkcellStopsTheRobotUntilItRunsThisOne) {
  GatewayWorkcell cell(kScenario);
  const std::uint32_t own = cell.gateway().config().workcell_digest;
  ASSERT_NE(own, 0u);

  const Stretch same = run(cell, 1.0, false);
  EXPECT_GT(same.monitoring, 20) << "every camera runs the gateway's cell";
  EXPECT_EQ(same.state, "ok");

  cell.restart_camera(kCamera, nullptr, own ^ 0x00010000u);
  const Stretch other = run(cell, 0.6, true);
  ASSERT_GT(other.after_new_frame, 30);
  EXPECT_EQ(other.monitoring_after_new_frame, 0);
  EXPECT_EQ(other.workcell_faults_after_new_frame, other.after_new_frame);
  EXPECT_EQ(other.state, "other_workcell");
  char line[8192];
  const std::size_t n = format_cycle_json(cell.step(), line, 0);
  ASSERT_GT(n, 0u);
  EXPECT_NE(std::string(line, n).find("camera_workcell"), std::string::npos) << line;

  cell.restart_camera(kCamera, nullptr, own);
  const Stretch back = run(cell, 0.8, true);
  EXPECT_GT(back.monitoring_after_new_frame, 20) << "recovery_s is 0 in this workcell";
  EXPECT_EQ(back.state, "ok");
}

// The board's calibration (PROTOCOL.md 5.5.2) is checked the same way: a board flashed with
// another camera's file places its pieces where the gateway's copy does not expect them.
TEST(GatewayWorkcellDigest, ACameraWithAnotherCalibrationStopsTheRobotUntilItHasThisOne) {
  GatewayWorkcell cell(kScenario);
  const std::uint32_t own =
      cam::calibration_digest(cell.gateway().config().cameras[kCamera].file.model);
  EXPECT_GT(run(cell, 1.0, false).monitoring, 20);

  cell.restart_camera(kCamera, nullptr, std::nullopt, own ^ 0x00000100u);
  const Stretch other = run(cell, 0.6, true);
  ASSERT_GT(other.after_new_frame, 30);
  EXPECT_EQ(other.monitoring_after_new_frame, 0);
  EXPECT_EQ(other.workcell_faults_after_new_frame, 0);
  EXPECT_EQ(other.state, "other_calibration");
  char line[8192];
  const std::size_t n = format_cycle_json(cell.step(), line, 0);
  ASSERT_GT(n, 0u);
  EXPECT_NE(std::string(line, n).find("camera_calibration"), std::string::npos) << line;

  // Older firmware without the calibration digest is not known to run this calibration.
  cell.restart_camera(kCamera, nullptr, std::nullopt, 0u);
  const Stretch none = run(cell, 0.4, true);
  ASSERT_GT(none.after_new_frame, 20);
  EXPECT_EQ(none.monitoring_after_new_frame, 0);
  EXPECT_EQ(none.state, "unverified");

  cell.restart_camera(kCamera, nullptr, std::nullopt, own);
  const Stretch back = run(cell, 0.8, true);
  EXPECT_GT(back.monitoring_after_new_frame, 20);
  EXPECT_EQ(back.state, "ok");
}

TEST(GatewayWorkcellDigest, OnlyAStatusOfTheCamerasCurrentSessionCounts) {
  GatewayWorkcell cell(kScenario);
  const std::uint32_t own = cell.gateway().config().workcell_digest;
  EXPECT_GT(run(cell, 1.0, false).monitoring, 20);

  // Restarted on the same cell, but its statuses are lost: the last status the gateway holds is
  // the old session's, which does not vouch for the new one.
  MessageDropper statuses(cell.camera_link(kCamera), wire::PayloadType::kCameraStatus);
  cell.restart_camera(kCamera, &statuses, own);
  const Stretch lost = run(cell, 0.5, true);
  EXPECT_GT(statuses.dropped, 3);
  ASSERT_GT(lost.after_new_frame, 30);
  EXPECT_EQ(lost.monitoring_after_new_frame, 0);
  EXPECT_EQ(lost.workcell_faults_after_new_frame, lost.after_new_frame);
  EXPECT_EQ(lost.state, "unverified");

  // Its statuses get through again: monitoring.
  statuses.drop = false;
  const Stretch through = run(cell, 0.6, false);
  EXPECT_GT(through.monitoring, 20);
  EXPECT_EQ(through.state, "ok");

  // A camera that sends no digest (older firmware) is not known to run this cell either.
  cell.restart_camera(kCamera, nullptr, 0u);
  const Stretch none = run(cell, 0.4, true);
  ASSERT_GT(none.after_new_frame, 20);
  EXPECT_EQ(none.monitoring_after_new_frame, 0);
  EXPECT_EQ(none.state, "unverified");
}

}  // namespace
}  // namespace vigil::gateway::test
