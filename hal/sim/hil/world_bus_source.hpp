#pragma once
// The sim frame source of a HIL run: a SimFrameSource whose robot is where vigil-robot-sim says
// it is. Before each capture it waits (on the clock) for the frame's capture time, reads the
// robot's true joint state from the world bus (the newest measured before that instant, so a
// lockstep run does not depend on whether the robot simulator stepped first: world_bus.hpp) and
// hands it to the simulator, so the rendered robot is the one the controller moved at that
// moment, not the scenario's trajectory. Until
// the robot simulator has written a state the scenario's trajectory is shown.
//
// The background frame (sequence 0) is waited for without the caller's timeout: start-up waits
// for the run's common scenario origin, however far ahead the runner put it. No heap per frame.
#include <cstdint>
#include <memory>

#include "hal/api/clock.hpp"
#include "hal/api/frame_source.hpp"
#include "hal/sim/hil/world_bus.hpp"
#include "hal/sim/sim_frame_source.hpp"

namespace vigil::hil {

struct BusSourceStats {
  std::uint64_t robot_states = 0;     // frames rendered with the bus's robot state
  std::uint64_t no_robot_state = 0;   // frames before the robot simulator wrote one
  std::uint64_t rejected_states = 0;  // states the simulator refused (limits, count)
};

class WorldBusSource final : public hal::FrameSource {
 public:
  // `inner`, `bus` and `clock` must outlive the source.
  WorldBusSource(sim::SimFrameSource& inner, const WorldBus& bus, hal::Clock& clock)
      : inner_(inner), bus_(bus), clock_(clock) {}

  const hal::SourceInfo& info() const override { return inner_.info(); }
  // Waits for the next frame's capture time (at most timeout_ns, except for sequence 0), sets
  // the robot from the bus, then captures. Status as SimFrameSource::dequeue. No heap.
  hal::CaptureResult dequeue(std::uint64_t timeout_ns) override;
  void enqueue(hal::Frame& frame) override { inner_.enqueue(frame); }
  hal::SourceStats stats() const override { return inner_.stats(); }
  std::string_view last_error() const override { return inner_.last_error(); }

  const BusSourceStats& bus_stats() const { return stats_; }

 private:
  sim::SimFrameSource& inner_;
  const WorldBus& bus_;
  hal::Clock& clock_;
  std::uint64_t next_ = 0;  // the sequence the inner source delivers next (or a later one)
  BusSourceStats stats_;
};

}  // namespace vigil::hil
