// The gateway configuration: a good file is read whole; every error names file, line, key and
// reason and nothing starts.
#include "gateway/service/gateway_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "shared/camera/workcell_digest.hpp"
#include "shared/config/error.hpp"

namespace vigil::gateway {
namespace {

const std::string kDir = std::string(VIGIL_SOURCE_DIR) + "/tests/gateway/service/configs";

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string good_text() {
  return read_text(kDir + "/gateway.yaml");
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
  EXPECT_NE(g.workcell_digest, 0u);  // what each camera's status must carry
  EXPECT_EQ(g.workcell_digest, cam::workcell_digest(g.workcell));
  EXPECT_TRUE(g.workcell.guarded_volumes.empty());  // optional
}

// A copy of the example's camera file `name` (cameras/NAME.yaml) in the test's temporary folder,
// its URDF path made absolute and `edit` applied (from -> to, or appended when from is empty);
// returns its path.
std::string camera_copy(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = read_text(kDir + "/cameras/" + name + ".yaml");
  text = replace(text, "robot_urdf: \"../../../../../shared",
                 "robot_urdf: \"" + std::string(VIGIL_SOURCE_DIR) + "/shared");
  if (from == "<cut workcell>") {
    text = text.substr(0, text.find("workcell:"));
  } else {
    text = from.empty() ? text + to : replace(text, from, to);
  }
  // Per test: CTest runs the tests of this file in parallel processes.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string path = ::testing::TempDir() + "vigil_gw_cfg_" + test + "_" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

const std::string kGuard = "    - {min: [-0.45, -0.35, 0], max: [0.35, 0.35, 0.45]}\n";

// The example with both camera files replaced by copies (edited as camera_copy).
std::string with_cameras(const std::string& text, const std::string& from, const std::string& to) {
  std::string t = replace(text, "cameras/pmd1.yaml", camera_copy("pmd1", from, to));
  return replace(t, "cameras/col1.yaml", camera_copy("col1", from, to));
}

// Guarded volumes (gateway/fusion/FUSION.md) are read with the workcell, checked against it, and
// must be the cameras' own (their level-5 distance leaves the same boxes out).
TEST(GatewayConfig, GuardedVolumes) {
  const std::string base = "robot_base: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
  const std::string guarded = replace(
      good_text(), base, base + "\n  guarded_volumes:\n" + kGuard.substr(0, kGuard.size() - 1));
  const std::string both = with_cameras(guarded, "", "  guarded_volumes:\n" + kGuard);
  const GatewayConfig g = parse_gateway_config(both, "gw.yaml", kDir);
  ASSERT_EQ(g.workcell.guarded_volumes.size(), 1u);
  EXPECT_DOUBLE_EQ(g.workcell.guarded_volumes[0].max.z(), 0.45);
  ASSERT_EQ(g.cameras[0].file.workcell->guarded_volumes.size(), 1u);
  EXPECT_NE(
      error_of(replace(both, "0.45]}", "3.5]}"))
          .find("gw.yaml:10: workcell.guarded_volumes[0]: must lie inside the monitored volume"),
      std::string::npos)
      << error_of(replace(both, "0.45]}", "3.5]}"));
}

// A camera file's workcell that is not the gateway's is refused, naming the camera entry, the
// camera file and the key: the gateway alone guarded, the camera alone guarded, another box, a
// smaller monitored volume, another robot base, another robot model, no workcell at all. The
// same guards in another order, and the same URDF at another path, are the same workcell.
TEST(GatewayConfig, CameraWorkcellsMustBeTheGateways) {
  const std::string base = "robot_base: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
  const std::string guarded = replace(
      good_text(), base, base + "\n  guarded_volumes:\n" + kGuard.substr(0, kGuard.size() - 1));
  // The URDF at another path, as it is and with one link renamed.
  const std::string source_urdf =
      std::string(VIGIL_SOURCE_DIR) + "/shared/robot/urdf/staubli_rx160.urdf";
  const std::string urdf = read_text(source_urdf);
  const std::string prefix = ::testing::TempDir() + "vigil_gw_cfg_workcells_";
  std::ofstream(prefix + "same.urdf") << urdf;
  const auto link = urdf.find("<link name=\"");
  ASSERT_NE(link, std::string::npos);
  std::ofstream(prefix + "other.urdf") << std::string(urdf).insert(link + 12, "x");
  struct Case {
    std::string gateway, from, to, key;
  };
  const Case cases[] = {
      {guarded, "", "", "guarded_volumes"},
      {good_text(), "", "  guarded_volumes:\n" + kGuard, "guarded_volumes"},
      {guarded, "", "  guarded_volumes:\n    - {min: [-0.45, -0.35, 0], max: [0.35, 0.35, 0.5]}\n",
       "guarded_volumes"},
      {good_text(), "max: [2, 2, 3]", "max: [2, 2, 2.5]", "monitored_volume"},
      {good_text(), "    - [1, 0, 0, 0]\n", "    - [1, 0, 0, 0.1]\n", "robot_base"},
      {good_text(), source_urdf, prefix + "other.urdf", "robot_urdf"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(with_cameras(c.gateway, c.from, c.to));
    EXPECT_NE(e.find("cameras[0].file: "), std::string::npos) << c.key << ": " << e;
    EXPECT_NE(
        e.find("_pmd1.yaml: workcell." + c.key + " differs from the gateway's workcell." + c.key),
        std::string::npos)
        << c.key << ": " << e;
  }
  const std::string none = error_of(with_cameras(good_text(), "<cut workcell>", ""));
  EXPECT_NE(none.find("_pmd1.yaml: no workcell block"), std::string::npos) << none;
  // Accepted: the same URDF elsewhere; two guards in the other order.
  EXPECT_EQ(error_of(with_cameras(good_text(), source_urdf, prefix + "same.urdf")), "");
  const std::string other_guard = "    - {min: [1, 1, 0], max: [1.5, 1.5, 1]}\n";
  const std::string two = replace(
      good_text(), base,
      base + "\n  guarded_volumes:\n" + kGuard + other_guard.substr(0, other_guard.size() - 1));
  EXPECT_EQ(error_of(with_cameras(two, "", "  guarded_volumes:\n" + other_guard + kGuard)), "");
  // Refused by the digest the camera will send (PROTOCOL.md 5.5.1), which the set comparison
  // lets through: {A, A, B} against {A, B, B}.
  const std::string aab = replace(good_text(), base,
                                  base + "\n  guarded_volumes:\n" + kGuard + kGuard +
                                      other_guard.substr(0, other_guard.size() - 1));
  const std::string twice =
      error_of(with_cameras(aab, "", "  guarded_volumes:\n" + kGuard + other_guard + other_guard));
  EXPECT_NE(twice.find("_pmd1.yaml: the workcell's digest (PROTOCOL.md 5.5.1) differs"),
            std::string::npos)
      << twice;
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
