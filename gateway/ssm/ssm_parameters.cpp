// Reading and checking SSM parameters (see ssm_parameters.hpp).
#include "gateway/ssm/ssm_parameters.hpp"

#include <string>

namespace vigil::ssm {
namespace {

std::string stopping_reason(const SsmParameters& p, std::size_t i) {
  const StoppingEntry& e = p.stopping[i];
  const double v = p.max_tool_speed_mps;
  if (i > 0 && !(e.extension > p.stopping[i - 1].extension)) {
    return "extensions must increase (" + config::format_number(e.extension) + " after " +
           config::format_number(p.stopping[i - 1].extension) + ")";
  }
  // Tolerance: data sheets round; 1e-9 relative keeps v*T/2 and v*T themselves admissible.
  const double lo = 0.5 * v * e.time_s * (1.0 - 1e-9);
  const double hi = v * e.time_s * (1.0 + 1e-9);
  if (e.distance_m < lo || e.distance_m > hi) {
    return "distance_m " + config::format_number(e.distance_m) + " is not reachable in time_s " +
           config::format_number(e.time_s) + " from max_tool_speed_mps " +
           config::format_number(v) + " (must lie in [v*T/2, v*T] = [" +
           config::format_number(0.5 * v * e.time_s) + ", " + config::format_number(v * e.time_s) +
           "])";
  }
  return {};
}

}  // namespace

std::string check_ssm_parameters(const SsmParameters& p) {
  if (!(p.human_speed_mps > 0.0)) return "human_speed_mps must be > 0";
  if (!(p.controller_reaction_s >= 0.0)) return "controller_reaction_s must be >= 0";
  if (!(p.intrusion_distance_m >= 0.0)) return "intrusion_distance_m must be >= 0";
  if (!(p.human_uncertainty_m >= 0.0)) return "human_uncertainty_m must be >= 0";
  if (!(p.robot_uncertainty_m >= 0.0)) return "robot_uncertainty_m must be >= 0";
  if (!(p.max_tool_speed_mps > 0.0)) return "max_tool_speed_mps must be > 0";
  if (!(p.reach_m > 0.0)) return "reach_m must be > 0";
  if (p.stopping_count == 0 || p.stopping_count > kMaxStoppingEntries) {
    return "stopping needs 1.." + std::to_string(kMaxStoppingEntries) + " entries";
  }
  for (std::size_t i = 0; i < p.stopping_count; ++i) {
    const StoppingEntry& e = p.stopping[i];
    if (!(e.extension > 0.0 && e.extension <= 1.0)) return "stopping extension must be in (0, 1]";
    if (!(e.time_s > 0.0)) return "stopping time_s must be > 0";
    const std::string r = stopping_reason(p, i);
    if (!r.empty()) return "stopping[" + std::to_string(i) + "]: " + r;
  }
  if (p.stopping[p.stopping_count - 1].extension != 1.0) {
    return "the last stopping entry must be at extension 1 (the full reach)";
  }
  return {};
}

SsmParameters load_ssm_parameters(const config::YamlNode& node) {
  node.expect_keys({"human_speed_mps", "controller_reaction_s", "intrusion_distance_m",
                    "human_uncertainty_m", "robot_uncertainty_m", "max_tool_speed_mps", "reach_m",
                    "stopping"});
  SsmParameters p;
  p.human_speed_mps = node.number_or("human_speed_mps", 1.6, config::Range::positive());
  p.controller_reaction_s =
      node.get("controller_reaction_s").as_number(config::Range::non_negative());
  p.intrusion_distance_m =
      node.get("intrusion_distance_m").as_number(config::Range::non_negative());
  p.human_uncertainty_m = node.get("human_uncertainty_m").as_number(config::Range::non_negative());
  p.robot_uncertainty_m = node.get("robot_uncertainty_m").as_number(config::Range::non_negative());
  p.max_tool_speed_mps = node.get("max_tool_speed_mps").as_number(config::Range::positive());
  p.reach_m = node.get("reach_m").as_number(config::Range::positive());
  const config::YamlNode stopping = node.get("stopping");
  const auto items = stopping.items(1, kMaxStoppingEntries);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const config::YamlNode& it = items[i];
    it.expect_keys({"extension", "time_s", "distance_m"});
    StoppingEntry& e = p.stopping[i];
    e.extension = it.get("extension").as_number({0.0, 1.0, true, false});
    e.time_s = it.get("time_s").as_number(config::Range::positive());
    e.distance_m = it.get("distance_m").as_number(config::Range::positive());
    p.stopping_count = i + 1;
    const std::string r = stopping_reason(p, i);
    if (!r.empty()) it.fail(r);
  }
  if (p.stopping[p.stopping_count - 1].extension != 1.0) {
    items.back().fail_member("extension",
                             "the last stopping entry must be at extension 1 (the full reach)");
  }
  return p;
}

}  // namespace vigil::ssm
