// The ssm block of the gateway configuration: values, units in key names, and every error.
#include "gateway/ssm/ssm_parameters.hpp"

#include <gtest/gtest.h>

#include <string>

#include "shared/config/error.hpp"

namespace vigil::ssm {
namespace {

const char* kGood = R"(human_speed_mps: 1.6
controller_reaction_s: 0.05
intrusion_distance_m: 0.2
human_uncertainty_m: 0.05
robot_uncertainty_m: 0.02
max_tool_speed_mps: 2.0
reach_m: 2.0
stopping:
  - {extension: 0.5, time_s: 0.4, distance_m: 0.45}
  - {extension: 1.0, time_s: 0.5, distance_m: 0.6}
)";

std::string error_of(const std::string& text) {
  try {
    load_ssm_parameters(config::YamlNode::parse(text, "gw.yaml"));
  } catch (const config::Error& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(SsmParameters, ReadsEveryValue) {
  const SsmParameters p = load_ssm_parameters(config::YamlNode::parse(kGood, "gw.yaml"));
  EXPECT_DOUBLE_EQ(p.human_speed_mps, 1.6);
  EXPECT_DOUBLE_EQ(p.controller_reaction_s, 0.05);
  EXPECT_DOUBLE_EQ(p.intrusion_distance_m, 0.2);
  EXPECT_DOUBLE_EQ(p.max_tool_speed_mps, 2.0);
  ASSERT_EQ(p.stopping_count, 2u);
  EXPECT_DOUBLE_EQ(p.stopping[1].distance_m, 0.6);
  EXPECT_EQ(check_ssm_parameters(p), "");
}

TEST(SsmParameters, HumanSpeedDefaultsToIso13855) {
  const SsmParameters p = load_ssm_parameters(
      config::YamlNode::parse(replace(kGood, "human_speed_mps: 1.6\n", ""), "gw.yaml"));
  EXPECT_DOUBLE_EQ(p.human_speed_mps, 1.6);
}

TEST(SsmParameters, WrongUnitIsAnUnknownKey) {
  const std::string e = error_of(replace(kGood, "human_speed_mps", "human_speed_kmh"));
  EXPECT_NE(e.find("gw.yaml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("human_speed_kmh"), std::string::npos) << e;
}

TEST(SsmParameters, ErrorsNameFileLineKeyAndReason) {
  EXPECT_NE(error_of(replace(kGood, "reach_m: 2.0", "reach_m: -2")).find("gw.yaml:7: reach_m"),
            std::string::npos);
  EXPECT_NE(
      error_of(replace(kGood, "controller_reaction_s: 0.05\n", "")).find("controller_reaction_s"),
      std::string::npos);
  // 0.2 m cannot be travelled in 0.5 s from 2 m/s with constant deceleration (>= 0.5 m).
  const std::string unreachable = error_of(replace(kGood, "distance_m: 0.6", "distance_m: 0.2"));
  EXPECT_NE(unreachable.find("gw.yaml:10: stopping[1]"), std::string::npos) << unreachable;
  EXPECT_NE(unreachable.find("not reachable"), std::string::npos) << unreachable;
  const std::string order = error_of(replace(kGood, "extension: 0.5", "extension: 1.0"));
  EXPECT_NE(order.find("extensions must increase"), std::string::npos) << order;
  const std::string last = error_of(replace(kGood, "extension: 1.0", "extension: 0.9"));
  EXPECT_NE(last.find("extension 1"), std::string::npos) << last;
  EXPECT_NE(error_of(replace(kGood, "time_s: 0.4", "time_s: 0.4, speed: 3")).find("speed"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "stopping:\n", "stopping: []\nx:\n")).find("gw.yaml"),
            std::string::npos);
}

TEST(SsmParameters, CheckCatchesCodeBuiltValues) {
  SsmParameters p = load_ssm_parameters(config::YamlNode::parse(kGood, "gw.yaml"));
  p.max_tool_speed_mps = 0.0;
  EXPECT_NE(check_ssm_parameters(p), "");
  p = load_ssm_parameters(config::YamlNode::parse(kGood, "gw.yaml"));
  p.stopping_count = 0;
  EXPECT_NE(check_ssm_parameters(p), "");
}

}  // namespace
}  // namespace vigil::ssm
