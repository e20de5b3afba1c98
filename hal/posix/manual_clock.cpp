#include "hal/posix/manual_clock.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace vigil::posix {

void ManualClock::raise_to(std::uint64_t t_ns) {
  // Monotonic maximum: a concurrent advance and sleep_until both end at the later time.
  std::uint64_t cur = now_.load(std::memory_order_relaxed);
  while (cur < t_ns && !now_.compare_exchange_weak(cur, t_ns, std::memory_order_release,
                                                   std::memory_order_relaxed)) {
  }
}

void ManualClock::sleep_until(std::uint64_t t_ns) {
  sleeps_.fetch_add(1, std::memory_order_relaxed);
  raise_to(t_ns);
}

void ManualClock::set(std::uint64_t t_ns) {
  const std::uint64_t cur = now_ns();
  if (t_ns < cur) {
    throw std::invalid_argument("ManualClock::set: " + std::to_string(t_ns) +
                                " ns is earlier than now (" + std::to_string(cur) +
                                " ns): time does not go back");
  }
  raise_to(t_ns);
}

void ManualClock::advance(std::uint64_t dt_ns) {
  std::uint64_t cur = now_.load(std::memory_order_relaxed);
  for (;;) {
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max();
    const std::uint64_t next = dt_ns > limit - cur ? limit : cur + dt_ns;
    if (now_.compare_exchange_weak(cur, next, std::memory_order_release,
                                   std::memory_order_relaxed)) {
      return;
    }
  }
}

}  // namespace vigil::posix
