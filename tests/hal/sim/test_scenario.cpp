// Scenario loading: the shipped demo loads, and every kind of bad input gives a config::Error with
// the exact "file:line: key: reason" shape (the line is found in the test text independently).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "hal/sim/scenario.hpp"
#include "shared/config/error.hpp"
#include "shared/config/yaml_reader.hpp"
#include "tests/hal/sim/sim_test_util.hpp"

namespace vigil::sim {
namespace {

namespace fs = std::filesystem;

// Two revolute joints with known limits and speeds; collision: a cylinder and a sphere.
constexpr const char* kTwoLinkUrdf = R"(<?xml version="1.0"?>
<robot name="two_link">
  <link name="base">
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="l1">
    <collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.05" length="0.5"/></geometry></collision>
  </link>
  <link name="l2">
    <collision><origin xyz="0 0 0.2"/><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" velocity="2" effort="10"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="2" velocity="1" effort="10"/>
  </joint>
</robot>
)";

// A valid scenario; tests break one thing at a time.
constexpr const char* kBase = R"(duration_s: 2.0
seed: 7
monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}
background:
  - {id: floor, min: [-2, -2, -0.05], max: [2, 2, 0], textured: true}
  - {id: table, center: [1, 1, 0.4], size: [0.6, 0.4, 0.8], albedo: [1, 0, 0.5], reflectivity: 0.2}
robot:
  urdf: two_link.urdf
  base: {position: [0, 0, 0], rpy: [0, 0, 0]}
  trajectory:
    - {t: 0, q: [0, 0]}
    - {t: 1, q: [1, 0.5]}
cameras:
  - id: pmd1
    type: pmd
    position: [1.5, 1.5, 2.5]
    look_at: [0, 0, 0.5]
    fps: 10
    level: 3
  - id: col1
    type: colour
    position: [-1.5, 1.5, 2.5]
    rpy: [3.14159, 0, 0]
    fps: 30
    level: 5
  - id: pmd2
    type: pmd
    position: [1.5, -1.5, 2.5]
    look_at: [0, 0, 0.5]
    intrinsics: {fx: 200, fy: 210, k1: -0.1}
    fps: 5
    level: 0
objects:
  - {id: person, shape: human, path: [{t: 0, xyz: [-1, -1, 0]}, {t: 1, xyz: [-0.5, -0.5, 0]}]}
  - {id: crate, shape: box, size: [0.4, 0.3, 0.2], path: [{t: 0, xyz: [1, 0, 0]}]}
  - {id: ball, shape: sphere, radius: 0.1, path: [{t: 0, xyz: [0, 1, 0.5]}]}
  - {id: drum, shape: cylinder, radius: 0.3, height: 0.9, path: [{t: 0, xyz: [0, -1, 0]}]}
)";

class ScenarioTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_.write("two_link.urdf", kTwoLinkUrdf); }

  Scenario parse(const std::string& text) const {
    return parse_scenario(text, "test.yaml", dir_.path());
  }

  // The 1-based line of the only line of `text` containing `marker`.
  static int line_of(const std::string& text, const std::string& marker) {
    const auto pos = text.find(marker);
    EXPECT_NE(pos, std::string::npos) << marker;
    EXPECT_EQ(text.find(marker, pos + 1), std::string::npos) << "marker not unique: " << marker;
    return 1 +
           static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
  }

  // kBase with `from` replaced by `to` (which must occur exactly once).
  static std::string edited(const std::string& from, const std::string& to) {
    std::string s = kBase;
    const auto pos = s.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    EXPECT_EQ(s.find(from, pos + 1), std::string::npos) << "not unique: " << from;
    if (pos != std::string::npos) s.replace(pos, from.size(), to);
    return s;
  }

  // The message parsing `text` throws (empty when it does not throw).
  std::string error_of(const std::string& text) const {
    try {
      parse(text);
    } catch (const config::Error& e) {
      return e.what();
    }
    return "";
  }

  test_util::TempDir dir_{"vigil_test_scenario_"};
};

TEST(DemoScenario, Loads) {
  const Scenario s = load_scenario(fs::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios/demo.yaml");
  EXPECT_DOUBLE_EQ(s.duration_s, 20.0);
  ASSERT_EQ(s.cameras.size(), 4u);
  int pmd = 0;
  int colour = 0;
  for (const CameraSpec& c : s.cameras) {
    (c.type == cam::SensorType::kPmd ? pmd : colour)++;
    EXPECT_LE(c.fps, max_fps(c.type));
    EXPECT_GT(c.position.z(), 2.5);  // upper corners
    EXPECT_GT(std::abs(c.position.x()), 1.5);
    EXPECT_GT(std::abs(c.position.y()), 1.5);
    ASSERT_TRUE(c.look_at.has_value());
  }
  EXPECT_EQ(pmd, 2);
  EXPECT_EQ(colour, 2);
  EXPECT_EQ(s.cameras[0].level, 3);
  EXPECT_EQ(s.cameras[1].level, 5);
  EXPECT_EQ(s.cameras[2].level, 3);
  EXPECT_EQ(s.cameras[3].level, 5);
  EXPECT_EQ(s.robot.model.dof, 6);
  EXPECT_TRUE(fs::is_regular_file(s.robot.urdf));
  EXPECT_GE(s.robot.trajectory.size(), 3u);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].shape, ObjectShape::kHuman);
  EXPECT_EQ(s.objects[1].shape, ObjectShape::kBox);
  EXPECT_TRUE(s.monitored_volume.contains(geo::Vec3(1.9, -1.9, 2.9)));
  EXPECT_TRUE(s.monitored_volume.contains(geo::Vec3(-1.9, 1.9, 0.1)));
}

// The schema document's example must stay a valid scenario.
TEST(ScenarioDoc, ExampleParses) {
  std::ifstream in(fs::path(VIGIL_SOURCE_DIR) / "hal/sim/SCENARIO.md");
  const std::string doc{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::string start = "## Example\n\n```yaml\n";
  const auto a = doc.find(start);
  ASSERT_NE(a, std::string::npos);
  const auto b = doc.find("```", a + start.size());
  ASSERT_NE(b, std::string::npos);
  const std::string example = doc.substr(a + start.size(), b - a - start.size());
  const Scenario s = parse_scenario(example, "SCENARIO.md example",
                                    fs::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios");
  EXPECT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.robot.model.dof, 6);
}

TEST_F(ScenarioTest, ValidScenarioHasTheValuesWritten) {
  const Scenario s = parse(kBase);
  EXPECT_EQ(s.source, "test.yaml");
  EXPECT_DOUBLE_EQ(s.duration_s, 2.0);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.monitored_volume.min, geo::Vec3(-2, -2, 0));
  EXPECT_EQ(s.monitored_volume.max, geo::Vec3(2, 2, 3));

  ASSERT_EQ(s.background.size(), 2u);
  EXPECT_TRUE(s.background[0].material.textured);
  EXPECT_EQ(s.background[1].box.min, geo::Vec3(0.7, 0.8, 0.0));  // center - size / 2
  EXPECT_EQ(s.background[1].box.max, geo::Vec3(1.3, 1.2, 0.8));
  EXPECT_EQ(s.background[1].material.albedo[0], 255);  // albedo fractions -> 8 bit
  EXPECT_EQ(s.background[1].material.albedo[1], 0);
  EXPECT_EQ(s.background[1].material.albedo[2], 128);
  EXPECT_FLOAT_EQ(s.background[1].material.reflectivity, 0.2f);
  EXPECT_FALSE(s.background[1].material.textured);

  EXPECT_EQ(s.robot.urdf, (dir_.path() / "two_link.urdf").lexically_normal());
  EXPECT_EQ(s.robot.model.dof, 2);
  ASSERT_EQ(s.robot.trajectory.size(), 2u);
  EXPECT_DOUBLE_EQ(s.robot.trajectory[1].t, 1.0);
  EXPECT_DOUBLE_EQ(s.robot.trajectory[1].q[0], 1.0);
  EXPECT_DOUBLE_EQ(s.robot.trajectory[1].q[1], 0.5);

  ASSERT_EQ(s.cameras.size(), 3u);
  EXPECT_EQ(s.cameras[0].id, "pmd1");
  EXPECT_EQ(s.cameras[1].type, cam::SensorType::kColour);
  EXPECT_FALSE(s.cameras[1].look_at.has_value());
  ASSERT_TRUE(s.cameras[1].rpy.has_value());
  EXPECT_DOUBLE_EQ(s.cameras[1].rpy->x(), 3.14159);
  EXPECT_DOUBLE_EQ(s.cameras[2].fps, 5.0);
  EXPECT_EQ(s.cameras[2].level, 0);
  EXPECT_EQ(s.cameras[2].intrinsics.fx, 200.0);
  EXPECT_EQ(s.cameras[2].intrinsics.fy, 210.0);
  EXPECT_EQ(s.cameras[2].intrinsics.k1, -0.1);
  EXPECT_FALSE(s.cameras[2].intrinsics.cx.has_value());
  EXPECT_FALSE(s.cameras[2].intrinsics.width.has_value());

  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(s.objects[0].shape, ObjectShape::kHuman);
  EXPECT_DOUBLE_EQ(s.objects[0].radius, 0.25);  // the fixed human of issue 2
  EXPECT_DOUBLE_EQ(s.objects[0].height, 1.8);
  ASSERT_EQ(s.objects[0].path.size(), 2u);
  EXPECT_EQ(s.objects[0].path[1].xyz, geo::Vec3(-0.5, -0.5, 0));
  EXPECT_EQ(s.objects[1].size, geo::Vec3(0.4, 0.3, 0.2));
  EXPECT_DOUBLE_EQ(s.objects[2].radius, 0.1);
  EXPECT_DOUBLE_EQ(s.objects[3].radius, 0.3);
  EXPECT_DOUBLE_EQ(s.objects[3].height, 0.9);
}

TEST_F(ScenarioTest, RelativeUrdfPathIsResolvedAgainstTheScenarioFolder) {
  fs::create_directories(dir_.path() / "scenarios");
  std::string text = edited("urdf: two_link.urdf", "urdf: ../two_link.urdf");
  dir_.write("scenarios/s.yaml", text);
  const Scenario s = load_scenario(dir_.path() / "scenarios/s.yaml");
  EXPECT_EQ(fs::weakly_canonical(s.robot.urdf),
            fs::weakly_canonical(dir_.path() / "two_link.urdf"));
  EXPECT_EQ(s.robot.model.dof, 2);
}

TEST_F(ScenarioTest, MissingKey) {
  EXPECT_EQ(error_of(edited("seed: 7\n", "")), "test.yaml: seed: missing required key");
  const std::string t = edited("    fps: 10\n", "");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "id: pmd1")) +
                             ": cameras[0].fps: missing required key");
  const std::string u = edited("  urdf: two_link.urdf\n", "");
  EXPECT_EQ(error_of(u), "test.yaml:" + std::to_string(line_of(u, "robot:")) +
                             ": robot.urdf: missing required key");
}

TEST_F(ScenarioTest, WrongType) {
  EXPECT_EQ(error_of(edited("duration_s: 2.0", "duration_s: two")),
            "test.yaml:1: duration_s: expected a number, got 'two'");
  EXPECT_EQ(error_of(edited("seed: 7", "seed: \"7\"")),
            "test.yaml:2: seed: expected a non-negative integer, got the quoted string '7'");
  EXPECT_EQ(error_of(edited("seed: 7", "seed: 7.5")),
            "test.yaml:2: seed: expected a non-negative integer, got '7.5'");
  EXPECT_EQ(error_of(edited("monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}",
                            "monitored_volume: [1, 2]")),
            "test.yaml:3: monitored_volume: expected a mapping of keys, got a sequence of 2 items");
  const std::string t = edited("textured: true}", "textured: yes}");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "textured: yes")) +
                             ": background[0].textured: expected true or false, got 'yes'");
  const std::string c = edited("position: [-1.5, 1.5, 2.5]", "position: [-1.5, up, 2.5]");
  EXPECT_EQ(error_of(c), "test.yaml:" + std::to_string(line_of(c, "up, 2.5")) +
                             ": cameras[1].position[1]: expected a number, got 'up'");
  EXPECT_EQ(error_of(edited("duration_s: 2.0", "duration_s: .inf")),
            "test.yaml:1: duration_s: expected a number, got '.inf'");
}

TEST_F(ScenarioTest, WrongCountNamesKeyAndLine) {
  const std::string t = edited("position: [1.5, -1.5, 2.5]", "position: [1.5, -1.5]");
  const int line = line_of(t, "position: [1.5, -1.5]");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line) +
                             ": cameras[2].position: expected 3 numbers, got 2");
  try {
    parse(t);
    FAIL() << "no error";
  } catch (const config::Error& e) {
    EXPECT_EQ(e.file(), "test.yaml");
    EXPECT_EQ(e.line(), line);
    EXPECT_EQ(e.key(), "cameras[2].position");
    EXPECT_EQ(e.reason(), "expected 3 numbers, got 2");
  }
  const std::string s = edited("position: [1.5, -1.5, 2.5]", "position: 1.5");
  EXPECT_EQ(error_of(s), "test.yaml:" + std::to_string(line_of(s, "position: 1.5")) +
                             ": cameras[2].position: expected 3 numbers, got '1.5'");
  const std::string e = edited(
      "  trajectory:\n    - {t: 0, q: [0, 0]}\n    - {t: 1, q: [1, 0.5]}\n", "  trajectory: []\n");
  EXPECT_EQ(error_of(e), "test.yaml:" + std::to_string(line_of(e, "trajectory: []")) +
                             ": robot.trajectory: expected at least 1 item, got 0");
}

TEST_F(ScenarioTest, UnknownKeyIsRejected) {
  const std::string t = edited("    fps: 10\n", "    fsp: 10\n");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "fsp: 10")) +
                             ": cameras[0].fsp: unknown key (did you mean 'fps'?)");
  const std::string u = edited("seed: 7\n", "seed: 7\nspeed_limit: 3\n");
  EXPECT_EQ(error_of(u),
            "test.yaml:3: speed_limit: unknown key (allowed here: duration_s, seed, "
            "monitored_volume, guarded_volumes, background, robot, cameras, objects)");
  // Size keys belong to their shape: a human has a fixed size.
  const std::string h =
      edited("{id: person, shape: human,", "{id: person, shape: human, radius: 0.31,");
  EXPECT_EQ(error_of(h), "test.yaml:" + std::to_string(line_of(h, "radius: 0.31,")) +
                             ": objects[0].radius: unknown key (allowed here: id, shape, path, "
                             "albedo, reflectivity)");
}

TEST_F(ScenarioTest, DuplicateKeyIsRejected) {
  const std::string t = edited("    level: 3\n", "    level: 3\n    level: 4\n");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "level: 4")) +
                             ": cameras[0].level: duplicate key (first given at line " +
                             std::to_string(line_of(t, "level: 3")) + ")");
}

TEST_F(ScenarioTest, UnknownEnumValue) {
  const std::string t = edited("type: colour", "type: rgb");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "type: rgb")) +
                             ": cameras[1].type: expected one of pmd, colour; got 'rgb'");
  const std::string s = edited("shape: sphere", "shape: cone");
  EXPECT_EQ(error_of(s), "test.yaml:" + std::to_string(line_of(s, "shape: cone")) +
                             ": objects[2].shape: expected one of box, cylinder, sphere, human; "
                             "got 'cone'");
}

TEST_F(ScenarioTest, NegativeOrZeroDuration) {
  EXPECT_EQ(error_of(edited("duration_s: 2.0", "duration_s: -1")),
            "test.yaml:1: duration_s: must be in (0, 1000000], got -1");
  EXPECT_EQ(error_of(edited("duration_s: 2.0", "duration_s: 0")),
            "test.yaml:1: duration_s: must be in (0, 1000000], got 0");
  const std::string t = edited("{t: 0, q: [0, 0]}", "{t: -0.5, q: [0, 0]}");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "t: -0.5")) +
                             ": robot.trajectory[0].t: must be >= 0, got -0.5");
}

TEST_F(ScenarioTest, OtherRangeChecks) {
  const std::string l = edited("level: 5", "level: 6");
  EXPECT_EQ(error_of(l), "test.yaml:" + std::to_string(line_of(l, "level: 6")) +
                             ": cameras[1].level: must be in [0, 5], got 6");
  const std::string r = edited("radius: 0.1,", "radius: -0.1,");
  EXPECT_EQ(error_of(r), "test.yaml:" + std::to_string(line_of(r, "radius: -0.1")) +
                             ": objects[2].radius: must be in (0, 100], got -0.1");
  // Millimetres typed where metres belong.
  const std::string mm = edited("position: [-1.5, 1.5, 2.5]", "position: [-1500, 1500, 2500]");
  EXPECT_EQ(error_of(mm), "test.yaml:" + std::to_string(line_of(mm, "-1500")) +
                              ": cameras[1].position[0]: must be in [-100, 100], got -1500");
  // Degrees typed where radians belong.
  const std::string d = edited("rpy: [3.14159, 0, 0]", "rpy: [180, 0, 0]");
  EXPECT_EQ(error_of(d), "test.yaml:" + std::to_string(line_of(d, "rpy: [180")) +
                             ": cameras[1].rpy[0]: must be in [-6.283185307179586, "
                             "6.283185307179586], got 180");
  const std::string m = edited("max: [2, 2, 3]}", "max: [2, -3, 3]}");
  EXPECT_EQ(
      error_of(m),
      "test.yaml:3: monitored_volume.max: must exceed min on every axis (y: max -3 <= min -2)");
  const std::string a = edited("albedo: [1, 0, 0.5]", "albedo: [1, 0, 128]");
  EXPECT_EQ(error_of(a), "test.yaml:" + std::to_string(line_of(a, "128]")) +
                             ": background[1].albedo[2]: must be in [0, 1], got 128");
}

// Guarded volumes: optional boxes inside the monitored volume, handed to the gateway.
TEST_F(ScenarioTest, GuardedVolumes) {
  const std::string mv = "monitored_volume: {min: [-2, -2, 0], max: [2, 2, 3]}";
  const std::string g = edited(mv, mv + "\nguarded_volumes:\n  - {min: [-0.5, -0.5, 0], max: "
                                        "[0.5, 0.5, 0.4]}");
  const Scenario s = parse(g);
  ASSERT_EQ(s.guarded_volumes.size(), 1u);
  EXPECT_EQ(s.guarded_volumes[0].max, geo::Vec3(0.5, 0.5, 0.4));
  EXPECT_TRUE(parse(kBase).guarded_volumes.empty());
  const std::string out = edited(mv, mv + "\nguarded_volumes:\n  - {min: [-0.5, -0.5, 0], max: "
                                          "[0.5, 0.5, 3.5]}");
  EXPECT_EQ(error_of(out), "test.yaml:" + std::to_string(line_of(out, "3.5]}")) +
                               ": guarded_volumes[0]: must lie inside the monitored volume");
  const std::string flat = edited(mv, mv + "\nguarded_volumes:\n  - {min: [-0.5, -0.5, 0], max: "
                                           "[0.5, 0.5, 0]}");
  EXPECT_NE(error_of(flat).find("guarded_volumes[0].max: must exceed min on every axis (z"),
            std::string::npos)
      << error_of(flat);
}

TEST_F(ScenarioTest, NonIncreasingTimes) {
  const std::string t = edited("{t: 1, q: [1, 0.5]}", "{t: 0, q: [1, 0.5]}");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "{t: 0, q: [1, 0.5]}")) +
                             ": robot.trajectory[1].t: times must increase strictly: 0 does not "
                             "follow 0");
  const std::string p = edited("{t: 1, xyz: [-0.5, -0.5, 0]}",
                               "{t: 0.5, xyz: [-0.5, -0.5, 0]}, {t: 0.25, xyz: [0, 0, 0]}");
  EXPECT_EQ(error_of(p), "test.yaml:" + std::to_string(line_of(p, "id: person")) +
                             ": objects[0].path[2].t: times must increase strictly: 0.25 does "
                             "not follow 0.5");
}

TEST_F(ScenarioTest, JointValueOutsideUrdfLimits) {
  const std::string t = edited("q: [1, 0.5]", "q: [1.6, 0.5]");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "q: [1.6")) +
                             ": robot.trajectory[1].q[0]: 1.6 rad is outside the limits of joint "
                             "'j1' [-1.5, 1.5] rad");
  const std::string u = edited("q: [0, 0]", "q: [0, -1.2]");
  EXPECT_EQ(error_of(u), "test.yaml:" + std::to_string(line_of(u, "q: [0, -1.2]")) +
                             ": robot.trajectory[0].q[1]: -1.2 rad is outside the limits of joint "
                             "'j2' [-1, 2] rad");
}

TEST_F(ScenarioTest, JointSpeedAboveUrdfVelocityLimit) {
  const std::string t = edited("q: [1, 0.5]", "q: [1, 1.5]");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "q: [1, 1.5]")) +
                             ": robot.trajectory[1].q[1]: joint 'j2' would move at 1.5 rad/s from "
                             "the previous waypoint, above its velocity limit 1 rad/s");
}

TEST_F(ScenarioTest, WrongNumberOfJointValues) {
  const std::string t = edited("q: [1, 0.5]", "q: [1, 0.5, 0]");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "q: [1, 0.5, 0]")) +
                             ": robot.trajectory[1].q: expected 2 numbers (one per movable joint "
                             "of 'two_link'), got 3");
}

TEST_F(ScenarioTest, DuplicateIds) {
  const std::string t = edited("id: col1", "id: pmd1");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "id: pmd1\n    type: colour")) +
                             ": cameras[1].id: duplicate camera id 'pmd1' (also cameras[0])");
  const std::string o = edited("{id: ball,", "{id: crate,");
  EXPECT_EQ(error_of(o), "test.yaml:" + std::to_string(line_of(o, "{id: crate, shape: sphere")) +
                             ": objects[2].id: duplicate object id 'crate'");
  const std::string bad = edited("id: col1", "id: ../etc");
  EXPECT_EQ(error_of(bad).substr(0, error_of(bad).find(" (")),
            "test.yaml:" + std::to_string(line_of(bad, "id: ../etc")) +
                ": cameras[1].id: '../etc' is not a valid id");
}

TEST_F(ScenarioTest, FrameRateAboveSensorMaximum) {
  const std::string t = edited("fps: 30", "fps: 31");
  EXPECT_EQ(error_of(t),
            "test.yaml:" + std::to_string(line_of(t, "fps: 31")) +
                ": cameras[1].fps: must be <= 30 (the colour sensor's maximum), got 31");
  const std::string p = edited("fps: 10", "fps: 12.5");
  EXPECT_EQ(error_of(p),
            "test.yaml:" + std::to_string(line_of(p, "fps: 12.5")) +
                ": cameras[0].fps: must be <= 10 (the pmd sensor's maximum), got 12.5");
  const std::string z = edited("fps: 10", "fps: 0");
  EXPECT_EQ(error_of(z), "test.yaml:" + std::to_string(line_of(z, "fps: 0")) +
                             ": cameras[0].fps: must be > 0, got 0");
}

TEST_F(ScenarioTest, OrientationNeedsExactlyOneOfLookAtAndRpy) {
  const std::string both = edited("    look_at: [0, 0, 0.5]\n    fps: 10",
                                  "    look_at: [0, 0, 0.5]\n    rpy: [0, 0, 0]\n    fps: 10");
  EXPECT_EQ(error_of(both), "test.yaml:" + std::to_string(line_of(both, "id: pmd1")) +
                                ": cameras[0]: give exactly one of look_at and rpy, not both");
  const std::string none = edited("    rpy: [3.14159, 0, 0]\n", "");
  EXPECT_EQ(error_of(none), "test.yaml:" + std::to_string(line_of(none, "id: col1")) +
                                ": cameras[1]: missing the orientation: give look_at or rpy");
  const std::string same =
      edited("    look_at: [0, 0, 0.5]\n    fps: 10", "    look_at: [1.5, 1.5, 2.5]\n    fps: 10");
  EXPECT_EQ(error_of(same),
            "test.yaml:" + std::to_string(line_of(same, "look_at: [1.5, 1.5, 2.5]")) +
                ": cameras[0].look_at: target equals the camera position");
}

TEST_F(ScenarioTest, CameraInsideBackgroundIsRejected) {
  const std::string t = edited("position: [1.5, 1.5, 2.5]", "position: [1, 1, 0.5]");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "position: [1, 1, 0.5]")) +
                             ": cameras[0].position: camera is inside background box 'table' (it "
                             "would see nothing)");
}

TEST_F(ScenarioTest, BadIntrinsicsOverride) {
  const std::string t =
      edited("intrinsics: {fx: 200, fy: 210, k1: -0.1}", "intrinsics: {fx: 200, cx: 500}");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "cx: 500")) +
                             ": cameras[2].intrinsics.cx: principal point x 500 lies outside the "
                             "image width 160");
  const std::string w =
      edited("intrinsics: {fx: 200, fy: 210, k1: -0.1}", "intrinsics: {width: 0}");
  EXPECT_EQ(error_of(w), "test.yaml:" + std::to_string(line_of(w, "width: 0")) +
                             ": cameras[2].intrinsics.width: must be in [1, 16384], got 0");
}

TEST_F(ScenarioTest, BoxExtentNeedsOneForm) {
  const std::string t = edited("{id: table, center: [1, 1, 0.4],",
                               "{id: table, min: [0, 0, 0], center: [1, 1, 0.4],");
  EXPECT_EQ(error_of(t),
            "test.yaml:" + std::to_string(line_of(t, "id: table")) +
                ": background[1]: give either min and max, or center and size, not both");
  const std::string m = edited("{id: table, center: [1, 1, 0.4], size: [0.6, 0.4, 0.8],",
                               "{id: table, min: [0, 0, 0],");
  EXPECT_EQ(error_of(m), "test.yaml:" + std::to_string(line_of(m, "id: table")) +
                             ": background[1].max: missing required key");
}

TEST_F(ScenarioTest, MissingUrdfFile) {
  const std::string t = edited("urdf: two_link.urdf", "urdf: missing.urdf");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "urdf: missing.urdf")) +
                             ": robot.urdf: URDF file not found: " +
                             (dir_.path() / "missing.urdf").lexically_normal().string());
}

TEST_F(ScenarioTest, BadUrdfKeepsItsOwnLocation) {
  dir_.write("broken.urdf", "<robot name=\"x\"><link name=\"a\"></robot>");
  const std::string t = edited("urdf: two_link.urdf", "urdf: broken.urdf");
  const std::string msg = error_of(t);
  const std::string prefix = "test.yaml:" + std::to_string(line_of(t, "urdf: broken.urdf")) +
                             ": robot.urdf: cannot load URDF: ";
  EXPECT_EQ(msg.substr(0, prefix.size()), prefix) << msg;
  EXPECT_NE(msg.find("broken.urdf", prefix.size()), std::string::npos) << msg;
}

TEST_F(ScenarioTest, YamlSyntaxErrorHasLine) {
  const std::string t = edited("rpy: [0, 0, 0]}", "rpy: [0, 0, 0]]");
  EXPECT_EQ(error_of(t), "test.yaml:" + std::to_string(line_of(t, "rpy: [0, 0, 0]]")) +
                             ": YAML syntax error: illegal flow end");
  const std::string i = edited("seed: 7\n", "seed: 7\n  extra: 1\n");
  EXPECT_EQ(error_of(i), "test.yaml:3: YAML syntax error: illegal map value");
  EXPECT_EQ(error_of("# nothing here\n"), "test.yaml: empty document (expected a mapping of keys)");
  EXPECT_EQ(error_of("- 1\n- 2\n"),
            "test.yaml: expected a mapping of keys at the top level, got a sequence of 2 items");
  EXPECT_EQ(error_of(std::string(kBase) + "---\nseed: 1\n"),
            "test.yaml: expected one YAML document, got 2");
}

TEST_F(ScenarioTest, MissingScenarioFile) {
  const fs::path p = dir_.path() / "nope.yaml";
  try {
    load_scenario(p);
    FAIL() << "no error";
  } catch (const config::Error& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ": cannot open file: No such file or directory");
  }
}

TEST(YamlReader, NumbersAndRanges) {
  const auto root =
      config::YamlNode::parse("a: +1.5\nb: 1e-3\nc: 0x10\nd: 1e999\nn: [1, 2]\n", "r.yaml");
  EXPECT_DOUBLE_EQ(root.get("a").as_number(), 1.5);
  EXPECT_DOUBLE_EQ(root.get("b").as_number(config::Range::positive()), 1e-3);
  EXPECT_THROW(root.get("c").as_number(), config::Error);  // YAML 1.1 hex: not a decimal number
  try {
    root.get("d").as_number();
    FAIL();
  } catch (const config::Error& e) {
    EXPECT_STREQ(e.what(), "r.yaml:4: d: number out of range: '1e999'");
  }
  EXPECT_EQ(config::Range::closed(0, 5).describe(), "in [0, 5]");
  EXPECT_EQ((config::Range{0.0, 1.0, true, true}).describe(), "in (0, 1)");
  EXPECT_EQ(config::Range::positive().describe(), "> 0");
  EXPECT_EQ(config::Range::at_least(2).describe(), ">= 2");
  EXPECT_FALSE(config::Range::positive().contains(0.0));
  EXPECT_TRUE(config::Range::non_negative().contains(0.0));
  const auto n = root.get("n").as_numbers(2);
  EXPECT_EQ(n, (std::vector<double>{1, 2}));
  EXPECT_EQ(root.number_or("missing", 4.0), 4.0);
  EXPECT_FALSE(root.find("missing").has_value());
  EXPECT_TRUE(root.has("n"));
}

}  // namespace
}  // namespace vigil::sim
