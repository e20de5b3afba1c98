// The gateway configuration: a good file is read whole; every error names file, line, key and
// reason and nothing starts.
#include "gateway/service/gateway_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "shared/config/error.hpp"

namespace vigil::gateway {
namespace {

const std::string kDir = std::string(VIGIL_SOURCE_DIR) + "/tests/gateway/service/configs";

std::string good_text() {
  std::ifstream f(kDir + "/gateway.yaml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string error_of(const std::string& text) {
  try {
    parse_gateway_config(text, "gw.yaml", kDir);
  } catch (const config::Error& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(GatewayConfig, ReadsTheExample) {
  const GatewayConfig g = load_gateway_config(kDir + "/gateway.yaml");
  EXPECT_EQ(g.listen.port, 0);
  EXPECT_DOUBLE_EQ(g.cycle_s, 0.01);
  ASSERT_EQ(g.cameras.size(), 2u);
  EXPECT_EQ(g.cameras[0].file.node_id, 1);
  EXPECT_EQ(g.cameras[0].level, 5);                  // overridden
  EXPECT_EQ(g.cameras[1].level, 3);                  // the camera file's
  EXPECT_EQ(g.cameras[0].capacity.max_objects, 64);  // sim-host board, pmd
  EXPECT_EQ(g.cameras[1].capacity.max_objects, 32);  // colour
  EXPECT_EQ(g.cameras[0].max_datagram, 1472u);
  EXPECT_EQ(g.controller.transport, Transport::kSlcan);
  EXPECT_EQ(g.controller.bitrate, 500000u);
  EXPECT_NE(g.controller.candump.find("configs/can.log"), std::string::npos);
  EXPECT_DOUBLE_EQ(g.fail_safe.recovery_s, 1.0);
  EXPECT_DOUBLE_EQ(g.ssm.max_tool_speed_mps, 2.0);
  EXPECT_GT(g.workcell.monitored_volume.max.z(), 2.9);
  EXPECT_TRUE(g.workcell.guarded_volumes.empty());  // optional
}

// Guarded volumes (gateway/fusion/FUSION.md) are read with the workcell, checked against it.
TEST(GatewayConfig, GuardedVolumes) {
  const std::string base = "robot_base: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
  const std::string guarded = replace(
      good_text(), base,
      base + "\n  guarded_volumes:\n    - {min: [-0.45, -0.35, 0], max: [0.35, 0.35, 0.45]}");
  const GatewayConfig g = parse_gateway_config(guarded, "gw.yaml", kDir);
  ASSERT_EQ(g.workcell.guarded_volumes.size(), 1u);
  EXPECT_DOUBLE_EQ(g.workcell.guarded_volumes[0].max.z(), 0.45);
  EXPECT_NE(
      error_of(replace(guarded, "0.45]}", "3.5]}"))
          .find("gw.yaml:10: workcell.guarded_volumes[0]: must lie inside the monitored volume"),
      std::string::npos)
      << error_of(replace(guarded, "0.45]}", "3.5]}"));
}

TEST(GatewayConfig, ErrorsNameFileLineKeyAndReason) {
  const std::string t = good_text();
  struct Case {
    std::string from, to, expect;
  };
  const Case cases[] = {
      {"listen: 127.0.0.1:0", "listen: 127.0.0.1", "gw.yaml:2: listen: listen '127.0.0.1'"},
      {"cycle_s: 0.01", "cycle_ms: 10", "gw.yaml:4: cycle_ms"},
      {"cycle_s: 0.01", "cycle_s: 5", "gw.yaml:4: cycle_s"},
      {"level: 5}", "level: 6}", "gw.yaml:11: cameras[0].level"},
      {"cameras/col1.yaml", "cameras/nope.yaml", "camera file not found"},
      {"cameras/col1.yaml", "cameras/pmd1.yaml", "node_id 1 of"},
      {"node_id: 0", "node_id: 3", "is the gateway's node_id"},
      {"transport: slcan", "transport: ethercat", "gw.yaml:25: controller.transport"},
      {"bitrate: 500000", "bitrate: 400000", "not a CAN bit rate"},
      {"recovery_s: 1.0", "recovery_s: -1", "fail_safe.recovery_s"},
      {"camera_board: ../../../../boards/sim-host/board.yaml", "camera_board: nope.yaml",
       "board file not found"},
      {"max_tool_speed_mps: 2.0", "max_tool_speed: 2.0", "max_tool_speed"},
      {"robot_urdf: ../../../../shared", "robot_urdf: ../shared", "URDF file not found"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(replace(t, c.from, c.to));
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.to << " -> '" << e << "'";
  }
  EXPECT_NE(error_of("listen: [1, 2\n").find("gw.yaml:"), std::string::npos);
}

TEST(GatewayConfig, MissingFileIsNamed) {
  try {
    load_gateway_config("/nonexistent/gw.yaml");
    FAIL();
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/gw.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace vigil::gateway
