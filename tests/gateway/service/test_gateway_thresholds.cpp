// A depth camera's foreground thresholds through the real service (PROTOCOL.md 5.9): the
// firmware sends them, the gateway completes the camera's level-3 frames with its blind layer;
// when the camera restarts (a new session) and its thresholds are lost on the network, the old
// session's are not used (the camera's frames get the safe state, kNoThresholds) until the
// repeat, at most a second later, brings them back. The reported distance never exceeds the
// truth meanwhile.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/gateway/service/gateway_workcell.hpp"

namespace vigil::gateway::test {
namespace {

TEST(GatewayThresholds, ARestartedCamerasLostThresholdsAreNotTakenFromItsOldSession) {
  GatewayWorkcell cell(std::string(VIGIL_SOURCE_DIR) +
                       "/tests/gateway/service/scenarios/walking_human.yaml");
  ASSERT_EQ(cell.scenario().cameras[0].level, 3);  // pmd1: the gateway completes A.b..B.a
  int refused = 0, usable = 0;
  auto run = [&](double seconds) {
    refused = usable = 0;
    for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.01)); ++i) {
      const CycleReport& r = cell.step();
      const CameraCycleStatus& pmd1 = r.cameras[0];
      if (pmd1.fresh && pmd1.error == completion::CompletionError::kNoThresholds) ++refused;
      if (pmd1.fresh && pmd1.occupancy_valid) ++usable;
      if (r.has_distance && r.t_ns >= GatewayWorkcell::kStartNs) {
        EXPECT_LE(r.distance_at_send_m, cell.truth_at(r.t_ns) + 1e-6)
            << "t=" << cell.scenario_time(r.t_ns);
      }
    }
  };
  run(1.0);
  EXPECT_GT(usable, 5);
  EXPECT_EQ(refused, 0);
  const std::uint8_t generation = cell.gateway().completer(0).thresholds_generation();
  ASSERT_NE(generation, 0);

  // Restart; the new session's thresholds (same generation: the camera did not relearn) lost.
  MessageDropper dropper(cell.camera_link(0), wire::PayloadType::kForegroundThresholds);
  cell.restart_camera(0, &dropper);
  run(0.5);
  EXPECT_GT(dropper.dropped, 0);
  EXPECT_EQ(usable, 0) << "frames of the new session without its thresholds";
  EXPECT_GT(refused, 3);
  EXPECT_EQ(cell.gateway().completer(0).thresholds_generation(), 0) << "the old ones dropped";

  // The network recovers: the once-a-second repeat brings them, frames complete again.
  dropper.drop = false;
  run(1.2);
  EXPECT_GT(usable, 3);
  EXPECT_EQ(cell.gateway().completer(0).thresholds_generation(), generation);
}

}  // namespace
}  // namespace vigil::gateway::test
