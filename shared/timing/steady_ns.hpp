#pragma once
// The steady clock in nanoseconds, for measuring how long a step took (stage, cycle and step
// timings). Not the HAL's clock: that one may be a lockstep or manual clock, which stands still
// while a step runs, so durations measured on it read 0.
#include <chrono>
#include <cstdint>

namespace vigil::timing {

inline std::uint64_t steady_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace vigil::timing
