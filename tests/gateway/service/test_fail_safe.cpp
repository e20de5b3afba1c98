// The fail-safe state machine: any fault stops in the same cycle; recovery needs recovery_s of
// uninterrupted valid inputs; reasons are latched for the status.
#include "gateway/service/fail_safe.hpp"

#include <gtest/gtest.h>

namespace vigil::gateway {
namespace {

constexpr std::uint64_t kMs = 1'000'000;

TEST(FailSafe, StartsStoppedAndRecoversOnlyAfterTheRecoveryTime) {
  FailSafe f(100 * kMs);
  EXPECT_EQ(f.state(), SafetyState::kProtectiveStop);
  EXPECT_EQ(f.update(fault::kStartup, 0), SafetyState::kProtectiveStop);
  EXPECT_EQ(f.update(0, 10 * kMs), SafetyState::kRecovering);
  EXPECT_EQ(f.update(0, 109 * kMs), SafetyState::kRecovering);
  EXPECT_EQ(f.update(0, 110 * kMs), SafetyState::kMonitoring);
  EXPECT_EQ(f.update(0, 120 * kMs), SafetyState::kMonitoring);
}

TEST(FailSafe, AnyFaultStopsInTheSameCycleAndRestartsTheClock) {
  FailSafe f(100 * kMs);
  f.update(0, 0);
  f.update(0, 100 * kMs);
  ASSERT_EQ(f.state(), SafetyState::kMonitoring);
  for (int i = 0; i < fault::kCount; ++i) {
    const std::uint32_t one = 1u << i;
    EXPECT_EQ(f.update(one, 200 * kMs), SafetyState::kProtectiveStop) << fault_names(one);
    EXPECT_EQ(f.update(0, 210 * kMs), SafetyState::kRecovering);
    // A fault during recovery restarts it.
    EXPECT_EQ(f.update(one, 250 * kMs), SafetyState::kProtectiveStop);
    EXPECT_EQ(f.update(0, 260 * kMs), SafetyState::kRecovering);
    EXPECT_EQ(f.update(0, 359 * kMs), SafetyState::kRecovering);
    EXPECT_EQ(f.update(0, 360 * kMs), SafetyState::kMonitoring);
  }
}

TEST(FailSafe, LatchesTheReasonsOfTheCurrentStop) {
  FailSafe f(0);
  f.update(0, 0);
  ASSERT_EQ(f.state(), SafetyState::kMonitoring);
  const std::uint64_t stops = f.stops();
  f.update(fault::kCameraSilent, 1);
  f.update(fault::kControllerLost, 2);
  EXPECT_EQ(f.latched(), fault::kCameraSilent | fault::kControllerLost);
  EXPECT_EQ(f.active(), fault::kControllerLost);
  EXPECT_EQ(f.stops(), stops + 1);
  f.update(0, 3);
  f.update(fault::kOverrun, 4);
  EXPECT_EQ(f.latched(), fault::kOverrun);
  EXPECT_EQ(fault_names(fault::kCameraSilent | fault::kControllerLost),
            "camera_silent+controller_lost");
  EXPECT_EQ(fault_names(1u << 20), "unknown");
}

}  // namespace
}  // namespace vigil::gateway
