// WorldBusSource (hal/sim/hil/world_bus_source.hpp): the simulated camera renders the robot the
// world bus holds at capture (what vigil-robot-sim wrote), not the scenario's trajectory; waits
// for each frame's capture time on the clock; refuses impossible joint states visibly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "hal/posix/manual_clock.hpp"
#include "hal/sim/hil/world_bus.hpp"
#include "hal/sim/hil/world_bus_source.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/sim_frame_source.hpp"
#include "hal/sim/world.hpp"

namespace vigil::hil {
namespace {

TEST(WorldBusSource, RendersTheRobotOfTheBusAtCapture) {
  sim::World world(sim::load_scenario(std::filesystem::path(VIGIL_SOURCE_DIR) /
                                      "tests/hal/sim/hil/scenarios/approach.yaml"));
  const std::uint64_t origin = 2'000'000'000;
  posix::ManualClock clock(1'000'000'000);
  sim::SimSourceOptions so;
  so.start_ns = origin;
  so.max_frames = 4;
  sim::SimFrameSource inner(world, "pmd1", clock, so);
  const std::string path = testing::TempDir() + "/bus_source" + std::to_string(getpid());
  std::string error;
  auto bus = WorldBus::create(path, 6, origin, error);
  ASSERT_NE(bus, nullptr) << error;
  WorldBusSource source(inner, *bus, clock);

  // Nothing written yet: the trajectory, and the first frame waits for the origin.
  hal::CaptureResult r = source.dequeue(1'000'000);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(r.frame->sequence, 0u);
  EXPECT_EQ(clock.now_ns(), origin);
  EXPECT_FALSE(world.joint_state_overridden());
  EXPECT_EQ(source.bus_stats().no_robot_state, 1u);
  source.enqueue(*r.frame);

  // The robot simulator moved the arm: frame 1 shows it there (the world's truth too).
  const std::array<double, 6> q{0.7, 0.4, 1.1, 0.2, 0.5, -0.3};
  ASSERT_TRUE(bus->write_robot(origin + 50'000'000, q));
  r = source.dequeue(200'000'000);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(r.frame->sequence, 1u);
  EXPECT_EQ(clock.now_ns(), origin + 100'000'000);  // waited for its capture time (10 fps)
  ASSERT_TRUE(world.joint_state_overridden());
  for (std::size_t i = 0; i < q.size(); ++i)
    EXPECT_EQ(world.joint_state()[i], q[i]);
  EXPECT_EQ(source.bus_stats().robot_states, 1u);
  source.enqueue(*r.frame);

  // A frame due later than the timeout: a timeout, as from the simulator itself.
  r = source.dequeue(1'000'000);
  EXPECT_EQ(r.status, hal::CaptureStatus::kTimeout);

  // A state beyond a joint limit is refused (counted), the last good one stays.
  const std::array<double, 6> bad{10.0, 0.4, 1.1, 0.2, 0.5, -0.3};
  ASSERT_TRUE(bus->write_robot(origin + 150'000'000, bad));
  r = source.dequeue(200'000'000);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(source.bus_stats().rejected_states, 1u);
  EXPECT_EQ(world.joint_state()[0], q[0]);
  source.enqueue(*r.frame);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace vigil::hil
