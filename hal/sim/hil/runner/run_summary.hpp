#pragma once
// What a HIL run shows, computed from the files it wrote: the gateway's cycles.jsonl and the
// simulator's truth.jsonl (both in scenario seconds). The runner prints it and writes
// summary.json; the CTest checkers (tests/hal/sim/hil/check_hil.py) recompute the safety claims
// independently in Python. Tooling, not per-frame code: allocates freely.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vigil::hil {

// Minimal readers of one flat JSON Lines record written by our own tools: the value after
// "key": at its first occurrence. nullopt when missing or null.
std::optional<double> json_number(std::string_view line, std::string_view key);
std::optional<std::string> json_string(std::string_view line, std::string_view key);

struct TruthSample {
  double t = 0.0;
  double distance_m = 0.0;  // true minimum distance robot <-> objects (+inf without objects)
};

struct CameraSummary {
  std::string id;
  std::uint64_t frames = 0;    // from the camera's own summary line (0 if it did not print one)
  std::uint64_t dropped = 0;   // frames the source skipped (camera late)
  std::uint64_t lost = 0;      // messages the gateway saw lost (last cycle)
  std::uint64_t rejected = 0;  // messages the gateway rejected (last cycle)
  std::string exit;            // how the process ended
};

struct RunSummary {
  std::uint64_t cycles = 0;
  double duration_s = 0.0;
  std::optional<double> min_true_distance_m;
  double min_true_distance_t = 0.0;
  std::optional<double> min_reported_distance_m;
  std::optional<double> worst_ratio;  // max over cycles of distance_at_send / truth(t)
  double worst_ratio_t = 0.0;
  std::uint64_t unsafe_cycles = 0;  // reported (at send) > true at t
  double protective_stop_s = 0.0;
  double reduced_s = 0.0;  // speed limit strictly between 0 and 1
  double cycle_us_p50 = 0, cycle_us_p90 = 0, cycle_us_p99 = 0, cycle_us_max = 0;
  double latency_ms_p50 = 0, latency_ms_p99 = 0;
  std::vector<CameraSummary> cameras;
};

std::vector<TruthSample> read_truth(const std::string& path);
// The true distance at t: the smaller of the two samples around t (the conservative reading of
// a sampled truth). nullopt outside the sampled interval.
std::optional<double> truth_at(const std::vector<TruthSample>& truth, double t);

// Reads cycles.jsonl (times in scenario seconds); counts only cycles with t >= 0.
RunSummary summarise(const std::string& cycles_path, const std::vector<TruthSample>& truth);
std::string to_json(const RunSummary& s);
std::string to_text(const RunSummary& s);

}  // namespace vigil::hil
