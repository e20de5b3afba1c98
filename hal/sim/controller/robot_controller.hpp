#pragma once
// RobotController: the cycle logic of vigil-robot-sim, a simulated 6-axis robot controller on
// the controller link (shared/controller/CONTROLLER_LINK.md), without I/O or a clock: frames go
// in through on_frame(), one step() per cycle returns the frames to send. Time is passed in
// (now_ns), so tests drive it cycle by cycle.
//
// Behaviour:
// - It follows its program (JointTrajectory) at program time tau, advanced per cycle by
//   applied_override * cycle (a late cycle advances no more: lateness only slows it).
// - applied_override follows the target with bounded rates: down by at most decel_per_s * dt,
//   up by at most accel_per_s * dt per cycle (bounded deceleration, no jumps).
// - Target: the last accepted SpeedLimit's override while running; 0 otherwise.
// - Watchdog: no valid SpeedLimit accepted for more than watchdog_cycles cycles (missing,
//   corrupted, masqueraded, repeated, out of order, invalid: anything the E2E checks reject) ->
//   protective stop, reason LimitTimeout (nothing arrived) or LimitInvalid (frames arrived but
//   were rejected). A SpeedLimit with override 0 -> protective stop, reason LimitZero.
// - Back to running only after valid SpeedLimits in resume_cycles consecutive cycles (also at
//   start-up, mode Init, reason NoLimitYet).
// - Sends JointStateA+B every cycle, ControllerStatus every status_cycles and at once on a state
//   change, Heartbeat every heartbeat_cycles, ConfigResponse to each ConfigRequest.
// No heap after construction. Not thread-safe.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/sim/controller/joint_trajectory.hpp"
#include "shared/controller/controller_end.hpp"

namespace vigil::sim {

struct RobotSimConfig {
  std::uint64_t cycle_ns = 10'000'000;
  int watchdog_cycles = 3;   // > this many cycles without a valid limit: protective stop
  int resume_cycles = 5;     // consecutive cycles with valid limits before running again
  double decel_per_s = 5.0;  // override units per second (1 -> 0 in 0.2 s)
  double accel_per_s = 2.0;
  int status_cycles = 5;      // ControllerStatus period (50 ms at 10 ms)
  int heartbeat_cycles = 10;  // Heartbeat period (100 ms)
  std::uint8_t link_id = ctl::kDefaultLinkId;
  // Reported in ConfigResponse.
  ctl::RobotType robot = ctl::RobotType::kStaubliRx160;
  double stop_time_s = 0.35;
  double stop_distance_m = 0.40;
};

// What one step() did.
struct StepResult {
  std::span<const ctl::CanFrame> frames;  // to send, in order; valid until the next step()
  bool state_changed = false;             // mode or stop reason changed in this step
};

class RobotController {
 public:
  // Throws std::invalid_argument for a bad config (cycle 0, counts < 1, rates <= 0).
  RobotController(const RobotSimConfig& config, const JointTrajectory& trajectory,
                  std::uint64_t start_ns);

  // One frame from the link: checked (E2E) and, when valid, taken into account at the next
  // step(). O(1), no heap.
  void on_frame(const ctl::CanFrame& f, std::uint64_t now_ns);
  // One control cycle at now_ns. O(1) (plus the trajectory's O(log waypoints)), no heap.
  StepResult step(std::uint64_t now_ns);

  ctl::ControllerMode mode() const { return mode_; }
  ctl::StopReason stop_reason() const { return reason_; }
  ctl::WatchdogState watchdog() const { return watchdog_; }
  double applied_override() const { return applied_; }
  double target_override() const { return target_; }
  double program_time() const { return tau_; }
  const std::array<double, ctl::kJoints>& joints() const { return q_; }
  std::uint64_t cycles() const { return cycles_; }
  const ctl::ControllerReceiver& receiver() const { return rx_; }
  // Speed-limit frames rejected so far (all E2E faults) plus insertions.
  std::uint64_t limit_faults() const;
  const ctl::SpeedLimit& last_limit() const { return limit_; }

 private:
  void set_state(ctl::ControllerMode m, ctl::StopReason r, bool& changed);
  ctl::ControllerStatus status() const;

  RobotSimConfig config_;
  const JointTrajectory& trajectory_;
  ctl::ControllerReceiver rx_;
  ctl::ControllerTransmitter tx_;
  std::uint64_t start_ns_;

  ctl::ControllerMode mode_ = ctl::ControllerMode::kInit;
  ctl::StopReason reason_ = ctl::StopReason::kNoLimitYet;
  ctl::WatchdogState watchdog_ = ctl::WatchdogState::kWaiting;
  ctl::SpeedLimit limit_{};
  bool limit_this_cycle_ = false;  // a valid limit was accepted since the last step
  std::uint64_t rejected_at_last_step_ = 0;
  bool rejected_in_window_ = false;  // rejected limit frames since the last valid one
  int valid_streak_ = 0;
  bool config_requested_ = false;
  ctl::ConfigRequest request_{};
  double target_ = 0.0;
  double applied_ = 0.0;
  double tau_ = 0.0;
  std::array<double, ctl::kJoints> q_{};
  std::uint64_t cycles_ = 0;
  std::array<ctl::CanFrame, 8> out_{};
};

}  // namespace vigil::sim
