// The message set against vigil.dbc as an independent reader sees it (dbc_reference.py: its own
// DBC parser and bitwise CRC-8, written from the DBC and CONTROLLER_LINK.md): every message's id,
// data-id code, cycle time and sender match the code's table, and frames our transmitters
// produced decode, by the DBC's signal definitions, to the values we encoded, with a CRC that
// the reference recomputes.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <unistd.h>

#include "shared/controller/controller_end.hpp"
#include "shared/controller/gateway_end.hpp"

namespace vigil::ctl {
namespace {

std::string hex(const CanFrame& f) {
  char b[17];
  for (int i = 0; i < 8; ++i)
    std::snprintf(b + 2 * i, 3, "%02x", f.data[i]);
  return b;
}

void frame(std::ofstream& out, MessageId m, const CanFrame& f, int link, const std::string& kv) {
  char id[8];
  std::snprintf(id, sizeof id, "%x", f.id);
  out << "FRAME " << info(m).name << ' ' << id << ' ' << hex(f) << ' ' << link << ' '
      << info(m).name << "_Counter=" << int{e2e_counter(f)} << ' ' << kv << '\n';
}

TEST(DbcOracle, IndependentReaderDecodesOurFrames) {
  char tmpl[] = "/tmp/vigil_dbc_frames_XXXXXX";
  const int fd = mkstemp(tmpl);
  ASSERT_GE(fd, 0);
  close(fd);
  {
    std::ofstream out(tmpl);
    for (const MessageInfo& m : kMessages) {
      char id[8];
      std::snprintf(id, sizeof id, "%x", m.can_id);
      out << "MSG " << m.name << ' ' << id << ' ' << int{m.data_code} << ' ' << m.cycle_ms << ' '
          << (m.from_gateway ? "Gateway" : "Controller") << '\n';
    }
    for (const int link : {0x56, 0x01}) {
      const auto l = static_cast<std::uint8_t>(link);
      GatewayTransmitter g(l);
      ControllerTransmitter c(l);
      for (int i = 0; i < 20; ++i) {  // counters wrap
        frame(out, MessageId::kSpeedLimit,
              g.speed_limit({0.0517 * i, 0.25 * i, LimitReason::kCameraTimeout}), link,
              "Override=" + std::to_string(0.0517 * i) +
                  " MaxToolSpeed=" + std::to_string(0.25 * i) + " LimitReason=CameraTimeout");
      }
      frame(out, MessageId::kConfigRequest, g.config_request({77, ConfigItem::kStopping}), link,
            "RequestToken=77 RequestItem=Stopping");
      JointState q;
      q.q = {0.0, -1.5, 2.6179, 4.71, -1.8326, -4.71};
      const auto js = c.joint_state(q);
      frame(out, MessageId::kJointStateA, js[0], link, "Joint1=0 Joint2=-1.5 Joint3=2.6179");
      frame(out, MessageId::kJointStateB, js[1], link, "Joint4=4.71 Joint5=-1.8326 Joint6=-4.71");
      frame(out, MessageId::kControllerStatus,
            c.status({ControllerMode::kProtectiveStop, StopReason::kLimitTimeout,
                      WatchdogState::kExpired, 12, 0.3}),
            link,
            "Mode=ProtectiveStop StopReason=LimitTimeout WatchdogState=Expired LimitFaults=12 "
            "AppliedOverride=0.3");
      frame(out, MessageId::kConfigResponse,
            c.config_response({77, RobotType::kStaubliRx160, 0.45, 0.6}), link,
            "ResponseToken=77 RobotType=StaubliRX160 StopTime=0.45 StopDistance=0.6");
      frame(out, MessageId::kHeartbeat, c.heartbeat({NodeState::kOperational, 123456}), link,
            "NodeState=Operational Uptime=123.456");
    }
  }
  const std::string cmd = std::string("/usr/bin/python3 '") + VIGIL_SOURCE_DIR +
                          "/tests/shared/controller/dbc_reference.py' '" + VIGIL_SOURCE_DIR +
                          "/shared/controller/vigil.dbc' '" + tmpl + "'";
  const int rc = std::system(cmd.c_str());
  std::remove(tmpl);
  EXPECT_EQ(rc, 0) << cmd;
}

}  // namespace
}  // namespace vigil::ctl
