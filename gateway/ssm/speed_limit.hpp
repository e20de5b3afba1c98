#pragma once
// ISO/TS 15066 speed and separation monitoring: the protective separation distance
//
//   S_p = S_h + S_r + S_s + C + Z_d + Z_r
//   S_h = v_h (T_r + T_s)      human moving towards the robot while it reacts and stops
//   S_r = v_r T_r              robot moving at its speed while the system reacts (at the
//                              larger of the allowed and its current speed)
//   S_s = stopping distance    from the robot's stopping data for its configuration
//
// and its inverse: the fastest robot speed v_r whose S_p still fits in the measured
// separation. T_r = the controller's reaction time + the measured system latency (capture of
// the newest frame used -> speed command sent), so the separation given is the one measured at
// capture time. Stopping is modelled as a delay t_d followed by constant deceleration a, both
// fitted to the stopping entry at or above the arm's extension (never interpolated down):
//   T_s(v) = t_d + v / a,  S_s(v) = v t_d + v^2 / (2a).
#include <cstdint>

#include "gateway/ssm/ssm_parameters.hpp"

namespace vigil::ssm {

struct SsmInput {
  double separation_m = 0.0;  // minimum distance robot <-> unknown, at capture time; +inf: none
  double latency_s = 0.0;     // capture -> command (measured)
  double extension = 1.0;     // arm extension as a fraction of reach (from the configuration)
  // The fastest the robot may be moving now (e.g. the highest limit sent within the stopping
  // time): during T_r it keeps going at up to this, so S_r = max(current, v_r) T_r.
  double current_speed_mps = 0.0;
};

enum class LimitReason : std::uint8_t {
  kFree = 0,          // full speed allowed
  kSeparation = 1,    // reduced by separation
  kStop = 2,          // separation below the stopped robot's S_p: protective stop
  kInvalidInput = 3,  // NaN, negative latency, extension outside [0, 1]: stop
};

struct SpeedLimit {
  double override_fraction = 0.0;      // 0..1 of the robot's programmed speed
  double max_tool_speed_mps = 0.0;     // v_r allowed
  double protective_distance_m = 0.0;  // S_p at that speed
  double reaction_s = 0.0;             // T_r used
  double stop_time_s = 0.0;            // T_s at that speed
  double stop_distance_m = 0.0;        // S_s at that speed
  LimitReason reason = LimitReason::kInvalidInput;
};

// S_p for robot speed v_r (m/s). O(stopping entries). p must satisfy check_ssm_parameters.
double protective_distance(const SsmParameters& p, double v_r, double reaction_s, double extension,
                           double current_speed_mps = 0.0);

// The limit for one cycle. O(stopping entries), no heap. Bad input gives override 0.
SpeedLimit compute_speed_limit(const SsmParameters& p, const SsmInput& in);

}  // namespace vigil::ssm
