// RobotSimLoop with a ManualClock over the SocketCAN frame path (a socketpair carrying struct
// can_frame): frames are taken in with their arrival time, one step per cycle deadline, joint
// state goes out every cycle, the watchdog stops the robot when the gateway falls silent, and a
// closed link is reported once while the controller keeps cycling into its protective stop.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <vector>

#include "hal/can/socketcan_transport.hpp"
#include "hal/posix/manual_clock.hpp"
#include "hal/sim/controller/robot_sim_loop.hpp"
#include "shared/controller/gateway_end.hpp"

namespace vigil::sim {
namespace {

constexpr std::uint64_t kCycle = 10'000'000;

std::vector<JointWaypoint> program() {
  JointWaypoint a, b;
  b.t = 10;
  b.q[0] = 1.0;
  return {a, b};
}

struct Rig {
  JointTrajectory trajectory{program()};
  posix::ManualClock clock{1'000'000'000};
  std::unique_ptr<hal::SocketCanTransport> robot_side, gateway_side;
  std::unique_ptr<RobotController> robot;
  std::unique_ptr<RobotSimLoop> loop;
  ctl::GatewayTransmitter gw;
  ctl::GatewayReceiver gw_rx{ctl::GatewayRxConfig{}};
  int joint_samples = 0;

  Rig() {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    robot_side = hal::SocketCanTransport::from_fd(sv[0], "robot");
    gateway_side = hal::SocketCanTransport::from_fd(sv[1], "gateway");
    robot = std::make_unique<RobotController>(RobotSimConfig{}, trajectory, clock.now_ns());
    loop = std::make_unique<RobotSimLoop>(*robot, *robot_side, clock, kCycle);
  }
  CycleReport cycle(bool send_limit) {
    if (send_limit) {
      EXPECT_EQ(gateway_side->send(gw.speed_limit({1.0, 1.0, ctl::LimitReason::kSeparation})),
                hal::CanStatus::kOk);
    }
    const CycleReport r = loop->run_cycle();
    ctl::CanFrame f;
    while (gateway_side->receive(f, 0) == hal::CanStatus::kOk) {
      const ctl::GatewayRx g = gw_rx.receive(f, clock.now_ns());
      EXPECT_EQ(g.fault, ctl::E2EFault::kNone);
      joint_samples += g.kind == ctl::GatewayRx::Kind::kJointState;
    }
    return r;
  }
};

TEST(RobotSimLoop, StepsOncePerCycleDeadlineOnTheInjectedClock) {
  Rig rig;
  const std::uint64_t t0 = rig.clock.now_ns();
  for (int i = 1; i <= 50; ++i) {
    const CycleReport r = rig.cycle(true);
    EXPECT_EQ(r.now_ns, t0 + static_cast<std::uint64_t>(i) * kCycle);
    EXPECT_EQ(r.send_failures, 0u);
  }
  EXPECT_EQ(rig.joint_samples, 50);
  EXPECT_EQ(rig.robot->mode(), ctl::ControllerMode::kRunning);
  EXPECT_EQ(rig.robot->receiver().stats(ctl::MessageId::kSpeedLimit).accepted, 50u);
  EXPECT_EQ(rig.loop->overruns(), 0u);
}

TEST(RobotSimLoop, SilenceStopsTheRobotAndALateCycleIsAnOverrun) {
  Rig rig;
  for (int i = 0; i < 20; ++i)
    rig.cycle(true);
  int n = 0;
  while (rig.robot->mode() == ctl::ControllerMode::kRunning && n < 20) {
    rig.cycle(false);
    ++n;
  }
  EXPECT_GE(n, 3);
  EXPECT_LE(n, 4);
  EXPECT_EQ(rig.robot->stop_reason(), ctl::StopReason::kLimitTimeout);
  rig.clock.advance(5 * kCycle);  // the process was late
  rig.cycle(false);
  EXPECT_EQ(rig.loop->overruns(), 1u);
}

TEST(RobotSimLoop, ClosedLinkIsReportedOnceAndTheWatchdogStops) {
  Rig rig;
  for (int i = 0; i < 20; ++i)
    rig.cycle(true);
  rig.gateway_side.reset();  // the gateway goes away
  int closed_reports = 0;
  for (int i = 0; i < 10; ++i)
    closed_reports += rig.loop->run_cycle().link_closed;
  EXPECT_EQ(closed_reports, 1);
  EXPECT_TRUE(rig.loop->link_closed());
  EXPECT_EQ(rig.robot->mode(), ctl::ControllerMode::kProtectiveStop);
}

}  // namespace
}  // namespace vigil::sim
