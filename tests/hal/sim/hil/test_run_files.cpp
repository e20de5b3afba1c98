// The gateway configuration vigil-hil writes for a run: read back with the workcell parser the
// gateway uses, a scenario's guarded volumes arrive unchanged (and none when it has none).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "hal/sim/hil/runner/run_files.hpp"
#include "hal/sim/scenario.hpp"
#include "shared/camera/camera_file.hpp"
#include "shared/config/yaml_reader.hpp"
#include "tests/hal/sim/sim_test_util.hpp"

namespace vigil::hil {
namespace {

const std::string kScenarios = std::string(VIGIL_SOURCE_DIR) + "/hal/sim/scenarios";

std::string demo_text() {
  std::ifstream f(kScenarios + "/demo.yaml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

cam::Workcell written_workcell(const sim::Scenario& sc, const std::filesystem::path& dir) {
  write_gateway_config(sc, dir, std::string(VIGIL_SOURCE_DIR) + "/boards/sim-host/board.yaml", 7700,
                       std::vector<int>(sc.cameras.size(), 3));
  const config::YamlNode root = config::YamlNode::load_file((dir / "gateway.yaml").string());
  return cam::parse_workcell(root.get("workcell"), dir.string());
}

TEST(RunFiles, GatewayConfigCarriesTheScenariosGuardedVolumes) {
  sim::test_util::TempDir dir("vigil_test_run_files_");
  const std::string mv = "monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}";
  std::string text = demo_text();
  const auto at = text.find(mv);
  ASSERT_NE(at, std::string::npos);
  const sim::Scenario plain = sim::parse_scenario(text, "demo.yaml", kScenarios);
  EXPECT_TRUE(written_workcell(plain, dir.path()).guarded_volumes.empty());

  text.insert(at + mv.size(),
              "\nguarded_volumes:\n  - {min: [-0.8, -0.8, 0], max: [0.8, 0.8, 0.5]}\n"
              "  - {min: [1.25, 1.25, 0], max: [1.95, 1.95, 0.75]}");
  const sim::Scenario guarded = sim::parse_scenario(text, "demo.yaml", kScenarios);
  ASSERT_EQ(guarded.guarded_volumes.size(), 2u);
  const cam::Workcell w = written_workcell(guarded, dir.path());
  ASSERT_EQ(w.guarded_volumes.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(w.guarded_volumes[i].min, guarded.guarded_volumes[i].min) << i;
    EXPECT_EQ(w.guarded_volumes[i].max, guarded.guarded_volumes[i].max) << i;
  }
}

}  // namespace
}  // namespace vigil::hil
