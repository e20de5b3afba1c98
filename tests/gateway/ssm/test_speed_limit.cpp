// ISO/TS 15066 S_p and its inverse against values computed by hand (in the comments).
#include "gateway/ssm/speed_limit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace vigil::ssm {
namespace {

// v_h 1.6, T_c 0.05, C 0.2, Z_d 0.05, Z_r 0.02 (fixed terms 0.27), v_max 2.
// Stopping at extension 1: T 0.5 s, S 0.6 m -> t_d = 2*0.6/2 - 0.5 = 0.1 s, a = 2/0.4 = 5 m/s^2.
// At 0.66: T 0.4, S 0.45 -> t_d = 0.05, a = 2/0.35.
SsmParameters params() {
  SsmParameters p;
  p.human_speed_mps = 1.6;
  p.controller_reaction_s = 0.05;
  p.intrusion_distance_m = 0.2;
  p.human_uncertainty_m = 0.05;
  p.robot_uncertainty_m = 0.02;
  p.max_tool_speed_mps = 2.0;
  p.reach_m = 2.0;
  p.stopping[0] = {0.33, 0.30, 0.35};
  p.stopping[1] = {0.66, 0.40, 0.45};
  p.stopping[2] = {1.00, 0.50, 0.60};
  p.stopping_count = 3;
  return p;
}

TEST(SpeedLimit, ParametersOfTheTestAreValid) {
  EXPECT_EQ(check_ssm_parameters(params()), "");
}

TEST(SpeedLimit, ProtectiveDistanceByHand) {
  const SsmParameters p = params();
  // T_r = 0.05 + 0.05 = 0.1. v = 2: S_h = 1.6 (0.1 + 0.5) = 0.96, S_r = 0.2, S_s = 0.6: 2.03.
  EXPECT_NEAR(protective_distance(p, 2.0, 0.1, 1.0), 2.03, 1e-12);
  // v = 1: T_s = 0.1 + 0.2 = 0.3, S_h = 0.64, S_r = 0.1, S_s = 0.1 + 0.1 = 0.2: 1.21.
  EXPECT_NEAR(protective_distance(p, 1.0, 0.1, 1.0), 1.21, 1e-12);
  // v = 0: S_h = 1.6 (0.1 + 0.1) = 0.32: 0.59.
  EXPECT_NEAR(protective_distance(p, 0.0, 0.1, 1.0), 0.59, 1e-12);
  // Extension 0.5 uses the 0.66 entry (the next one up, never interpolated down):
  // v = 0: 1.6 (0.1 + 0.05) + 0.27 = 0.51.
  EXPECT_NEAR(protective_distance(p, 0.0, 0.1, 0.5), 0.51, 1e-12);
}

TEST(SpeedLimit, InverseGivesTheSpeedWhoseDistanceFits) {
  const SsmParameters p = params();
  const SpeedLimit l = compute_speed_limit(p, {1.21, 0.05, 1.0});
  EXPECT_EQ(l.reason, LimitReason::kSeparation);
  EXPECT_NEAR(l.max_tool_speed_mps, 1.0, 1e-9);
  EXPECT_NEAR(l.override_fraction, 0.5, 1e-9);
  EXPECT_NEAR(l.reaction_s, 0.1, 1e-12);
  EXPECT_NEAR(l.stop_time_s, 0.3, 1e-9);
  EXPECT_NEAR(l.stop_distance_m, 0.2, 1e-9);
  EXPECT_NEAR(l.protective_distance_m, 1.21, 1e-9);
}

TEST(SpeedLimit, FarIsFreeNearIsStop) {
  const SsmParameters p = params();
  const SpeedLimit free = compute_speed_limit(p, {2.031, 0.05, 1.0});
  EXPECT_EQ(free.reason, LimitReason::kFree);
  EXPECT_DOUBLE_EQ(free.override_fraction, 1.0);
  const SpeedLimit stop = compute_speed_limit(p, {0.589, 0.05, 1.0});
  EXPECT_EQ(stop.reason, LimitReason::kStop);
  EXPECT_DOUBLE_EQ(stop.override_fraction, 0.0);
  // Just above the stopped robot's S_p a crawl is allowed.
  const SpeedLimit crawl = compute_speed_limit(p, {0.60, 0.05, 1.0});
  EXPECT_EQ(crawl.reason, LimitReason::kSeparation);
  EXPECT_GT(crawl.override_fraction, 0.0);
  EXPECT_LT(crawl.override_fraction, 0.02);
}

TEST(SpeedLimit, NothingOccupiedIsFree) {
  const SpeedLimit l =
      compute_speed_limit(params(), {std::numeric_limits<double>::infinity(), 0.05, 1.0});
  EXPECT_EQ(l.reason, LimitReason::kFree);
  EXPECT_DOUBLE_EQ(l.override_fraction, 1.0);
  EXPECT_NEAR(l.protective_distance_m, 2.03, 1e-12);
}

TEST(SpeedLimit, AFasterRobotKeepsItsSpeedThroughTheReactionTime) {
  const SsmParameters p = params();
  // Moving at 2 m/s now, S_r = 2 * 0.1 = 0.2 whatever is allowed. v = 1 then costs
  // 0.64 + 0.2 + 0.2 + 0.27 = 1.31 (by hand, as ProtectiveDistanceByHand with S_r 0.2).
  EXPECT_NEAR(protective_distance(p, 1.0, 0.1, 1.0, 2.0), 1.31, 1e-12);
  SsmInput in{1.31, 0.05, 1.0};
  in.current_speed_mps = 2.0;
  const SpeedLimit l = compute_speed_limit(p, in);
  EXPECT_NEAR(l.max_tool_speed_mps, 1.0, 1e-9);
  EXPECT_NEAR(l.protective_distance_m, 1.31, 1e-9);
  // Below 0.59 + 0.2 nothing is allowed.
  in.separation_m = 0.78;
  EXPECT_EQ(compute_speed_limit(p, in).reason, LimitReason::kStop);
  // A slower current speed changes nothing (S_r uses the allowed speed).
  in = {1.21, 0.05, 1.0};
  in.current_speed_mps = 0.5;
  EXPECT_NEAR(compute_speed_limit(p, in).max_tool_speed_mps, 1.0, 1e-9);
  in.current_speed_mps = -1.0;
  EXPECT_EQ(compute_speed_limit(p, in).reason, LimitReason::kInvalidInput);
}

TEST(SpeedLimit, LatencyCostsSpeed) {
  const SsmParameters p = params();
  const double fast = compute_speed_limit(p, {1.21, 0.05, 1.0}).override_fraction;
  const double slow = compute_speed_limit(p, {1.21, 0.15, 1.0}).override_fraction;
  EXPECT_LT(slow, fast);
}

TEST(SpeedLimit, ResultIsMonotoneAndItsDistanceFits) {
  const SsmParameters p = params();
  double last = 0.0;
  for (double s = 0.0; s < 3.0; s += 0.01) {
    for (double ext : {0.1, 0.5, 0.9}) {
      const SpeedLimit l = compute_speed_limit(p, {s, 0.03, ext});
      if (ext == 0.9) {
        EXPECT_GE(l.override_fraction, last);
        last = l.override_fraction;
      }
      if (l.reason != LimitReason::kStop) {
        EXPECT_LE(l.protective_distance_m, s + 1e-9) << "s=" << s << " ext=" << ext;
      }
    }
  }
}

TEST(SpeedLimit, BadInputStops) {
  const SsmParameters p = params();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const SsmInput in :
       {SsmInput{nan, 0.0, 1.0}, SsmInput{-0.1, 0.0, 1.0}, SsmInput{1.0, -0.01, 1.0},
        SsmInput{1.0, nan, 1.0}, SsmInput{1.0, 0.0, 1.5}, SsmInput{1.0, 0.0, nan},
        SsmInput{1.0, std::numeric_limits<double>::infinity(), 1.0}}) {
    const SpeedLimit l = compute_speed_limit(p, in);
    EXPECT_EQ(l.reason, LimitReason::kInvalidInput);
    EXPECT_EQ(l.override_fraction, 0.0);
  }
}

}  // namespace
}  // namespace vigil::ssm
