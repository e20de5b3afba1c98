#pragma once
// The HAL clock of a Linux board: CLOCK_MONOTONIC (never jumps with wall-clock changes, so
// capture timestamps and pacing deadlines stay ordered). sleep_until is an absolute
// clock_nanosleep, resumed after signals, so a deadline never drifts by the time a signal
// handler took.
#include <cstdint>

#include "hal/api/clock.hpp"

namespace vigil::posix {

class MonotonicClock final : public hal::Clock {
 public:
  // clock_gettime(CLOCK_MONOTONIC) in nanoseconds. O(1) (vDSO), no heap.
  std::uint64_t now_ns() const override;
  // Returns at or after t_ns (at once when t_ns has passed): clock_nanosleep(TIMER_ABSTIME),
  // repeated on EINTR. No heap. A t_ns beyond the clock's range (about 292 years) sleeps
  // until the largest representable time.
  void sleep_until(std::uint64_t t_ns) override;
};

}  // namespace vigil::posix
