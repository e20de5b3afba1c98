#include "hal/board/board_config.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/sysinfo.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

#include "shared/config/yaml_reader.hpp"

namespace vigil::board {
namespace {

using config::YamlNode;

constexpr int kMaxNameLength = 31;
// Upper bounds well beyond any camera of the paper's kind: a larger value is a typo (an extra
// zero), and would make the pipeline's start-up allocation explode.
constexpr std::int64_t kMaxObjectCapacity = 1024;
constexpr std::int64_t kMaxPixelsPerObject = std::int64_t{1} << 24;  // a 4096 x 4096 image
constexpr std::int64_t kMaxHullVertices = 1024;
constexpr std::int64_t kMinHullVertices = 4;  // a bounding box (the labeller's minimum)

const char* type_name(cam::SensorType type) {
  return type == cam::SensorType::kPmd ? "pmd" : "colour";
}

std::string parse_name(const YamlNode& n) {
  const std::string name = n.as_string();
  bool ok = !name.empty() && name.size() <= kMaxNameLength &&
            std::isalnum(static_cast<unsigned char>(name[0]));
  for (const char c : name) {
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  }
  if (!ok) {
    n.fail("'" + name + "' is not a valid board name (1.." + std::to_string(kMaxNameLength) +
           " characters A-Z a-z 0-9 _ -, starting with a letter or digit)");
  }
  return name;
}

Capacities parse_capacities(const YamlNode& n) {
  n.expect_keys(
      {"max_objects", "max_unseen_objects", "max_pixels_per_object", "max_hull_vertices"});
  auto count = [&](std::string_view key, std::int64_t lo, std::int64_t hi) {
    return static_cast<int>(n.get(key).as_integer(lo, hi));
  };
  Capacities c;
  c.max_objects = count("max_objects", 1, kMaxObjectCapacity);
  c.max_unseen_objects = count("max_unseen_objects", 1, kMaxObjectCapacity);
  c.max_pixels_per_object = count("max_pixels_per_object", 1, kMaxPixelsPerObject);
  c.max_hull_vertices = count("max_hull_vertices", kMinHullVertices, kMaxHullVertices);
  return c;
}

std::vector<int> parse_cores(const YamlNode& n) {
  std::vector<int> cores;
  for (const YamlNode& item : n.items(0, CPU_SETSIZE)) {
    const int core = static_cast<int>(item.as_integer(0, CPU_SETSIZE - 1));
    if (std::find(cores.begin(), cores.end(), core) != cores.end()) {
      item.fail("core " + std::to_string(core) + " is listed twice");
    }
    cores.push_back(core);
  }
  return cores;
}

BoardConfig parse_root(const YamlNode& root) {
  root.expect_keys({"format_version", "name", "backend", "ring_buffers", "cpu_affinity",
                    "max_datagram", "capacities"});
  BoardConfig b;
  b.path = root.source();
  const YamlNode version = root.get("format_version");
  if (version.as_integer() != 1) {
    version.fail("unsupported format version " + std::to_string(version.as_integer()) +
                 " (this build reads version 1)");
  }
  b.name = parse_name(root.get("name"));
  b.backend = root.get("backend").as_enum<Backend>({{"sim", Backend::kSim},
                                                    {"replay", Backend::kReplay},
                                                    {"iidc", Backend::kIidc},
                                                    {"pmd", Backend::kPmd}});
  b.ring_buffers =
      static_cast<int>(root.get("ring_buffers").as_integer(kMinRingBuffers, kMaxRingBuffers));
  if (const auto cores = root.find("cpu_affinity")) b.cpu_affinity = parse_cores(*cores);
  if (const auto d = root.find("max_datagram")) {
    b.max_datagram = static_cast<std::size_t>(d->as_integer(kMinDatagram, kMaxDatagram));
  }
  const YamlNode caps = root.get("capacities");
  caps.expect_keys({"pmd", "colour"});
  if (const auto p = caps.find("pmd")) b.pmd = parse_capacities(*p);
  if (const auto c = caps.find("colour")) b.colour = parse_capacities(*c);
  if (!b.pmd && !b.colour)
    caps.fail("give the capacities of at least one camera type: pmd, colour");
  return b;
}

}  // namespace

const Capacities& BoardConfig::capacities(cam::SensorType type) const {
  const std::optional<Capacities>& c = type == cam::SensorType::kPmd ? pmd : colour;
  if (c) return *c;
  const char* other = type == cam::SensorType::kPmd ? "colour" : "pmd";
  throw config::Error(path, 0, std::string("capacities.") + type_name(type),
                      "board '" + name + "' has no capacities for " + type_name(type) +
                          " cameras (it is built for " + other + " cameras only)");
}

const char* to_string(Backend backend) {
  switch (backend) {
    case Backend::kSim:
      return "sim";
    case Backend::kReplay:
      return "replay";
    case Backend::kIidc:
      return "iidc";
    case Backend::kPmd:
      return "pmd";
  }
  return "?";
}

BoardConfig load_board(const std::string& path) {
  return parse_root(YamlNode::load_file(path));
}

BoardConfig parse_board(const std::string& text, const std::string& source_name) {
  return parse_root(YamlNode::parse(text, source_name));
}

std::string backend_unavailable_reason(Backend backend) {
  if (backend == Backend::kPmd) {
    return "backend 'pmd' is not available on this machine: it needs the PMD vendor SDK "
           "(proprietary, not installed); hal/pmd/README.md says what a PMD backend implements";
  }
  return {};
}

std::string apply_cpu_affinity(const BoardConfig& board) {
  if (board.cpu_affinity.empty()) return {};
  const std::string where = board.path + ": cpu_affinity: ";
  const int configured = get_nprocs_conf();
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
    return where + "cannot read this process's CPU affinity: " + std::strerror(errno);
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int core : board.cpu_affinity) {
    if (core < 0 || core >= configured) {
      const std::string cores = configured == 1 ? "0" : "0.." + std::to_string(configured - 1);
      return where + "core " + std::to_string(core) +
             " does not exist on this machine (its cores: " + cores + ")";
    }
    // A core outside the process's set (cgroup, taskset) would be dropped silently by the
    // kernel, leaving the thread on fewer cores than the board says.
    if (!CPU_ISSET(core, &allowed)) {
      return where + "core " + std::to_string(core) + " exists but this process may not use it";
    }
    CPU_SET(core, &set);
  }
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc != 0) return where + "pthread_setaffinity_np failed: " + std::strerror(rc);
  return {};
}

}  // namespace vigil::board
