#include <gtest/gtest.h>

#include "firmware/camera_app/cli.hpp"

namespace vigil::firmware {
namespace {

std::string error_of(const std::vector<std::string>& args) {
  try {
    parse_cli(args);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Cli, ScenarioForm) {
  const CliOptions o =
      parse_cli({"--board", "b.yaml", "--scenario", "s.yaml", "--camera-id", "pmd1", "--gateway",
                 "127.0.0.1:5000", "--level", "3", "--frames", "10", "--no-pacing"});
  EXPECT_EQ(o.board, "b.yaml");
  EXPECT_EQ(o.scenario, "s.yaml");
  EXPECT_EQ(o.camera_id, "pmd1");
  EXPECT_EQ(o.gateway, "127.0.0.1:5000");
  EXPECT_EQ(o.level, 3);
  EXPECT_EQ(o.frames, 10u);
  EXPECT_FALSE(o.pacing);
}

TEST(Cli, CameraFileForm) {
  const CliOptions o = parse_cli(
      {"--board", "b", "--camera", "c.yaml", "--gateway", "localhost:1", "--node-id", "7"});
  EXPECT_EQ(o.camera_file, "c.yaml");
  EXPECT_EQ(o.node_id, 7);
  EXPECT_TRUE(o.pacing);
  EXPECT_FALSE(o.level.has_value());
}

TEST(Cli, ErrorsNameTheOption) {
  EXPECT_NE(error_of({"--scenario", "s", "--camera-id", "x", "--gateway", "h:1"}).find("--board"),
            std::string::npos);
  EXPECT_NE(error_of({"--board", "b", "--gateway", "h:1"}).find("exactly one"), std::string::npos);
  EXPECT_NE(error_of({"--board", "b", "--camera", "c", "--scenario", "s", "--gateway", "h:1"})
                .find("exactly one"),
            std::string::npos);
  EXPECT_NE(error_of({"--board", "b", "--scenario", "s", "--gateway", "h:1"}).find("--camera-id"),
            std::string::npos);
  EXPECT_NE(error_of({"--board", "b", "--camera", "c"}).find("--gateway"), std::string::npos);
  EXPECT_NE(error_of({"--board", "b", "--camera", "c", "--gateway", "h:1", "--level", "6"})
                .find("--level '6'"),
            std::string::npos);
  EXPECT_NE(error_of({"--board", "b", "--camera", "c", "--gateway", "h:1", "--frames", "x"})
                .find("--frames 'x'"),
            std::string::npos);
  EXPECT_NE(error_of({"--bored", "b"}).find("unknown option '--bored'"), std::string::npos);
  EXPECT_NE(error_of({"--board"}).find("missing value"), std::string::npos);
}

}  // namespace
}  // namespace vigil::firmware
