#pragma once
// Clock: the time base of capture timestamps and pacing (CLOCK_MONOTONIC on Linux; a manual
// clock in tests and in lockstep simulation).
#include <cstdint>

namespace vigil::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t now_ns() const = 0;
  // Returns at or after t_ns (at once when t_ns has passed). A manual clock jumps to t_ns.
  virtual void sleep_until(std::uint64_t t_ns) = 0;
};

}  // namespace vigil::hal
