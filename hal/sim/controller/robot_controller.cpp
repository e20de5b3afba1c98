// The simulated controller's cycle (see robot_controller.hpp).
#include "hal/sim/controller/robot_controller.hpp"

#include <algorithm>
#include <stdexcept>

namespace vigil::sim {
namespace {

ctl::ControllerRxConfig rx_config(const RobotSimConfig& c) {
  ctl::ControllerRxConfig r;
  r.link_id = c.link_id;
  r.speed_limit_timeout_ns = c.cycle_ns * static_cast<std::uint64_t>(c.watchdog_cycles);
  return r;
}

const RobotSimConfig& checked(const RobotSimConfig& c) {
  if (c.cycle_ns == 0) throw std::invalid_argument("robot sim: cycle must be > 0");
  if (c.watchdog_cycles < 1 || c.resume_cycles < 1 || c.status_cycles < 1 ||
      c.heartbeat_cycles < 1) {
    throw std::invalid_argument("robot sim: cycle counts must be >= 1");
  }
  if (!(c.decel_per_s > 0.0) || !(c.accel_per_s > 0.0)) {
    throw std::invalid_argument("robot sim: override rates must be > 0");
  }
  return c;
}

}  // namespace

RobotController::RobotController(const RobotSimConfig& config, const JointTrajectory& trajectory,
                                 std::uint64_t start_ns)
    : config_(checked(config)),
      trajectory_(trajectory),
      rx_(rx_config(config), start_ns),
      tx_(config.link_id),
      start_ns_(start_ns),
      q_(trajectory.at(0.0)) {}

std::uint64_t RobotController::limit_faults() const {
  return rx_.stats(ctl::MessageId::kSpeedLimit).rejected() + rx_.insertions();
}

void RobotController::on_frame(const ctl::CanFrame& f, std::uint64_t now_ns) {
  const ctl::ControllerRx r = rx_.receive(f, now_ns);
  if (r.kind == ctl::ControllerRx::Kind::kSpeedLimit) {
    limit_ = r.speed_limit;
    limit_this_cycle_ = true;
    rejected_in_window_ = false;
    ++valid_streak_;
  } else if (r.kind == ctl::ControllerRx::Kind::kConfigRequest) {
    config_requested_ = true;
    request_ = r.config_request;
  } else if (!f.extended && f.id == ctl::can_id(ctl::MessageId::kSpeedLimit)) {
    rejected_in_window_ = true;  // a speed limit came but could not be trusted
    valid_streak_ = 0;
  }
}

void RobotController::set_state(ctl::ControllerMode m, ctl::StopReason r, bool& changed) {
  if (m != mode_ || r != reason_) changed = true;
  mode_ = m;
  reason_ = r;
}

ctl::ControllerStatus RobotController::status() const {
  ctl::ControllerStatus s;
  s.mode = mode_;
  s.stop_reason = reason_;
  s.watchdog = watchdog_;
  s.limit_faults = static_cast<std::uint8_t>(std::min<std::uint64_t>(limit_faults(), 255));
  s.applied_override = applied_;
  return s;
}

StepResult RobotController::step(std::uint64_t now_ns) {
  using ctl::ControllerMode;
  using ctl::StopReason;
  bool changed = false;
  ++cycles_;
  const bool timed_out = rx_.poll(now_ns);
  const bool ever_valid = rx_.speed_limit_checker().stats().accepted > 0;
  if (timed_out) {
    valid_streak_ = 0;
    watchdog_ = ever_valid ? ctl::WatchdogState::kExpired : ctl::WatchdogState::kWaiting;
    const StopReason why = rejected_in_window_ ? StopReason::kLimitInvalid
                           : ever_valid        ? StopReason::kLimitTimeout
                                               : StopReason::kNoLimitYet;
    set_state(
        mode_ == ControllerMode::kInit ? ControllerMode::kInit : ControllerMode::kProtectiveStop,
        why, changed);
  } else if (limit_this_cycle_) {
    watchdog_ = ctl::WatchdogState::kOk;
    const bool zero = !(limit_.override_fraction > 0.0);
    const bool link_was_healthy =
        mode_ == ControllerMode::kRunning ||
        (mode_ == ControllerMode::kProtectiveStop && reason_ == StopReason::kLimitZero);
    if (link_was_healthy || valid_streak_ >= config_.resume_cycles) {
      if (zero) {
        set_state(ControllerMode::kProtectiveStop, StopReason::kLimitZero, changed);
      } else {
        set_state(ControllerMode::kRunning, StopReason::kNone, changed);
      }
    }
  }
  limit_this_cycle_ = false;

  target_ = mode_ == ControllerMode::kRunning ? limit_.override_fraction : 0.0;
  const double dt = static_cast<double>(config_.cycle_ns) * 1e-9;
  if (target_ < applied_) {
    applied_ = std::max(target_, applied_ - config_.decel_per_s * dt);
  } else {
    applied_ = std::min(target_, applied_ + config_.accel_per_s * dt);
  }
  tau_ += applied_ * dt;
  q_ = trajectory_.at(tau_);

  std::size_t n = 0;
  ctl::JointState js;
  js.q = q_;
  const auto joint = tx_.joint_state(js);
  out_[n++] = joint[0];
  out_[n++] = joint[1];
  if (changed || cycles_ % static_cast<std::uint64_t>(config_.status_cycles) == 0) {
    out_[n++] = tx_.status(status());
  }
  if (cycles_ % static_cast<std::uint64_t>(config_.heartbeat_cycles) == 0) {
    ctl::Heartbeat h;
    h.state = mode_ == ControllerMode::kRunning ? ctl::NodeState::kOperational
              : mode_ == ControllerMode::kInit  ? ctl::NodeState::kBoot
                                                : ctl::NodeState::kStopped;
    h.uptime_ms = static_cast<std::uint32_t>((now_ns - std::min(now_ns, start_ns_)) / 1'000'000);
    out_[n++] = tx_.heartbeat(h);
  }
  if (config_requested_) {
    config_requested_ = false;
    out_[n++] = tx_.config_response(
        {request_.token, config_.robot, config_.stop_time_s, config_.stop_distance_m});
  }
  StepResult r;
  r.frames = std::span<const ctl::CanFrame>(out_.data(), n);
  r.state_changed = changed;
  return r;
}

}  // namespace vigil::sim
