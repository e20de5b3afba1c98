// Issue 4's proof against the simulator's ground truth: the real camera firmware cycles (at the
// scenarios' mixed levels, both camera types) send over loopback UDP to the real Gateway, which
// completes, fuses, limits and sends over the controller link; in every cycle the distance it
// reports for the time the limit is sent never exceeds the true distance at that time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/gateway/service/gateway_workcell.hpp"

namespace vigil::gateway::test {
namespace {

const std::string kScenarios = std::string(VIGIL_SOURCE_DIR) + "/tests/gateway/service/scenarios/";

struct RunFigures {
  int cycles = 0;
  int with_distance = 0;
  int monitoring = 0;
  double worst_ratio = 0.0;  // reported / true, over cycles with a distance
  double min_truth = std::numeric_limits<double>::infinity();
  double min_reported = std::numeric_limits<double>::infinity();
  double mean_ratio = 0.0;
  int all_cameras_usable = 0;  // cycles in which every camera's occupancy was valid
};

RunFigures run(const std::string& name, double seconds) {
  GatewayWorkcell cell(kScenarios + name + ".yaml");
  RunFigures f;
  // The pre-roll of level-0 cameras (their empty-cell frames) comes first.
  const int steps = static_cast<int>(std::lround(
      (seconds + static_cast<double>(GatewayWorkcell::kStartNs - cell.now()) * 1e-9) / 0.01));
  double ratio_sum = 0.0;
  for (int i = 0; i < steps; ++i) {
    const CycleReport& r = cell.step();
    if (r.t_ns < GatewayWorkcell::kStartNs) continue;  // pre-roll: the cell is empty
    ++f.cycles;
    if (r.state == SafetyState::kMonitoring) ++f.monitoring;
    bool usable = true;
    for (const CameraCycleStatus& c : r.cameras)
      usable = usable && c.seen && c.occupancy_valid;
    if (usable) ++f.all_cameras_usable;
    if (!r.has_distance) continue;
    const double truth = cell.truth_at(r.t_ns);
    ++f.with_distance;
    f.min_truth = std::min(f.min_truth, truth);
    f.min_reported = std::min(f.min_reported, r.distance_at_send_m);
    EXPECT_LE(r.distance_at_send_m, truth + 1e-6)
        << name << " cycle " << r.cycle << " t=" << cell.scenario_time(r.t_ns) << " s";
    if (std::isfinite(truth) && truth > 0.0) {
      const double ratio = r.distance_at_send_m / truth;
      f.worst_ratio = std::max(f.worst_ratio, ratio);
      ratio_sum += ratio;
    }
  }
  if (f.with_distance > 0) f.mean_ratio = ratio_sum / f.with_distance;
  EXPECT_GT(cell.speed_limits_received(), static_cast<std::size_t>(steps / 2));
  std::printf(
      "%-16s cycles %d, with distance %d, monitoring %d; true min %.3f m, reported min %.3f m, "
      "reported/true worst %.3f mean %.3f; all cameras usable in %d\n",
      name.c_str(), f.cycles, f.with_distance, f.monitoring, f.min_truth, f.min_reported,
      f.worst_ratio, f.mean_ratio, f.all_cameras_usable);
  return f;
}

TEST(GatewayTruth, ObjectSeenByOneCameraOnly) {
  const RunFigures f = run("one_camera_only", 2.0);
  EXPECT_GT(f.with_distance, 100);
}

TEST(GatewayTruth, PersonBehindTheRobot) {
  const RunFigures f = run("behind_robot", 2.0);
  EXPECT_GT(f.with_distance, 100);
}

TEST(GatewayTruth, TwoObjects) {
  const RunFigures f = run("two_objects", 2.0);
  EXPECT_GT(f.with_distance, 100);
}

TEST(GatewayTruth, WalkingHuman) {
  const RunFigures f = run("walking_human", 2.5);
  EXPECT_GT(f.with_distance, 100);
}

TEST(GatewayTruth, LevelZeroCamerasLearnedAtTheGateway) {
  const RunFigures f = run("level0_walking", 2.0);
  EXPECT_GT(f.with_distance, 100);
  // Both level-0 cameras become usable once the gateway learned their backgrounds.
  EXPECT_GT(f.all_cameras_usable, 150);
}

}  // namespace
}  // namespace vigil::gateway::test
