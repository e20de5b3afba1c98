// Board descriptions: the shipped sim-host board, defaults, the per-type capacities (asking for
// a type the board lacks names the board file), every fixture in bad_boards/ (each names the
// message it must produce in its first line: "# expect: <fragment>"), the unavailable PMD
// backend, and CPU pinning (only to cores this machine has: works on a 2-core machine).
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hal/board/board_config.hpp"

namespace vigil::board {
namespace {

namespace fs = std::filesystem;

fs::path source(const std::string& relative) {
  return fs::path(VIGIL_SOURCE_DIR) / relative;
}

constexpr const char* kPmdOnly = R"(format_version: 1
name: pmd-only
backend: pmd
ring_buffers: 3
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 4, max_pixels_per_object: 19200, max_hull_vertices: 16}
)";

TEST(Board, SimHostLoads) {
  const std::string path = source("boards/sim-host/board.yaml").string();
  const BoardConfig b = load_board(path);
  EXPECT_EQ(b.name, "sim-host");
  EXPECT_EQ(b.path, path);
  EXPECT_EQ(b.backend, Backend::kSim);
  EXPECT_GE(b.ring_buffers, kMinRingBuffers);
  EXPECT_TRUE(b.cpu_affinity.empty() || b.cpu_affinity == std::vector<int>{0});
  EXPECT_EQ(b.max_datagram, 1472u);
  ASSERT_TRUE(b.pmd && b.colour);
  // A PMD object may cover the whole 160x120 image.
  EXPECT_EQ(b.capacities(cam::SensorType::kPmd).max_pixels_per_object, 160 * 120);
  EXPECT_EQ(&b.capacities(cam::SensorType::kColour), &*b.colour);
  EXPECT_TRUE(backend_unavailable_reason(b.backend).empty());
  EXPECT_EQ(apply_cpu_affinity(b), "");  // [] or [0]: fine on any machine
}

TEST(Board, DefaultsAndOneCameraType) {
  const BoardConfig b = parse_board(kPmdOnly, "boards/pmd-only/board.yaml");
  EXPECT_EQ(b.backend, Backend::kPmd);
  EXPECT_EQ(b.ring_buffers, 3);
  EXPECT_TRUE(b.cpu_affinity.empty());
  EXPECT_EQ(b.max_datagram, kDefaultDatagram);
  ASSERT_TRUE(b.pmd);
  EXPECT_FALSE(b.colour);
  const Capacities& c = b.capacities(cam::SensorType::kPmd);
  EXPECT_EQ(c.max_objects, 8);
  EXPECT_EQ(c.max_unseen_objects, 4);
  EXPECT_EQ(c.max_pixels_per_object, 19200);
  EXPECT_EQ(c.max_hull_vertices, 16);
  try {
    b.capacities(cam::SensorType::kColour);
    FAIL() << "a colour camera on a pmd-only board must be refused";
  } catch (const config::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "boards/pmd-only/board.yaml: capacities.colour: board 'pmd-only' has no capacities "
              "for colour cameras (it is built for pmd cameras only)");
  }
}

TEST(Board, PmdBackendIsInTheSchemaButNotAvailable) {
  const BoardConfig b = parse_board(kPmdOnly, "pmd.yaml");
  const std::string why = backend_unavailable_reason(b.backend);
  EXPECT_NE(why.find("PMD vendor SDK"), std::string::npos) << why;
  EXPECT_NE(why.find("hal/pmd/README.md"), std::string::npos) << why;
  EXPECT_TRUE(fs::exists(source("hal/pmd/README.md")));
  for (const Backend other : {Backend::kSim, Backend::kReplay, Backend::kIidc}) {
    EXPECT_EQ(backend_unavailable_reason(other), "") << to_string(other);
  }
  EXPECT_STREQ(to_string(Backend::kPmd), "pmd");
  EXPECT_STREQ(to_string(Backend::kReplay), "replay");
}

// Every bad board names file, line, key and reason as its first line says.
TEST(Board, BadBoardsGiveTheirMessages) {
  const fs::path dir = source("tests/hal/board/bad_boards");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    std::ifstream in(entry.path());
    std::string first;
    std::getline(in, first);
    const std::string tag = "# expect: ";
    ASSERT_EQ(first.rfind(tag, 0), 0u) << entry.path() << ": first line must be '# expect: ...'";
    const std::string expected = first.substr(tag.size());
    try {
      load_board(entry.path().string());
      ADD_FAILURE() << entry.path() << " loaded; expected: " << expected;
    } catch (const config::Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(expected), std::string::npos)
          << entry.path().filename() << "\n  got:      " << msg << "\n  expected: " << expected;
      EXPECT_EQ(msg.rfind(entry.path().string(), 0), 0u) << "must start with the path: " << msg;
    }
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

TEST(Board, MissingFileNamesIt) {
  try {
    load_board("/nonexistent/board.yaml");
    FAIL();
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/board.yaml: cannot open file"),
              std::string::npos)
        << e.what();
  }
}

// Restores the calling thread's affinity when the test ends.
class AffinityGuard {
 public:
  AffinityGuard() { pthread_getaffinity_np(pthread_self(), sizeof saved_, &saved_); }
  ~AffinityGuard() { pthread_setaffinity_np(pthread_self(), sizeof saved_, &saved_); }
  AffinityGuard(const AffinityGuard&) = delete;
  AffinityGuard& operator=(const AffinityGuard&) = delete;
  const cpu_set_t& saved() const { return saved_; }

 private:
  cpu_set_t saved_{};
};

TEST(Board, PinsToAnAllowedCore) {
  const AffinityGuard guard;
  int core = -1;
  for (int c = 0; c < CPU_SETSIZE && core < 0; ++c) {
    if (CPU_ISSET(c, &guard.saved())) core = c;
  }
  ASSERT_GE(core, 0);
  BoardConfig b = parse_board(kPmdOnly, "pin.yaml");
  b.cpu_affinity = {core};
  EXPECT_EQ(apply_cpu_affinity(b), "");
  cpu_set_t now;
  CPU_ZERO(&now);
  ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof now, &now), 0);
  EXPECT_EQ(CPU_COUNT(&now), 1);
  EXPECT_TRUE(CPU_ISSET(core, &now));
}

TEST(Board, RefusesACoreThisMachineLacks) {
  const AffinityGuard guard;
  BoardConfig b = parse_board(kPmdOnly, "boards/big/board.yaml");
  b.cpu_affinity = {0, 1023};
  const std::string why = apply_cpu_affinity(b);
  EXPECT_NE(why.find("boards/big/board.yaml: cpu_affinity: core 1023 does not exist on this "
                     "machine (its cores: 0"),
            std::string::npos)
      << why;
  // Unchanged on failure.
  cpu_set_t now;
  CPU_ZERO(&now);
  ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof now, &now), 0);
  EXPECT_TRUE(CPU_EQUAL(&now, &guard.saved()));
}

}  // namespace
}  // namespace vigil::board
