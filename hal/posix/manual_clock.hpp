#pragma once
// A clock that moves only when told: tests and lockstep simulation (the simulator's master
// advances time; a frame source "sleeping" until a frame's time jumps the clock there). Time
// never goes back, so timestamps stay ordered as with CLOCK_MONOTONIC. Safe to read and advance
// from several threads (an atomic counter).
#include <atomic>
#include <cstdint>

#include "hal/api/clock.hpp"

namespace vigil::posix {

class ManualClock final : public hal::Clock {
 public:
  explicit ManualClock(std::uint64_t start_ns = 0) : now_(start_ns) {}

  std::uint64_t now_ns() const override { return now_.load(std::memory_order_acquire); }
  // Jumps to t_ns when it is later than now; returns at once otherwise. Counted. O(1).
  void sleep_until(std::uint64_t t_ns) override;

  // Moves to t_ns. Throws std::invalid_argument when t_ns is earlier than now (time does not
  // go back).
  void set(std::uint64_t t_ns);
  // Moves forward by dt_ns (saturating at the largest time).
  void advance(std::uint64_t dt_ns);
  // sleep_until calls so far (tests check that pacing asked to wait).
  std::uint64_t sleeps() const { return sleeps_.load(std::memory_order_relaxed); }

 private:
  void raise_to(std::uint64_t t_ns);

  std::atomic<std::uint64_t> now_;
  std::atomic<std::uint64_t> sleeps_{0};
};

}  // namespace vigil::posix
