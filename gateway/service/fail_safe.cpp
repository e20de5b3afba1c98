// Fail-safe state machine (see fail_safe.hpp).
#include "gateway/service/fail_safe.hpp"

namespace vigil::gateway {

const char* fault_name(int i) {
  static constexpr const char* kNames[fault::kCount] = {
      "startup",           "camera_silent",    "camera_invalid",  "camera_degraded",
      "controller_lost",   "controller_fault", "overrun",         "fusion_overflow",
      "no_distance",       "shutdown",         "camera_workcell", "camera_unsynchronised",
      "camera_calibration"};
  return i >= 0 && i < fault::kCount ? kNames[i] : "unknown";
}

std::string fault_names(std::uint32_t faults) {
  std::string s;
  for (int i = 0; i < fault::kCount; ++i) {
    if ((faults & (1u << i)) == 0) continue;
    if (!s.empty()) s += '+';
    s += fault_name(i);
  }
  if ((faults >> fault::kCount) != 0) s += s.empty() ? "unknown" : "+unknown";
  return s;
}

const char* to_string(SafetyState s) {
  switch (s) {
    case SafetyState::kProtectiveStop:
      return "protective_stop";
    case SafetyState::kRecovering:
      return "recovering";
    case SafetyState::kMonitoring:
      return "monitoring";
  }
  return "unknown";
}

SafetyState FailSafe::update(std::uint32_t faults, std::uint64_t now_ns) {
  active_ = faults;
  if (faults != 0) {
    if (state_ != SafetyState::kProtectiveStop) {
      ++stops_;
      latched_ = 0;
    }
    latched_ |= faults;
    state_ = SafetyState::kProtectiveStop;
    return state_;
  }
  if (state_ == SafetyState::kProtectiveStop) {
    state_ = SafetyState::kRecovering;
    valid_since_ns_ = now_ns;
  }
  if (state_ == SafetyState::kRecovering && now_ns - valid_since_ns_ >= recovery_ns_) {
    state_ = SafetyState::kMonitoring;
  }
  return state_;
}

}  // namespace vigil::gateway
