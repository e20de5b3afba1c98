// The HIL world bus (hal/sim/hil/world_bus.hpp) and the fault file (runner/faults.hpp): what a
// second mapping of the file reads is what the first wrote; bad files are refused with a reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include "hal/sim/hil/runner/faults.hpp"
#include "hal/sim/hil/world_bus.hpp"
#include "shared/config/error.hpp"

namespace vigil::hil {
namespace {

std::string temp_path(const char* name) {
  return testing::TempDir() + "/" + name + std::to_string(getpid());
}

TEST(WorldBus, SecondMappingReadsWhatTheFirstWrote) {
  const std::string path = temp_path("bus");
  std::string error;
  auto writer = WorldBus::create(path, 6, 0, error);
  ASSERT_NE(writer, nullptr) << error;
  auto reader = WorldBus::open(path, error);
  ASSERT_NE(reader, nullptr) << error;
  RobotSample s;
  EXPECT_FALSE(reader->read_robot(s));  // nothing written yet
  EXPECT_EQ(reader->origin_ns(), 0u);
  writer->set_origin(123456789);
  EXPECT_EQ(reader->origin_ns(), 123456789u);
  const std::array<double, 6> q{0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  ASSERT_TRUE(writer->write_robot(42, q));
  ASSERT_TRUE(reader->read_robot(s));
  EXPECT_EQ(s.t_ns, 42u);
  EXPECT_EQ(s.dof, 6);
  EXPECT_EQ(s.cycles, 1u);
  for (std::size_t i = 0; i < q.size(); ++i)
    EXPECT_EQ(s.q[i], q[i]);
  EXPECT_FALSE(writer->write_robot(43, std::span<const double>(q.data(), 5)));  // wrong count
  reader->mark_ready();
  reader->mark_ready();
  EXPECT_EQ(writer->ready_count(), 2u);
  EXPECT_EQ(writer->wait_for_origin([] { return false; }), 123456789u);
  std::remove(path.c_str());
}

// Lockstep: a camera capturing at the instant the robot steps reads the state from before that
// instant, whichever of the two ran first.
TEST(WorldBus, ReadsTheNewestStateStrictlyBeforeATime) {
  const std::string path = temp_path("bus_before");
  std::string error;
  auto bus = WorldBus::create(path, 2, 0, error);
  ASSERT_NE(bus, nullptr) << error;
  RobotSample s;
  const std::array<double, 2> a{0.1, 0.2}, b{0.3, 0.4};
  ASSERT_TRUE(bus->write_robot(100, a));
  EXPECT_FALSE(bus->read_robot_before(100, s));  // the only state is not before 100
  ASSERT_TRUE(bus->read_robot_before(101, s));
  EXPECT_EQ(s.t_ns, 100u);
  ASSERT_TRUE(bus->write_robot(110, b));
  ASSERT_TRUE(bus->read_robot_before(110, s));  // the robot stepped at 110: the state before
  EXPECT_EQ(s.t_ns, 100u);
  EXPECT_EQ(s.cycles, 1u);
  EXPECT_EQ(s.q[0], a[0]);
  EXPECT_EQ(s.q[1], a[1]);
  ASSERT_TRUE(bus->read_robot_before(111, s));
  EXPECT_EQ(s.t_ns, 110u);
  EXPECT_EQ(s.cycles, 2u);
  EXPECT_EQ(s.q[1], b[1]);
  EXPECT_FALSE(bus->read_robot_before(100, s));  // older than both
  ASSERT_TRUE(bus->read_robot(s));
  EXPECT_EQ(s.t_ns, 110u);
  std::remove(path.c_str());
}

TEST(WorldBus, RefusesFilesThatAreNotABus) {
  std::string error;
  EXPECT_EQ(WorldBus::open("/nonexistent/bus", error), nullptr);
  EXPECT_NE(error.find("/nonexistent/bus"), std::string::npos);
  const std::string path = temp_path("notabus");
  std::ofstream(path) << std::string(4096, 'x');
  EXPECT_EQ(WorldBus::open(path, error), nullptr);
  EXPECT_NE(error.find("not a world bus"), std::string::npos) << error;
  std::ofstream(path) << "short";
  EXPECT_EQ(WorldBus::open(path, error), nullptr);
  EXPECT_NE(error.find("too small"), std::string::npos) << error;
  EXPECT_EQ(WorldBus::create(path, 0, 0, error), nullptr);
  EXPECT_EQ(WorldBus::create(path, 9, 0, error), nullptr);
  std::remove(path.c_str());
}

const std::vector<std::string> kIds{"pmd1", "col1"};

TEST(HilFaults, ReadsEverySwitch) {
  const HilFaults f = parse_faults(
      "seed: 3\n"
      "cameras:\n"
      "  - {id: pmd1, kill_at_s: 6}\n"
      "  - {id: col1, pause_at_s: 2, pause_s: 0.5}\n"
      "datagrams:\n"
      "  - {camera: all, drop: 0.01, corrupt: 0.02}\n"
      "  - {camera: col1, duplicate: 0.5, delay: 0.25, delay_s: 0.1}\n"
      "controller_link: {cut_at_s: 8}\n",
      "f.yaml", kIds);
  EXPECT_EQ(f.seed, 3u);
  EXPECT_EQ(f.cameras.at("pmd1").kill_at_s, 6.0);
  EXPECT_EQ(f.cameras.at("col1").pause_at_s, 2.0);
  EXPECT_EQ(f.cameras.at("col1").pause_s, 0.5);
  EXPECT_EQ(f.datagrams_of("pmd1").drop, 0.01);  // from `all`
  EXPECT_EQ(f.datagrams_of("pmd1").corrupt, 0.02);
  EXPECT_EQ(f.datagrams_of("col1").drop, 0.0);  // its own entry
  EXPECT_EQ(f.datagrams_of("col1").delay_s, 0.1);
  EXPECT_EQ(f.link_cut_at_s, 8.0);
}

void expect_error(const std::string& text, const std::string& want) {
  try {
    parse_faults(text, "f.yaml", kIds);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
  }
}

TEST(HilFaults, ErrorsNameFileLineKeyAndReason) {
  expect_error("datagrams:\n  - {camera: all, drop: 1.5}\n", "f.yaml:2: datagrams[0].drop");
  expect_error("cameras:\n  - {id: pmd9, kill_at_s: 1}\n", "no camera 'pmd9'");
  expect_error("controller_link: {cut_at: 3}\n", "f.yaml:1: controller_link");
  expect_error("cameras:\n  - {id: pmd1, pause_s: 1}\n", "pause_s needs pause_at_s");
  expect_error("cameras:\n  - {id: pmd1}\n  - {id: pmd1}\n", "listed twice");
  expect_error("bogus: 1\n", "bogus");
}

}  // namespace
}  // namespace vigil::hil
