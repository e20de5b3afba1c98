#include "hal/posix/monotonic_clock.hpp"

#include <time.h>

#include <cerrno>
#include <limits>

namespace vigil::posix {
namespace {

constexpr std::uint64_t kNsPerS = 1'000'000'000;

timespec to_timespec(std::uint64_t ns) {
  // time_t is signed: clamp instead of wrapping to a time in the past.
  constexpr std::uint64_t kMaxS = static_cast<std::uint64_t>(std::numeric_limits<time_t>::max());
  timespec ts{};
  const std::uint64_t s = ns / kNsPerS;
  ts.tv_sec = static_cast<time_t>(s > kMaxS ? kMaxS : s);
  ts.tv_nsec = static_cast<long>(ns % kNsPerS);
  return ts;
}

}  // namespace

std::uint64_t MonotonicClock::now_ns() const {
  timespec ts{};
  // CLOCK_MONOTONIC cannot fail on Linux with a valid pointer.
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * kNsPerS + static_cast<std::uint64_t>(ts.tv_nsec);
}

void MonotonicClock::sleep_until(std::uint64_t t_ns) {
  const timespec deadline = to_timespec(t_ns);
  // Absolute deadline: a signal interrupting the sleep resumes it towards the same instant.
  // clock_nanosleep returns the error number instead of setting errno.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

}  // namespace vigil::posix
