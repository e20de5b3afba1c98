// ISO/TS 15066 protective separation distance and its inverse (see speed_limit.hpp).
#include "gateway/ssm/speed_limit.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::ssm {
namespace {

// Delay t_d and deceleration a of a stop that matches the entry at max speed v:
// T = t_d + v/a and S = v t_d + v^2/(2a) give t_d = 2S/v - T and a = v / (T - t_d).
struct StopModel {
  double delay_s = 0.0;
  double decel_mps2 = 0.0;
};

const StoppingEntry& entry_for(const SsmParameters& p, double extension) {
  for (std::size_t i = 0; i < p.stopping_count; ++i) {
    if (p.stopping[i].extension >= extension) return p.stopping[i];
  }
  return p.stopping[p.stopping_count - 1];
}

StopModel stop_model(const SsmParameters& p, double extension) {
  const StoppingEntry& e = entry_for(p, extension);
  const double v = p.max_tool_speed_mps;
  StopModel m;
  m.delay_s = std::max(0.0, 2.0 * e.distance_m / v - e.time_s);
  const double braking = e.time_s - m.delay_s;
  // braking == 0: a pure delay (the entry's distance is v*T): deceleration is instantaneous.
  m.decel_mps2 = braking > 0.0 ? v / braking : std::numeric_limits<double>::infinity();
  return m;
}

double stop_time(const StopModel& m, double v) {
  return m.delay_s + (std::isinf(m.decel_mps2) ? 0.0 : v / m.decel_mps2);
}

double stop_distance(const StopModel& m, double v) {
  return v * m.delay_s + (std::isinf(m.decel_mps2) ? 0.0 : v * v / (2.0 * m.decel_mps2));
}

double fixed_terms(const SsmParameters& p) {
  return p.intrusion_distance_m + p.human_uncertainty_m + p.robot_uncertainty_m;
}

}  // namespace

double protective_distance(const SsmParameters& p, double v_r, double reaction_s, double extension,
                           double current_speed_mps) {
  const StopModel m = stop_model(p, extension);
  const double ts = stop_time(m, v_r);
  return p.human_speed_mps * (reaction_s + ts) + std::max(v_r, current_speed_mps) * reaction_s +
         stop_distance(m, v_r) + fixed_terms(p);
}

SpeedLimit compute_speed_limit(const SsmParameters& p, const SsmInput& in) {
  SpeedLimit out;
  const double tr = p.controller_reaction_s + in.latency_s;
  out.reaction_s = tr;
  // +inf: nothing may be occupied (no object anywhere): full speed.
  const bool ok = !std::isnan(in.separation_m) && in.separation_m >= 0.0 &&
                  std::isfinite(in.current_speed_mps) && in.current_speed_mps >= 0.0 &&
                  std::isfinite(in.latency_s) && in.latency_s >= 0.0 && in.extension >= 0.0 &&
                  in.extension <= 1.0 && p.stopping_count > 0;
  if (!ok) return out;  // override 0, kInvalidInput
  const StopModel m = stop_model(p, in.extension);
  if (std::isinf(in.separation_m)) {
    out.reason = LimitReason::kFree;
    out.override_fraction = 1.0;
    out.max_tool_speed_mps = p.max_tool_speed_mps;
    out.stop_time_s = stop_time(m, p.max_tool_speed_mps);
    out.stop_distance_m = stop_distance(m, p.max_tool_speed_mps);
    out.protective_distance_m =
        protective_distance(p, p.max_tool_speed_mps, tr, in.extension, in.current_speed_mps);
    return out;
  }
  // S_p(v) = v^2/(2a) + v (T_r + t_d + v_h/a) + v_h (T_r + t_d) + C + Z_d + Z_r <= S:
  // the positive root of A v^2 + B v - R = 0 (A = 0 for an instantaneous stop), in the form
  // without cancellation.
  const double inv_a = std::isinf(m.decel_mps2) ? 0.0 : 1.0 / m.decel_mps2;
  const double A = 0.5 * inv_a;
  const double B = tr + m.delay_s + p.human_speed_mps * inv_a;
  const double R = in.separation_m - fixed_terms(p) - p.human_speed_mps * (tr + m.delay_s);
  double v = 0.0;
  if (R > 0.0) {
    v = 2.0 * R / (B + std::sqrt(B * B + 4.0 * A * R));  // stable form; A = 0 gives R / B
  }
  if (v < in.current_speed_mps) {
    // The robot keeps its current speed through T_r: S_r = current * T_r is a constant term.
    const double R2 = R - in.current_speed_mps * tr;
    const double B2 = B - tr;
    v = R2 > 0.0 ? 2.0 * R2 / (B2 + std::sqrt(B2 * B2 + 4.0 * A * R2)) : 0.0;
  }
  if (v >= p.max_tool_speed_mps) {
    v = p.max_tool_speed_mps;
    out.reason = LimitReason::kFree;
  } else if (v > 0.0) {
    out.reason = LimitReason::kSeparation;
  } else {
    v = 0.0;
    out.reason = LimitReason::kStop;
  }
  out.max_tool_speed_mps = v;
  out.override_fraction = std::clamp(v / p.max_tool_speed_mps, 0.0, 1.0);
  out.stop_time_s = stop_time(m, v);
  out.stop_distance_m = stop_distance(m, v);
  out.protective_distance_m = protective_distance(p, v, tr, in.extension, in.current_speed_mps);
  return out;
}

}  // namespace vigil::ssm
