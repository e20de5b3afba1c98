// The summary of a HIL run (see run_summary.hpp).
#include "hal/sim/hil/runner/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace vigil::hil {
namespace {

std::size_t value_at(std::string_view line, std::string_view key) {
  std::string pattern;  // "key":  (appended piecewise: g++ 12 misreads a + chain, -Wrestrict)
  pattern.reserve(key.size() + 3);
  pattern.push_back('"');
  pattern.append(key);
  pattern.append("\":");
  const std::size_t at = line.find(pattern);
  return at == std::string_view::npos ? at : at + pattern.size();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

std::string num(std::optional<double> v) {
  if (!v || !std::isfinite(*v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", *v);
  return b;
}

}  // namespace

std::optional<double> json_number(std::string_view line, std::string_view key) {
  const std::size_t at = value_at(line, key);
  if (at == std::string_view::npos || line.substr(at, 4) == "null") return std::nullopt;
  const std::string rest(line.substr(at, 40));
  char* end = nullptr;
  const double v = std::strtod(rest.c_str(), &end);
  if (end == rest.c_str()) return std::nullopt;
  return v;
}

std::optional<std::string> json_string(std::string_view line, std::string_view key) {
  const std::size_t at = value_at(line, key);
  if (at == std::string_view::npos || at >= line.size() || line[at] != '"') return std::nullopt;
  const std::size_t end = line.find('"', at + 1);
  if (end == std::string_view::npos) return std::nullopt;
  return std::string(line.substr(at + 1, end - at - 1));
}

std::vector<TruthSample> read_truth(const std::string& path) {
  std::vector<TruthSample> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto t = json_number(line, "t");
    if (!t) continue;
    const auto d = json_number(line, "min_distance_m");
    out.push_back({*t, d.value_or(std::numeric_limits<double>::infinity())});
  }
  return out;
}

std::optional<double> truth_at(const std::vector<TruthSample>& truth, double t) {
  if (truth.empty() || t < truth.front().t || t > truth.back().t) return std::nullopt;
  const auto it = std::lower_bound(truth.begin(), truth.end(), t,
                                   [](const TruthSample& s, double x) { return s.t < x; });
  if (it == truth.begin()) return it->distance_m;
  return std::min(it->distance_m, std::prev(it)->distance_m);
}

RunSummary summarise(const std::string& cycles_path, const std::vector<TruthSample>& truth) {
  RunSummary s;
  for (const TruthSample& x : truth) {
    if (std::isfinite(x.distance_m) &&
        (!s.min_true_distance_m || x.distance_m < *s.min_true_distance_m)) {
      s.min_true_distance_m = x.distance_m;
      s.min_true_distance_t = x.t;
    }
  }
  std::ifstream in(cycles_path);
  std::string line;
  std::vector<double> cycle_us, latency;
  std::optional<double> prev_t;
  std::optional<double> first_t;
  while (std::getline(in, line)) {
    const auto t = json_number(line, "t");
    if (!t || *t < 0) continue;
    ++s.cycles;
    if (!first_t) first_t = t;
    const double dt = prev_t ? *t - *prev_t : 0.0;
    prev_t = t;
    const double limit = json_number(line, "speed_limit").value_or(0.0);
    if (json_string(line, "state").value_or("") == "protective_stop") s.protective_stop_s += dt;
    if (limit > 0.0 && limit < 1.0) s.reduced_s += dt;
    if (auto c = json_number(line, "cycle_us")) cycle_us.push_back(*c);
    const auto d = json_number(line, "distance_at_send_m");
    if (d) {
      if (auto l = json_number(line, "latency_ms")) latency.push_back(*l);
      if (!s.min_reported_distance_m || *d < *s.min_reported_distance_m) {
        s.min_reported_distance_m = d;
      }
      const auto truth_t = truth_at(truth, *t);
      if (truth_t && std::isfinite(*truth_t)) {
        if (*d > *truth_t) ++s.unsafe_cycles;
        if (*truth_t > 0) {
          const double ratio = *d / *truth_t;
          if (!s.worst_ratio || ratio > *s.worst_ratio) {
            s.worst_ratio = ratio;
            s.worst_ratio_t = *t;
          }
        }
      }
    }
  }
  if (first_t && prev_t) s.duration_s = *prev_t - *first_t;
  s.cycle_us_p50 = percentile(cycle_us, 0.5);
  s.cycle_us_p90 = percentile(cycle_us, 0.9);
  s.cycle_us_p99 = percentile(cycle_us, 0.99);
  s.cycle_us_max = percentile(cycle_us, 1.0);
  s.latency_ms_p50 = percentile(latency, 0.5);
  s.latency_ms_p99 = percentile(latency, 0.99);
  return s;
}

std::string to_json(const RunSummary& s) {
  std::ostringstream o;
  o << "{\n  \"cycles\": " << s.cycles << ",\n  \"duration_s\": " << num(s.duration_s)
    << ",\n  \"min_true_distance_m\": " << num(s.min_true_distance_m)
    << ",\n  \"min_true_distance_t\": " << num(s.min_true_distance_t)
    << ",\n  \"min_reported_distance_m\": " << num(s.min_reported_distance_m)
    << ",\n  \"worst_ratio_reported_to_true\": " << num(s.worst_ratio)
    << ",\n  \"worst_ratio_t\": " << num(s.worst_ratio_t)
    << ",\n  \"unsafe_cycles\": " << s.unsafe_cycles
    << ",\n  \"protective_stop_s\": " << num(s.protective_stop_s)
    << ",\n  \"reduced_speed_s\": " << num(s.reduced_s)
    << ",\n  \"cycle_us\": {\"p50\": " << num(s.cycle_us_p50)
    << ", \"p90\": " << num(s.cycle_us_p90) << ", \"p99\": " << num(s.cycle_us_p99)
    << ", \"max\": " << num(s.cycle_us_max) << "}"
    << ",\n  \"latency_ms\": {\"p50\": " << num(s.latency_ms_p50)
    << ", \"p99\": " << num(s.latency_ms_p99) << "},\n  \"cameras\": [";
  for (std::size_t i = 0; i < s.cameras.size(); ++i) {
    const CameraSummary& c = s.cameras[i];
    o << (i ? ", " : "") << "\n    {\"id\": \"" << c.id << "\", \"frames\": " << c.frames
      << ", \"dropped\": " << c.dropped << ", \"lost\": " << c.lost
      << ", \"rejected\": " << c.rejected << ", \"exit\": \"" << c.exit << "\"}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

std::string to_text(const RunSummary& s) {
  std::ostringstream o;
  char b[512];
  std::snprintf(
      b, sizeof b, "cycles: %llu over %.2f s; protective stop %.2f s, reduced speed %.2f s\n",
      static_cast<unsigned long long>(s.cycles), s.duration_s, s.protective_stop_s, s.reduced_s);
  o << b;
  o << "minimum true distance: " << num(s.min_true_distance_m)
    << " m at t=" << num(s.min_true_distance_t)
    << " s; minimum reported: " << num(s.min_reported_distance_m) << " m\n";
  o << "worst reported/true: " << num(s.worst_ratio) << " at t=" << num(s.worst_ratio_t)
    << " s; unsafe cycles (reported > true): " << s.unsafe_cycles << "\n";
  std::snprintf(b, sizeof b,
                "gateway cycle time: p50 %.0f us, p90 %.0f us, p99 %.0f us, max %.0f us; "
                "latency p50 %.1f ms, p99 %.1f ms\n",
                s.cycle_us_p50, s.cycle_us_p90, s.cycle_us_p99, s.cycle_us_max, s.latency_ms_p50,
                s.latency_ms_p99);
  o << b;
  for (const CameraSummary& c : s.cameras) {
    o << "camera " << c.id << ": " << c.frames << " frames, " << c.dropped
      << " dropped at the source, " << c.lost << " messages lost, " << c.rejected
      << " rejected by the gateway; " << c.exit << "\n";
  }
  return o.str();
}

}  // namespace vigil::hil
