#include "shared/timing/steady_ns.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace vigil::timing {
namespace {

// Only lower bounds: a loaded host may take any time longer, never shorter.
TEST(SteadyNs, NeverGoesBackAndCountsASleep) {
  std::uint64_t last = steady_ns();
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t now = steady_ns();
    ASSERT_GE(now, last);
    last = now;
  }
  const std::uint64_t before = steady_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  EXPECT_GE(steady_ns() - before, 3'000'000u);
}

}  // namespace
}  // namespace vigil::timing
