// Clocks: MonotonicClock is monotonic and its sleep_until returns at or after the deadline, also
// when signals interrupt the sleep (EINTR); ManualClock moves only when told, never backwards,
// and saturates instead of wrapping.
// No upper bounds on elapsed time are asserted (the machine is shared and noisy).
#include <signal.h>
#include <sys/time.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "hal/posix/manual_clock.hpp"
#include "hal/posix/monotonic_clock.hpp"

namespace vigil::posix {
namespace {

std::atomic<int> g_signals{0};
void count_signal(int) {
  g_signals.fetch_add(1);
}

TEST(MonotonicClock, NeverGoesBack) {
  MonotonicClock clock;
  std::uint64_t previous = clock.now_ns();
  EXPECT_GT(previous, 0u);
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t t = clock.now_ns();
    ASSERT_GE(t, previous);
    previous = t;
  }
}

TEST(MonotonicClock, SleepUntilReturnsAtOrAfterTheDeadline) {
  MonotonicClock clock;
  const std::uint64_t deadline = clock.now_ns() + 20'000'000;  // 20 ms
  clock.sleep_until(deadline);
  EXPECT_GE(clock.now_ns(), deadline);
}

TEST(MonotonicClock, SleepUntilThePastReturns) {
  MonotonicClock clock;
  clock.sleep_until(0);
  clock.sleep_until(clock.now_ns() - 1'000'000);
  SUCCEED();
}

TEST(MonotonicClock, SleepIsResumedAfterSignals) {
  // A 5 ms interval timer and a handler without SA_RESTART: every SIGALRM interrupts
  // clock_nanosleep with EINTR. (A timer, not a second thread: threads hang under the
  // qemu-user that runs the aarch64 tests here.)
  struct sigaction sa {};
  sa.sa_handler = count_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  struct sigaction old {};
  ASSERT_EQ(sigaction(SIGALRM, &sa, &old), 0);
  g_signals = 0;
  MonotonicClock clock;
  const std::uint64_t deadline = clock.now_ns() + 200'000'000;  // 200 ms
  itimerval every_5ms{{0, 5000}, {0, 5000}};
  ASSERT_EQ(setitimer(ITIMER_REAL, &every_5ms, nullptr), 0);
  clock.sleep_until(deadline);
  const std::uint64_t woke = clock.now_ns();
  const itimerval off{};
  setitimer(ITIMER_REAL, &off, nullptr);
  sigaction(SIGALRM, &old, nullptr);
  EXPECT_GE(woke, deadline);       // EINTR did not end the sleep early
  EXPECT_GT(g_signals.load(), 0);  // it was interrupted
}

TEST(ManualClock, SleepUntilJumpsForwardOnly) {
  ManualClock clock(1000);
  EXPECT_EQ(clock.now_ns(), 1000u);
  clock.sleep_until(5000);
  EXPECT_EQ(clock.now_ns(), 5000u);
  clock.sleep_until(3000);  // passed: returns at once, time stays
  EXPECT_EQ(clock.now_ns(), 5000u);
  EXPECT_EQ(clock.sleeps(), 2u);
}

TEST(ManualClock, SetAndAdvance) {
  ManualClock clock;
  clock.advance(250);
  EXPECT_EQ(clock.now_ns(), 250u);
  clock.set(1'000'000);
  EXPECT_EQ(clock.now_ns(), 1'000'000u);
  clock.set(1'000'000);  // same time: fine
  EXPECT_THROW(clock.set(999'999), std::invalid_argument);
  EXPECT_EQ(clock.now_ns(), 1'000'000u);
  clock.advance(std::numeric_limits<std::uint64_t>::max());  // saturates
  EXPECT_EQ(clock.now_ns(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(clock.sleeps(), 0u);
}

}  // namespace
}  // namespace vigil::posix
