// The simulator's real-time cycle (see robot_sim_loop.hpp).
#include "hal/sim/controller/robot_sim_loop.hpp"

namespace vigil::sim {

RobotSimLoop::RobotSimLoop(RobotController& controller, hal::CanTransport& link, hal::Clock& clock,
                           std::uint64_t cycle_ns, bool poll_only)
    : controller_(controller),
      link_(link),
      clock_(clock),
      cycle_ns_(cycle_ns),
      next_(clock.now_ns() + cycle_ns),
      poll_only_(poll_only) {}

CycleReport RobotSimLoop::run_cycle() {
  CycleReport report;
  for (std::uint64_t now = clock_.now_ns(); now < next_; now = clock_.now_ns()) {
    if (closed_ || report.link_error) {
      clock_.sleep_until(next_);
      break;
    }
    const int wait_ms = poll_only_ ? 0 : static_cast<int>((next_ - now + 999'999) / 1'000'000);
    ctl::CanFrame f;
    const hal::CanStatus s = link_.receive(f, wait_ms);
    if (s == hal::CanStatus::kOk) {
      controller_.on_frame(f, clock_.now_ns());
    } else if (s == hal::CanStatus::kWouldBlock) {
      // A clock that did not move while we waited is a manual one: jump to the deadline.
      if (clock_.now_ns() == now) clock_.sleep_until(next_);
    } else if (s == hal::CanStatus::kClosed) {
      closed_ = true;
      report.link_closed = true;
    } else {
      report.link_error = true;
    }
  }
  report.now_ns = clock_.now_ns();
  report.step = controller_.step(report.now_ns);
  for (const ctl::CanFrame& f : report.step.frames) {
    if (link_.send(f) != hal::CanStatus::kOk) ++report.send_failures;
  }
  next_ += cycle_ns_;
  if (next_ <= report.now_ns) {  // a cycle was missed: count it, keep the rhythm from now
    ++overruns_;
    next_ = report.now_ns + cycle_ns_;
  }
  return report;
}

}  // namespace vigil::sim
