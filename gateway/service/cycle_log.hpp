#pragma once
// The per-cycle record for tools (vigil-hil, plots): one JSON object per line (JSON Lines),
// formatted into a fixed buffer and written with one fwrite, no heap. Times are seconds on the
// gateway's clock (CLOCK_MONOTONIC, the camera network's time base), optionally since an
// origin (vigil-gateway --time-origin-ns: the HIL runner's scenario time). Fields:
//   cycle, t (limit sent), capture_t (newest frame fused; null: none), distance_m (at
//   capture_t; null without a distance or when nothing is occupied, then no_object is true),
//   distance_at_send_m, speed_limit (0..1, as sent), max_tool_speed_mps, state, faults,
//   latency_ms (t - capture_t), source, source_camera, robot_point, object_point,
//   shadow_beyond_robot_m3, controller, joint_age_ms, cycle_us, steps_us{...},
//   cameras[{id, level, state, age_ms, use, closest, rejected, lost}]; closest says what limits
//   the distance: the kind of the camera's piece in the closest fused tuple (level 0..4) or of
//   its own closest point (level 5): "unknown" (detected), "unseen", "robot_shadow"; null when
//   the camera has none (not used, nothing occupied)
#include <cstdio>
#include <span>

#include "gateway/service/gateway.hpp"

namespace vigil::gateway {

// Formats r into out (no terminating newline counted). Returns the length, or 0 when out is too
// small (the line is then not written). O(cameras). Times t and capture_t are seconds since
// origin_ns on the gateway's clock (0: the clock's own epoch; the HIL runner's scenario origin
// gives the simulator's time base), negative before it.
std::size_t format_cycle_json(const CycleReport& r, std::span<char> out,
                              std::uint64_t origin_ns = 0);

class CycleLog {
 public:
  // Creates or truncates path. nullptr and `error` naming the path on failure. Start-up.
  // origin_ns: as format_cycle_json's.
  static std::unique_ptr<CycleLog> open(const std::string& path, std::string& error,
                                        std::uint64_t origin_ns = 0);
  ~CycleLog();
  CycleLog(const CycleLog&) = delete;
  CycleLog& operator=(const CycleLog&) = delete;
  // One line. A failure is counted and the log goes on. No heap.
  void write(const CycleReport& r);
  void flush();
  std::uint64_t lines() const { return lines_; }
  std::uint64_t errors() const { return errors_; }

 private:
  CycleLog(std::FILE* f, std::uint64_t origin_ns) : file_(f), origin_ns_(origin_ns) {}
  std::FILE* file_;
  std::uint64_t origin_ns_;
  std::array<char, 8192> buffer_{};
  std::uint64_t lines_ = 0;
  std::uint64_t errors_ = 0;
};

}  // namespace vigil::gateway
