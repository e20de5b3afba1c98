#pragma once
// RobotSimLoop: the real-time cycle of vigil-robot-sim around a RobotController: receive frames
// until the cycle's deadline (each checked with its arrival time on the clock), step, send.
// With a MonotonicClock it runs in real time; with a ManualClock (tests) a cycle with nothing
// to receive jumps the clock to the deadline, so whole runs are deterministic and fast. With
// poll_only (a lockstep clock, hal/posix/lockstep_clock.hpp) the link is never waited on: a
// wall-clock wait would hold simulated time; what arrived is read at the deadline.
// No heap per cycle. Not thread-safe.
#include <cstdint>

#include "hal/api/clock.hpp"
#include "hal/can/can_transport.hpp"
#include "hal/sim/controller/robot_controller.hpp"

namespace vigil::sim {

struct CycleReport {
  StepResult step;                  // what the controller did (frames already sent)
  std::uint64_t now_ns = 0;         // time of the step
  bool link_closed = false;         // the link was found closed during this cycle (reported once)
  bool link_error = false;          // a transport error; last_error() of the transport says what
  std::uint64_t send_failures = 0;  // frames of this step the transport did not take
};

class RobotSimLoop {
 public:
  // All must outlive the loop. The first deadline is clock.now_ns() + cycle_ns.
  RobotSimLoop(RobotController& controller, hal::CanTransport& link, hal::Clock& clock,
               std::uint64_t cycle_ns, bool poll_only = false);

  // One cycle: receive until the deadline, step at the clock's time, send the step's frames.
  // A deadline already passed (the process was late) is counted as an overrun and the rhythm
  // restarts from now. O(frames received), no heap.
  CycleReport run_cycle();

  std::uint64_t overruns() const { return overruns_; }
  bool link_closed() const { return closed_; }

 private:
  RobotController& controller_;
  hal::CanTransport& link_;
  hal::Clock& clock_;
  std::uint64_t cycle_ns_;
  std::uint64_t next_;
  std::uint64_t overruns_ = 0;
  bool closed_ = false;
  bool poll_only_ = false;
};

}  // namespace vigil::sim
