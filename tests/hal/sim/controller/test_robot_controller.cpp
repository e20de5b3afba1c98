// RobotController cycle by cycle with injected time, against a gateway built from
// shared/controller (GatewayTransmitter/GatewayReceiver): start-up, speed scaling, bounded
// deceleration, the watchdog on missing, corrupted, masqueraded and frozen limits (protective
// stop within 3-4 cycles, with the reason in the status frame), resumption, configuration
// request, and no heap in the cycle. The expected joint positions come from the trajectory's
// definition (straight lines), not from the controller.
#define VIGIL_DEFINE_ALLOC_COUNTER
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "hal/sim/controller/robot_controller.hpp"
#include "shared/controller/gateway_end.hpp"

namespace vigil::sim {
namespace {

using ctl::ControllerMode;
using ctl::StopReason;
constexpr std::uint64_t kCycle = 10'000'000;

// q_j(t) = 0.1 (j + 1) t for t in [0, 100] s.
std::vector<JointWaypoint> line_program() {
  JointWaypoint a, b;
  a.t = 0;
  b.t = 100;
  for (int j = 0; j < 6; ++j)
    b.q[j] = 10.0 * (j + 1);
  return {a, b};
}

struct Cell {
  JointTrajectory program{line_program()};
  RobotSimConfig config;
  std::optional<RobotController> robot;
  ctl::GatewayTransmitter gw;
  ctl::GatewayReceiver gw_rx{ctl::GatewayRxConfig{}};
  std::uint64_t k = 0;  // cycle number
  ctl::JointState last_joints{};
  std::optional<ctl::ControllerStatus> last_status;
  std::optional<ctl::ConfigResponse> last_config;

  Cell() { robot.emplace(config, program, 0); }
  std::uint64_t now() const { return k * kCycle; }
  // One cycle: the gateway's frames (arriving 1 ms before the step), then the step; the
  // controller's frames go through the gateway's receiver.
  StepResult cycle(const std::vector<ctl::CanFrame>& in) {
    ++k;
    for (const auto& f : in)
      robot->on_frame(f, now() - 1'000'000);
    const StepResult r = robot->step(now());
    for (const auto& f : r.frames) {
      const ctl::GatewayRx g = gw_rx.receive(f, now());
      EXPECT_EQ(g.fault, ctl::E2EFault::kNone);
      if (g.kind == ctl::GatewayRx::Kind::kJointState) last_joints = g.joint_state;
      if (g.kind == ctl::GatewayRx::Kind::kControllerStatus) last_status = g.status;
      if (g.kind == ctl::GatewayRx::Kind::kConfigResponse) last_config = g.config_response;
    }
    return r;
  }
  StepResult limit(double override) {
    return cycle({gw.speed_limit({override, 1.0, ctl::LimitReason::kSeparation})});
  }
  StepResult nothing() { return cycle({}); }
  void run_to(double override, int cycles) {
    for (int i = 0; i < cycles; ++i)
      limit(override);
  }
};

TEST(RobotController, StartsInInitAndRunsAfterResumeCyclesOfValidLimits) {
  Cell c;
  EXPECT_EQ(c.robot->mode(), ControllerMode::kInit);
  c.nothing();
  EXPECT_EQ(c.robot->applied_override(), 0.0);
  for (int i = 1; i < c.config.resume_cycles; ++i) {
    c.limit(1.0);
    EXPECT_EQ(c.robot->mode(), ControllerMode::kInit) << i;
  }
  const StepResult r = c.limit(1.0);
  EXPECT_TRUE(r.state_changed);
  EXPECT_EQ(c.robot->mode(), ControllerMode::kRunning);
  ASSERT_TRUE(c.last_status);  // sent at once on the change
  EXPECT_EQ(c.last_status->mode, ControllerMode::kRunning);
  EXPECT_EQ(c.last_status->watchdog, ctl::WatchdogState::kOk);
  // Bounded acceleration: 2 /s -> 0.02 per 10 ms cycle.
  EXPECT_NEAR(c.robot->applied_override(), 0.02, 1e-12);
}

TEST(RobotController, HalfOverrideHalvesTheJointSpeed) {
  Cell c;
  c.run_to(1.0, 100);  // ramped up: 1 s
  ASSERT_DOUBLE_EQ(c.robot->applied_override(), 1.0);
  double tau0 = c.robot->program_time();
  ctl::JointState q0 = c.last_joints;
  c.run_to(1.0, 50);
  // Full speed: 0.5 s of program in 0.5 s; joint j moves 0.1 (j+1) rad/s.
  EXPECT_NEAR(c.robot->program_time() - tau0, 0.5, 1e-9);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(c.last_joints.q[j] - q0.q[j], 0.05 * (j + 1), 3e-4) << j;
  }
  c.run_to(0.5, 50);  // ramp down to 0.5 (0.1 s at 5 /s) and settle
  ASSERT_DOUBLE_EQ(c.robot->applied_override(), 0.5);
  tau0 = c.robot->program_time();
  q0 = c.last_joints;
  c.run_to(0.5, 100);  // 1 s at half speed
  EXPECT_NEAR(c.robot->program_time() - tau0, 0.5, 1e-9);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(c.last_joints.q[j] - q0.q[j], 0.05 * (j + 1), 3e-4) << j;
  }
  ASSERT_TRUE(c.last_status);
  EXPECT_NEAR(c.last_status->applied_override, 0.5, 1e-4);
}

TEST(RobotController, DecelerationIsBoundedAndZeroLimitStops) {
  Cell c;
  c.run_to(1.0, 100);
  double prev = c.robot->applied_override();
  const StepResult r = c.limit(0.0);
  EXPECT_TRUE(r.state_changed);
  EXPECT_EQ(c.robot->mode(), ControllerMode::kProtectiveStop);
  EXPECT_EQ(c.robot->stop_reason(), StopReason::kLimitZero);
  int cycles = 1;
  while (c.robot->applied_override() > 0.0 && cycles < 1000) {
    EXPECT_LE(prev - c.robot->applied_override(), 0.05 + 1e-12);  // 5 /s * 10 ms
    prev = c.robot->applied_override();
    c.limit(0.0);
    ++cycles;
  }
  EXPECT_EQ(cycles, 20);  // 1 -> 0 in 0.2 s
  const double tau = c.robot->program_time();
  c.run_to(0.0, 10);
  EXPECT_EQ(c.robot->program_time(), tau);  // stopped: no motion
  c.limit(0.3);  // a healthy link asking for speed again: no resume delay
  EXPECT_EQ(c.robot->mode(), ControllerMode::kRunning);
}

TEST(RobotController, MissingLimitsStopWithinThreeToFourCycles) {
  Cell c;
  c.run_to(1.0, 100);
  int n = 0;
  while (c.robot->mode() == ControllerMode::kRunning && n < 100) {
    c.nothing();
    ++n;
  }
  EXPECT_GE(n, 3);
  EXPECT_LE(n, 4);
  EXPECT_EQ(c.robot->stop_reason(), StopReason::kLimitTimeout);
  EXPECT_EQ(c.robot->watchdog(), ctl::WatchdogState::kExpired);
  EXPECT_EQ(c.robot->target_override(), 0.0);
  ASSERT_TRUE(c.last_status);
  EXPECT_EQ(c.last_status->mode, ControllerMode::kProtectiveStop);
  EXPECT_EQ(c.last_status->stop_reason, StopReason::kLimitTimeout);
  EXPECT_EQ(c.last_status->watchdog, ctl::WatchdogState::kExpired);
}

TEST(RobotController, CorruptedLimitsAreCountedAndStop) {
  Cell c;
  c.run_to(1.0, 100);
  int n = 0;
  while (c.robot->mode() == ControllerMode::kRunning && n < 100) {
    ctl::CanFrame f = c.gw.speed_limit({1.0, 1.0, ctl::LimitReason::kSeparation});
    f.data[4] ^= 0x01;
    c.cycle({f});
    ++n;
  }
  EXPECT_GE(n, 3);
  EXPECT_LE(n, 4);
  EXPECT_EQ(c.robot->stop_reason(), StopReason::kLimitInvalid);
  EXPECT_EQ(c.robot->receiver().stats(ctl::MessageId::kSpeedLimit).corrupted,
            static_cast<std::uint64_t>(n));
  ASSERT_TRUE(c.last_status);
  EXPECT_EQ(c.last_status->stop_reason, StopReason::kLimitInvalid);
  EXPECT_EQ(c.last_status->limit_faults, n);
}

TEST(RobotController, MasqueradeAndFrozenSenderStop) {
  {
    Cell c;
    c.run_to(1.0, 100);
    ctl::GatewayTransmitter other_cell(0x57);
    for (int i = 0; i < 4; ++i)
      c.cycle({other_cell.speed_limit({1, 1, {}})});
    EXPECT_EQ(c.robot->mode(), ControllerMode::kProtectiveStop);
    EXPECT_EQ(c.robot->stop_reason(), StopReason::kLimitInvalid);
  }
  {
    Cell c;
    c.run_to(1.0, 100);
    const ctl::CanFrame frozen = c.gw.speed_limit({1.0, 1.0, ctl::LimitReason::kSeparation});
    for (int i = 0; i < 10; ++i)
      c.cycle({frozen});  // the first is new, then repetitions
    EXPECT_EQ(c.robot->mode(), ControllerMode::kProtectiveStop);
    EXPECT_EQ(c.robot->receiver().stats(ctl::MessageId::kSpeedLimit).repetitions, 9u);
  }
}

TEST(RobotController, ResumesOnlyAfterResumeCyclesOfValidLimits) {
  Cell c;
  c.run_to(1.0, 100);
  for (int i = 0; i < 5; ++i)
    c.nothing();
  ASSERT_EQ(c.robot->mode(), ControllerMode::kProtectiveStop);
  for (int i = 1; i < c.config.resume_cycles; ++i) {
    c.limit(1.0);
    EXPECT_EQ(c.robot->mode(), ControllerMode::kProtectiveStop) << i;
  }
  // A bad frame restarts the count.
  ctl::CanFrame bad = c.gw.speed_limit({1.0, 1.0, ctl::LimitReason::kSeparation});
  bad.data[0] ^= 0xFF;
  c.cycle({bad});
  for (int i = 1; i < c.config.resume_cycles; ++i)
    c.limit(1.0);
  EXPECT_EQ(c.robot->mode(), ControllerMode::kProtectiveStop);
  c.limit(1.0);
  EXPECT_EQ(c.robot->mode(), ControllerMode::kRunning);
  EXPECT_EQ(c.robot->stop_reason(), StopReason::kNone);
}

TEST(RobotController, AnswersConfigRequests) {
  Cell c;
  c.cycle({c.gw.config_request({42, ctl::ConfigItem::kStopping})});
  ASSERT_TRUE(c.last_config);
  EXPECT_EQ(c.last_config->token, 42);
  EXPECT_EQ(c.last_config->robot, ctl::RobotType::kStaubliRx160);
  EXPECT_NEAR(c.last_config->stop_time_s, c.config.stop_time_s, 1e-3);
}

TEST(RobotController, SendsJointStateEveryCycleStatusAndHeartbeatPeriodically) {
  Cell c;
  int status = 0, heartbeat = 0;
  for (int i = 0; i < 100; ++i) {
    const StepResult r = c.limit(1.0);
    EXPECT_EQ(r.frames[0].id, 0x180u);
    EXPECT_EQ(r.frames[1].id, 0x181u);
    for (const auto& f : r.frames) {
      status += f.id == 0x190u;
      heartbeat += f.id == 0x701u;
    }
  }
  EXPECT_EQ(status, 20);  // every 5 cycles; the change to running falls on cycle 5 (one frame)
  EXPECT_EQ(heartbeat, 10);
}

TEST(RobotController, CycleAllocatesNothing) {
  Cell c;
  c.run_to(1.0, 10);
  std::vector<ctl::CanFrame> frames;
  frames.reserve(1000);
  for (int i = 0; i < 1000; ++i)
    frames.push_back(c.gw.speed_limit({0.7, 1, {}}));
  test::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) {
    ++c.k;
    c.robot->on_frame(frames[static_cast<std::size_t>(i)], c.now() - 1);
    c.robot->step(c.now());
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(c.robot->mode(), ControllerMode::kRunning);
}

TEST(JointTrajectory, InterpolatesAndRepeats) {
  JointWaypoint a, b, d;
  a.t = 1;
  b.t = 3;
  b.q[0] = 2.0;
  d.t = 5;
  const JointTrajectory p({a, b, d});
  EXPECT_DOUBLE_EQ(p.period(), 4.0);
  EXPECT_DOUBLE_EQ(p.at(0.0)[0], 0.0);
  EXPECT_DOUBLE_EQ(p.at(1.0)[0], 1.0);
  EXPECT_DOUBLE_EQ(p.at(2.0)[0], 2.0);
  EXPECT_DOUBLE_EQ(p.at(3.0)[0], 1.0);
  EXPECT_DOUBLE_EQ(p.at(5.0)[0], 1.0);  // repeated
  EXPECT_THROW(JointTrajectory({}), std::invalid_argument);
  EXPECT_THROW(JointTrajectory({b, a}), std::invalid_argument);
}

}  // namespace
}  // namespace vigil::sim
