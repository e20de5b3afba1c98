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
#include <vector>

#include "gateway/service/gateway.hpp"

namespace vigil::gateway {

// Formats r into out (no terminating newline counted). Returns the length, or 0 when out is too
// small (the line is then not written). O(cameras). Times t and capture_t are seconds since
// origin_ns on the gateway's clock (0: the clock's own epoch; the HIL runner's scenario origin
// gives the simulator's time base), negative before it.
std::size_t format_cycle_json(const CycleReport& r, std::span<char> out,
                              std::uint64_t origin_ns = 0);

// Bytes a line needs for `cameras` camera entries, with room to spare: the fixed fields with
// every fault named, and per camera its widest entry (64-bit counters, the longest names) are
// under half of it (test_cycle_log.cpp formats such lines).
constexpr std::size_t cycle_line_capacity(std::size_t cameras) {
  return 3072 + 576 * cameras;
}

class CycleLog {
 public:
  // Creates or truncates path; the line buffer holds cycle_line_capacity(cameras) (start-up, so
  // no line of a configured gateway is lost for size). nullptr and `error` naming the path on
  // failure. origin_ns: as format_cycle_json's.
  static std::unique_ptr<CycleLog> open(const std::string& path, std::string& error,
                                        std::size_t cameras, std::uint64_t origin_ns = 0);
  ~CycleLog();
  CycleLog(const CycleLog&) = delete;
  CycleLog& operator=(const CycleLog&) = delete;
  // One line. A failure (a write error; a line longer than the buffer, which the capacity
  // rules out for the configured cameras) is counted and the log goes on. No heap.
  void write(const CycleReport& r);
  void flush();
  std::uint64_t lines() const { return lines_; }
  std::uint64_t errors() const { return errors_; }

 private:
  CycleLog(std::FILE* f, std::size_t cameras, std::uint64_t origin_ns)
      : file_(f), origin_ns_(origin_ns), buffer_(cycle_line_capacity(cameras) + 1) {}
  std::FILE* file_;
  std::uint64_t origin_ns_;
  std::vector<char> buffer_;  // a line and its newline
  std::uint64_t lines_ = 0;
  std::uint64_t errors_ = 0;
};

}  // namespace vigil::gateway
