// WorldBusSource (see world_bus_source.hpp).
#include "hal/sim/hil/world_bus_source.hpp"

#include <span>

namespace vigil::hil {

hal::CaptureResult WorldBusSource::dequeue(std::uint64_t timeout_ns) {
  if (next_ < inner_.frame_count()) {
    const std::uint64_t due = inner_.capture_ns(next_);
    const std::uint64_t now = clock_.now_ns();
    if (next_ == 0) {
      clock_.sleep_until(due);  // start-up: wait for the run's origin
    } else if (due > now) {
      if (due - now > timeout_ns) return inner_.dequeue(timeout_ns);  // times out as the source
      clock_.sleep_until(due);
    }
  }
  // The robot as it was before this instant: deterministic in lockstep whether or not the robot
  // simulator has already stepped at the same simulated time (world_bus.hpp).
  RobotSample s;
  if (bus_.read_robot_before(clock_.now_ns(), s)) {
    if (inner_.set_robot_joints(
            std::span<const double>(s.q.data(), static_cast<std::size_t>(s.dof)))) {
      ++stats_.robot_states;
    } else {
      ++stats_.rejected_states;
    }
  } else {
    ++stats_.no_robot_state;
  }
  const hal::CaptureResult r = inner_.dequeue(timeout_ns);
  if (r.status == hal::CaptureStatus::kOk && r.frame != nullptr) next_ = r.frame->sequence + 1;
  return r;
}

}  // namespace vigil::hil
