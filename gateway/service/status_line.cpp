// Status line text (see status_line.hpp).
#include "gateway/service/status_line.hpp"

#include <cmath>
#include <cstdio>

namespace vigil::gateway {
namespace {

std::string metres(double d) {
  if (std::isinf(d)) return "inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.3fm", d);
  return b;
}

}  // namespace

std::string status_line(const CycleReport& r) {
  char b[256];
  std::snprintf(b, sizeof b, "state=%s d=%s d_send=%s limit=%.2f v=%.2fm/s latency=%.0fms src=%s",
                to_string(r.state), r.has_distance ? metres(r.distance_m).c_str() : "none",
                r.has_distance ? metres(r.distance_at_send_m).c_str() : "none", r.speed_limit,
                r.max_tool_speed_mps, static_cast<double>(r.latency_ns) * 1e-6,
                r.source == fusion::Source::kFused    ? "fused"
                : r.source == fusion::Source::kLevel5 ? "level5"
                                                      : "none");
  std::string s = b;
  std::snprintf(b, sizeof b, " shadow=%.3fm3 cams=[", r.shadow_beyond_robot_m3);
  s += b;
  for (std::size_t i = 0; i < r.cameras.size(); ++i) {
    const CameraCycleStatus& c = r.cameras[i];
    std::snprintf(b, sizeof b, "%s%u:L%d %s %.0fms", i ? ", " : "", c.node_id, c.level,
                  camera_state(c), static_cast<double>(c.age_ns) * 1e-6);
    s += b;
  }
  s += "] ctl=";
  s += r.controller_ok ? std::string(ctl::to_string(r.controller.mode)) : "lost";
  s += " faults=";
  const std::uint32_t f = r.faults != 0 ? r.faults : 0;
  s += f ? fault_names(f) : "-";
  return s;
}

}  // namespace vigil::gateway
