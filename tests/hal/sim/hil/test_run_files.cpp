// The gateway configuration and camera files vigil-hil writes for a run: read back with the
// parsers the gateway uses, a scenario's guarded volumes arrive unchanged in both (and none when
// it has none): the gateway refuses a camera file whose workcell is not its own.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "hal/sim/hil/runner/run_files.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/world.hpp"
#include "shared/camera/calibration_digest.hpp"
#include "shared/camera/camera_file.hpp"
#include "shared/camera/workcell_digest.hpp"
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

// The demo scenario with `guards` (YAML list items, each "  - {min: .., max: ..}") after its
// monitored volume; none when empty.
sim::Scenario demo_with_guards(const std::string& guards) {
  const std::string mv = "monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}";
  std::string text = demo_text();
  const auto at = text.find(mv);
  EXPECT_NE(at, std::string::npos);
  if (at != std::string::npos && !guards.empty())
    text.insert(at + mv.size(), "\nguarded_volumes:\n" + guards);
  return sim::parse_scenario(text, "demo.yaml", kScenarios);
}

cam::Workcell written_workcell(const sim::Scenario& sc, const std::filesystem::path& dir) {
  write_gateway_config(sc, dir, std::string(VIGIL_SOURCE_DIR) + "/boards/sim-host/board.yaml", 7700,
                       std::vector<int>(sc.cameras.size(), 3));
  const config::YamlNode root = config::YamlNode::load_file((dir / "gateway.yaml").string());
  return cam::parse_workcell(root.get("workcell"), dir.string());
}

TEST(RunFiles, GatewayConfigCarriesTheScenariosGuardedVolumes) {
  sim::test_util::TempDir dir("vigil_test_run_files_");
  const sim::Scenario plain = demo_with_guards("");
  EXPECT_TRUE(written_workcell(plain, dir.path()).guarded_volumes.empty());

  const sim::Scenario guarded = demo_with_guards(
      "  - {min: [-0.8, -0.8, 0], max: [0.8, 0.8, 0.5]}\n"
      "  - {min: [1.25, 1.25, 0], max: [1.95, 1.95, 0.75]}");
  ASSERT_EQ(guarded.guarded_volumes.size(), 2u);
  const cam::Workcell w = written_workcell(guarded, dir.path());
  ASSERT_EQ(w.guarded_volumes.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(w.guarded_volumes[i].min, guarded.guarded_volumes[i].min) << i;
    EXPECT_EQ(w.guarded_volumes[i].max, guarded.guarded_volumes[i].max) << i;
  }
}

TEST(RunFiles, CameraFilesCarryTheScenariosGuardedVolumes) {
  sim::test_util::TempDir dir("vigil_test_run_files_cams_");
  const sim::Scenario guarded =
      demo_with_guards("  - {min: [-0.8, -0.8, 0], max: [0.8, 0.8, 0.5]}");
  ASSERT_EQ(guarded.guarded_volumes.size(), 1u);
  write_run_files(guarded, dir.path(),
                  std::string(VIGIL_SOURCE_DIR) + "/boards/sim-host/board.yaml", 7700);
  for (const auto& c : guarded.cameras) {
    const cam::CameraFile f =
        cam::load_camera_file((dir.path() / "cameras" / c.id / "camera.yaml").string());
    ASSERT_TRUE(f.workcell.has_value()) << c.id;
    ASSERT_EQ(f.workcell->guarded_volumes.size(), 1u) << c.id;
    EXPECT_EQ(f.workcell->guarded_volumes[0].min, guarded.guarded_volumes[0].min) << c.id;
    EXPECT_EQ(f.workcell->guarded_volumes[0].max, guarded.guarded_volumes[0].max) << c.id;
    EXPECT_EQ(f.workcell->monitored_volume.max, guarded.monitored_volume.max) << c.id;
  }
}

// The digest each camera sends (PROTOCOL.md 5.5.1) must be the gateway's: vigil-cam --scenario
// digests the scenario's workcell, the gateway its gateway.yaml; the camera files too. With a
// rotated, offset base (written as a 4 x 4 matrix, read back) and two guards.
TEST(RunFiles, EveryFileDigestsToTheWorkcellAndCalibrationTheCamerasRun) {
  sim::test_util::TempDir dir("vigil_test_run_files_digest_");
  std::string text = demo_text();
  const std::string base = "base: {position: [0, 0, 0], rpy: [0, 0, 0]}";
  const auto at = text.find(base);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, base.size(), "base: {position: [0.1, -0.05, 0.02], rpy: [0.01, -0.02, 0.7]}");
  const std::string mv = "monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}";
  text.insert(text.find(mv) + mv.size(),
              "\nguarded_volumes:\n  - {min: [1.25, 1.25, 0], max: [1.95, 1.95, 0.75]}\n"
              "  - {min: [-0.8, -0.8, 0], max: [0.8, 0.8, 0.5]}");
  const sim::Scenario sc = sim::parse_scenario(text, "demo.yaml", kScenarios);
  // What vigil-cam --scenario digests (camera_setup.cpp).
  const std::uint32_t cam_digest = cam::workcell_digest(sim::workcell_of(sc));
  EXPECT_EQ(cam::workcell_digest(written_workcell(sc, dir.path())), cam_digest);
  write_run_files(sc, dir.path(), std::string(VIGIL_SOURCE_DIR) + "/boards/sim-host/board.yaml",
                  7700);
  for (const auto& c : sc.cameras) {
    const cam::CameraFile f =
        cam::load_camera_file((dir.path() / "cameras" / c.id / "camera.yaml").string());
    ASSERT_TRUE(f.workcell.has_value()) << c.id;
    EXPECT_EQ(cam::workcell_digest(*f.workcell), cam_digest) << c.id;
  }
  // Each camera file (the gateway's copy) has the calibration of the simulated camera that
  // vigil-cam --scenario runs (camera_setup.cpp: the world's model), so their digests agree.
  const sim::World world(sc);
  for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
    const cam::CameraFile f =
        cam::load_camera_file((dir.path() / "cameras" / sc.cameras[i].id / "camera.yaml").string());
    EXPECT_EQ(cam::calibration_digest(f.model), cam::calibration_digest(world.cameras()[i]))
        << sc.cameras[i].id;
  }
  // And the base is not the identity, so its rows count.
  cam::Workcell plain_base = sim::workcell_of(sc);
  plain_base.robot_base =
      sim::parse_scenario(demo_text(), "demo.yaml", kScenarios).robot.base_to_world;
  EXPECT_NE(cam::workcell_digest(plain_base), cam_digest);
}

}  // namespace
}  // namespace vigil::hil
