// vigil-hil: the hardware-in-the-loop runner. Starts the real processes of a workcell on
// loopback against the simulated HAL — one vigil-cam per camera of the scenario, vigil-gateway,
// vigil-robot-sim joined to the gateway over SLCAN on a pair of ptys the runner relays — joins
// them to one simulated world through the world bus (the robot the cameras see is the one the
// robot simulator moves), injects the faults of --faults, writes the run's records into --out
// and prints a summary. Exit status: 0 run complete, 1 a process failed or the run could not
// start, 2 bad command line, scenario or fault file, 130 interrupted.
//
// Time: by default every process runs on the run's lockstep clock (hal/posix/lockstep_clock.hpp,
// the file DIR/lockstep.clock, one slot per process): the runner is its master and moves
// simulated time to the next wake-up only when every process sleeps and the runner has relayed
// what they sent, so a run is deterministic and as fast as the machine allows. --realtime: every
// process takes its time from CLOCK_MONOTONIC. Scenario time 0 is the origin the runner puts in
// the world bus, a start-up margin ahead.
#include <poll.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "hal/posix/lockstep_clock.hpp"
#include "hal/sim/hil/runner/child_process.hpp"
#include "hal/sim/hil/runner/faults.hpp"
#include "hal/sim/hil/runner/run_files.hpp"
#include "hal/sim/hil/runner/run_summary.hpp"
#include "hal/sim/hil/runner/slcan_relay.hpp"
#include "hal/sim/hil/runner/udp_proxy.hpp"
#include "hal/sim/hil/world_bus.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/world.hpp"
#include "shared/config/error.hpp"

namespace {

namespace fs = std::filesystem;
using namespace vigil;

constexpr const char* kUsage =
    "usage: vigil-hil --scenario FILE --out DIR [--realtime] [--duration S] [--faults FILE]\n"
    "                 [--build-dir DIR] [--board FILE] [--startup S] [--web HOST:PORT]\n"
    "\n"
    "Hardware-in-the-loop run of the real Vigil processes against the simulated HAL, on\n"
    "loopback: one vigil-cam per camera of the scenario, vigil-gateway, vigil-robot-sim over\n"
    "SLCAN (a pty pair relayed by the runner). The robot in the simulated world moves as\n"
    "vigil-robot-sim moves it.\n"
    "\n"
    "  --scenario FILE  scenario YAML (hal/sim/SCENARIO.md)\n"
    "  --out DIR        output folder: cycles.jsonl, truth.jsonl, snapshots.jsonl (3D scenes),\n"
    "                   can.log, summary.json, the generated gateway.yaml and cameras/, one\n"
    "                   log per process\n"
    "  --realtime       every process on the wall clock (CLOCK_MONOTONIC); default: the\n"
    "                   deterministic lockstep clock (simulated time moves when every process\n"
    "                   has finished the current instant; README \"Time\")\n"
    "  --duration S     scenario seconds to run (default: the scenario's duration_s)\n"
    "  --faults FILE    fault injection (hal/sim/hil/README.md)\n"
    "  --build-dir DIR  where vigil-cam, vigil-gateway, vigil-robot-sim are built (default: the\n"
    "                   build tree this vigil-hil is in)\n"
    "  --board FILE     the cameras' board (default: boards/sim-host/board.yaml of the source)\n"
    "  --startup S      start-up margin before scenario time 0, 1..600 s (default: 10 with\n"
    "                   --realtime, the processes load and the cameras learn their background\n"
    "                   meanwhile; 1 s of simulated time in lockstep, where time waits for them)\n"
    "  --web HOST:PORT  the gateway serves its live web view there (loopback; gateway/web)\n"
    "\n"
    "Exit status: 0 run complete, 1 a process failed, 2 bad arguments, scenario or fault file,\n"
    "130 interrupted (SIGINT/SIGTERM; the processes are stopped and the records summarised).\n";

struct Options {
  std::string scenario, out, faults, build_dir, board, web;
  bool realtime = false;
  std::optional<double> duration_s;
  std::optional<double> startup_s;
  bool help = false;
};

struct UsageError {
  std::string message;
};

double number(const std::string& opt, const std::string& v, double lo, double hi) {
  double x = 0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size() || !(x >= lo && x <= hi)) {
    throw UsageError{opt + " needs a number in " + std::to_string(lo) + ".." + std::to_string(hi) +
                     ", got '" + v + "'"};
  }
  return x;
}

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError{a + " needs a value"};
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--scenario") {
      o.scenario = value();
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--duration") {
      o.duration_s = number(a, value(), 0.1, 1e6);
    } else if (a == "--faults") {
      o.faults = value();
    } else if (a == "--build-dir") {
      o.build_dir = value();
    } else if (a == "--board") {
      o.board = value();
    } else if (a == "--web") {
      o.web = value();
    } else if (a == "--startup") {
      o.startup_s = number(a, value(), 1.0, 600.0);
    } else {
      throw UsageError{"unknown argument '" + a + "'"};
    }
  }
  if (o.help) return o;
  if (o.scenario.empty()) throw UsageError{"--scenario FILE is required"};
  if (o.out.empty()) throw UsageError{"--out DIR is required"};
  return o;
}

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

fs::path default_build_dir() {
  // vigil-hil is built at <build>/hal/sim/hil/vigil-hil.
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return self.parent_path().parent_path().parent_path().parent_path();
}

// The camera states of the newest cycle line, in configuration order.
std::vector<std::string> camera_states(const std::string& line) {
  std::vector<std::string> out;
  std::size_t at = line.find("\"cameras\":[");
  while (at != std::string::npos) {
    at = line.find("\"state\":\"", at);
    if (at == std::string::npos) break;
    at += 9;
    const std::size_t end = line.find('"', at);
    if (end == std::string::npos) break;
    out.push_back(line.substr(at, end - at));
    at = end;
  }
  return out;
}

// Follows cycles.jsonl as the gateway writes it: the newest complete line.
class CycleTail {
 public:
  explicit CycleTail(std::string path) : path_(std::move(path)) {}
  const std::string& newest() {
    if (!in_.is_open()) in_.open(path_);
    if (!in_.is_open()) return newest_;
    std::string chunk;
    char buf[65536];
    for (;;) {
      in_.read(buf, sizeof buf);
      const std::streamsize n = in_.gcount();
      if (n <= 0) break;
      partial_.append(buf, static_cast<std::size_t>(n));
    }
    in_.clear();
    const std::size_t nl = partial_.rfind('\n');
    if (nl != std::string::npos) {
      const std::size_t start = partial_.rfind('\n', nl == 0 ? 0 : nl - 1);
      newest_ = partial_.substr(start == std::string::npos || nl == 0 ? 0 : start + 1,
                                nl - (start == std::string::npos || nl == 0 ? 0 : start + 1));
      partial_.erase(0, nl + 1);
    }
    return newest_;
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::string partial_;
  std::string newest_;
};

struct CameraRun {
  std::string id;
  std::unique_ptr<hil::UdpProxy> proxy;
  std::unique_ptr<hil::ChildProcess> process;
  hil::CameraFault fault;
  bool killed = false, paused = false, resumed = false;
  int slot = -1;  // lockstep slot
};

// Lockstep: relays everything the processes sent until nothing moves (each proxy and the SLCAN
// relay), so a process waking at a later instant sees it.
void drain(hil::SlcanRelay& relay, std::vector<CameraRun>& cams, std::uint64_t now) {
  for (int pass = 0; pass < 100; ++pass) {
    std::uint64_t moved =
        relay.stats().to_robot + relay.stats().to_gateway + relay.stats().discarded;
    for (const auto& c : cams)
      moved += c.proxy->stats().from_camera + c.proxy->stats().to_camera;
    relay.pump();
    for (auto& c : cams)
      c.proxy->pump(now);
    std::uint64_t after =
        relay.stats().to_robot + relay.stats().to_gateway + relay.stats().discarded;
    for (const auto& c : cams)
      after += c.proxy->stats().from_camera + c.proxy->stats().to_camera;
    if (after == moved) return;
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The status line: sim time / progress, distance, speed limit, state, each camera's state.
// In lockstep also the speed-up: simulated seconds per wall-clock second.
std::string status_text(double t, double duration, const std::string& cycle,
                        const std::vector<CameraRun>& cams, bool link_cut,
                        std::optional<double> speedup) {
  std::string s = fmt("t=%6.2f", t) + fmt("/%.1f s", duration) +
                  fmt(" (%3.0f%%)", 100.0 * std::clamp(t / duration, 0.0, 1.0));
  if (speedup) s += fmt(" x%.2f", *speedup);
  if (cycle.empty()) return s + "  gateway: no cycle yet";
  const auto d = hil::json_number(cycle, "distance_m");
  s += d ? fmt("  d=%5.2f m", *d) : std::string("  d=  -   ");
  s += fmt("  limit=%4.2f", hil::json_number(cycle, "speed_limit").value_or(0.0));
  s += "  " + hil::json_string(cycle, "state").value_or("?");
  const auto states = camera_states(cycle);
  for (std::size_t i = 0; i < cams.size(); ++i) {
    s += "  " + cams[i].id + ":" + (i < states.size() ? states[i] : "?");
  }
  s += "  robot:" + hil::json_string(cycle, "controller").value_or("?");
  if (link_cut) s += "  LINK CUT";
  return s;
}

// "vigil-cam pmd1 (node 1, sim backend, level 3): 123 frames, 4 dropped, ..."
void read_camera_log(const std::string& path, hil::CameraSummary& c) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t close = line.find("): ");
    if (line.rfind("vigil-cam " + c.id + " (", 0) != 0 || close == std::string::npos) continue;
    unsigned long long frames = 0, dropped = 0;
    if (std::sscanf(line.c_str() + close + 3, "%llu frames, %llu dropped", &frames, &dropped) ==
        2) {
      c.frames = frames;
      c.dropped = dropped;
    }
  }
}

// Per-camera lost/rejected counters from the last cycle line, in configuration order.
void read_camera_counters(const std::string& last_cycle, std::vector<hil::CameraSummary>& cams) {
  std::size_t at = last_cycle.find("\"cameras\":[");
  for (auto& c : cams) {
    if (at == std::string::npos) return;
    at = last_cycle.find("{\"id\":", at);
    if (at == std::string::npos) return;
    const std::size_t end = last_cycle.find('}', at);
    const std::string obj = last_cycle.substr(at, end - at + 1);
    c.rejected = static_cast<std::uint64_t>(hil::json_number(obj, "rejected").value_or(0));
    c.lost = static_cast<std::uint64_t>(hil::json_number(obj, "lost").value_or(0));
    at = end;
  }
}

int run(const Options& o) {
  sim::Scenario sc;
  hil::HilFaults faults;
  const fs::path scenario_path = fs::absolute(o.scenario);
  try {
    sc = sim::load_scenario(scenario_path);
    std::vector<std::string> ids;
    for (const auto& c : sc.cameras)
      ids.push_back(c.id);
    if (!o.faults.empty()) faults = hil::load_faults(o.faults, ids);
  } catch (const config::Error& e) {
    std::fprintf(stderr, "vigil-hil: %s\n", e.what());
    return 2;
  }
  const fs::path build = o.build_dir.empty() ? default_build_dir() : fs::path(o.build_dir);
  const fs::path cam_exe = build / "firmware/vigil-cam";
  const fs::path gw_exe = build / "gateway/service/vigil-gateway";
  const fs::path robot_exe = build / "hal/sim/controller/vigil-robot-sim";
  for (const fs::path& p : {cam_exe, gw_exe, robot_exe}) {
    if (access(p.c_str(), X_OK) != 0) {
      std::fprintf(stderr, "vigil-hil: %s: not an executable (build it, or give --build-dir)\n",
                   p.c_str());
      return 2;
    }
  }
  const fs::path board = o.board.empty() ? fs::path(VIGIL_SOURCE_DIR) / "boards/sim-host/board.yaml"
                                         : fs::path(o.board);
  const bool lockstep = !o.realtime;
  const double startup_s = o.startup_s.value_or(lockstep ? 1.0 : 10.0);
  const double duration = o.duration_s.value_or(sc.duration_s);
  const fs::path dir = fs::absolute(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "vigil-hil: --out %s: %s\n", dir.c_str(), ec.message().c_str());
    return 2;
  }
  for (const char* f : {"cycles.jsonl", "truth.jsonl", "can.log", "summary.json", "gateway.log",
                        "robot-sim.log", "lockstep.clock"}) {
    fs::remove(dir / f, ec);
  }

  const std::uint16_t gw_port = hil::free_udp_port();
  const hil::RunFiles files = hil::write_run_files(sc, dir, board, gw_port);
  std::vector<CameraRun> cams(sc.cameras.size());
  for (std::size_t i = 0; i < cams.size(); ++i) {
    cams[i].id = sc.cameras[i].id;
    if (auto it = faults.cameras.find(cams[i].id); it != faults.cameras.end()) {
      cams[i].fault = it->second;
    }
    cams[i].proxy = std::make_unique<hil::UdpProxy>(gw_port, faults.datagrams_of(cams[i].id),
                                                    faults.seed * 1000 + i);
  }
  hil::SlcanRelay relay;
  std::string error;
  // Lockstep: slots 0..n-1 the cameras, n the robot simulator, n+1 the gateway; simulated time
  // starts at a fixed instant (1000 s), so every run of a scenario has the same timestamps.
  const std::string clock_path = (dir / "lockstep.clock").string();
  std::unique_ptr<posix::LockstepMaster> master;
  constexpr std::uint64_t kLockstepStart = 1000'000'000'000ull;
  const int robot_slot = static_cast<int>(cams.size());
  const int gateway_slot = robot_slot + 1;
  if (lockstep) {
    master = posix::LockstepMaster::create(clock_path, gateway_slot + 1, kLockstepStart, error);
    if (!master) {
      std::fprintf(stderr, "vigil-hil: %s\n", error.c_str());
      return 1;
    }
    for (int i = 0; i <= gateway_slot; ++i)
      master->expect(i);  // time waits for every process to start
  }
  auto lockstep_args = [&](int slot) {
    return lockstep
               ? std::vector<std::string>{"--lockstep", clock_path + ":" + std::to_string(slot)}
               : std::vector<std::string>{};
  };
  const std::uint64_t origin = (lockstep ? kLockstepStart : now_ns()) +
                               static_cast<std::uint64_t>(std::llround(startup_s * 1e9));
  const std::string bus_path = (dir / "world.bus").string();
  auto bus = hil::WorldBus::create(bus_path, sc.robot.model.dof, origin, error);
  if (!bus) {
    std::fprintf(stderr, "vigil-hil: %s\n", error.c_str());
    return 1;
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  // Cameras first (they learn their background before the origin), then the controller and
  // the gateway.
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const double fps = sc.cameras[i].fps;
    const auto frames = static_cast<std::uint64_t>(std::ceil((duration + 5.0) * fps)) + 1;
    std::vector<std::string> args{cam_exe.string(),
                                  "--board",
                                  board.string(),
                                  "--scenario",
                                  scenario_path.string(),
                                  "--camera-id",
                                  cams[i].id,
                                  "--gateway",
                                  "127.0.0.1:" + std::to_string(cams[i].proxy->camera_port()),
                                  "--world-bus",
                                  bus_path,
                                  "--frames",
                                  std::to_string(frames)};
    cams[i].slot = static_cast<int>(i);
    const auto ls = lockstep_args(cams[i].slot);
    args.insert(args.end(), ls.begin(), ls.end());
    cams[i].process = std::make_unique<hil::ChildProcess>(
        "vigil-cam " + cams[i].id, args, (dir / ("cam-" + cams[i].id + ".log")).string());
  }
  std::vector<std::string> robot_args = {
      robot_exe.string(), "--scenario", scenario_path.string(), "--slcan", relay.robot_tty(),
      "--world-bus",      bus_path,     "--log-every",          "1"};
  const auto robot_ls = lockstep_args(robot_slot);
  robot_args.insert(robot_args.end(), robot_ls.begin(), robot_ls.end());
  hil::ChildProcess robot("vigil-robot-sim", robot_args, (dir / "robot-sim.log").string());
  std::vector<std::string> gw_args = {gw_exe.string(),
                                      "--config",
                                      files.gateway_config.string(),
                                      "--can-fd",
                                      std::to_string(relay.gateway_fd()),
                                      "--cycles-jsonl",
                                      (dir / "cycles.jsonl").string(),
                                      "--snapshots-jsonl",
                                      (dir / "snapshots.jsonl").string(),
                                      "--time-origin-ns",
                                      std::to_string(origin)};
  if (!o.web.empty()) gw_args.insert(gw_args.end(), {"--web", o.web});
  const auto gw_ls = lockstep_args(gateway_slot);
  gw_args.insert(gw_args.end(), gw_ls.begin(), gw_ls.end());
  hil::ChildProcess gateway("vigil-gateway", gw_args, (dir / "gateway.log").string(),
                            relay.gateway_fd());

  std::printf("vigil-hil: %s, %zu cameras, %.1f s (scenario time 0 in %.1f s), %s; outputs in %s\n",
              o.scenario.c_str(), cams.size(), duration, startup_s,
              lockstep ? "lockstep clock (simulated time)" : "realtime (CLOCK_MONOTONIC)",
              dir.c_str());
  std::fflush(stdout);

  // Ground truth at the robot's actual configuration, one line per robot-simulator cycle.
  sim::World world(sc);
  std::FILE* truth = std::fopen((dir / "truth.jsonl").c_str(), "w");
  if (truth == nullptr) {
    std::fprintf(stderr, "vigil-hil: %s: %s\n", (dir / "truth.jsonl").c_str(),
                 std::strerror(errno));
    return 1;
  }
  std::uint64_t last_robot_cycles = 0;
  std::uint64_t truth_rejected = 0;

  const bool tty = isatty(STDOUT_FILENO) != 0;
  CycleTail tail((dir / "cycles.jsonl").string());
  std::uint64_t next_view = 0;
  int status = 0;
  std::string failure;
  std::vector<int> levels;
  for (const auto& c : sc.cameras)
    levels.push_back(c.level);
  std::size_t next_level = 0;
  std::vector<pollfd> fds;
  fds.push_back({relay.gateway_master(), POLLIN, 0});
  fds.push_back({relay.robot_master(), POLLIN, 0});
  for (const auto& c : cams) {
    fds.push_back({c.proxy->camera_fd(), POLLIN, 0});
    fds.push_back({c.proxy->gateway_fd(), POLLIN, 0});
  }
  const std::uint64_t wall_start = now_ns();
  auto speedup = [&]() -> std::optional<double> {
    if (!master) return std::nullopt;
    const double wall = static_cast<double>(now_ns() - wall_start) * 1e-9;
    const double sim = static_cast<double>(master->now_ns() - kLockstepStart) * 1e-9;
    return wall > 0 ? std::optional<double>(sim / wall) : std::nullopt;
  };
  for (;;) {
    // Lockstep: act only at a step point (every process asleep, what they sent relayed); the
    // wait is bounded so that dead processes and signals are still noticed.
    bool step = true;
    std::uint64_t now = 0;
    if (master) {
      step = master->wait_all_asleep(20'000'000);
      now = master->now_ns();
      if (step) drain(relay, cams, now);
    } else {
      ::poll(fds.data(), fds.size(), 2);
      now = now_ns();
      relay.pump();
      for (auto& c : cams)
        c.proxy->pump(now);
    }
    const double t = (static_cast<double>(now) - static_cast<double>(origin)) * 1e-9;

    hil::RobotSample rs;
    if (bus->read_robot(rs) && rs.cycles != last_robot_cycles) {
      last_robot_cycles = rs.cycles;
      const double rt = (static_cast<double>(rs.t_ns) - static_cast<double>(origin)) * 1e-9;
      if (rt >= 0) {
        try {
          world.set_time(rt);
          world.set_joint_state(
              std::span<const double>(rs.q.data(), static_cast<std::size_t>(rs.dof)));
          const sim::Truth& tr = world.truth();
          std::fprintf(truth, "{\"t\":%.6f,\"min_distance_m\":", rt);
          if (std::isfinite(tr.min_distance_m)) {
            std::fprintf(truth, "%.6f", tr.min_distance_m);
          } else {
            std::fprintf(truth, "null");
          }
          std::fprintf(truth, ",\"closest_object\":%s%s%s,\"q\":[",
                       tr.closest_object >= 0 ? "\"" : "",
                       tr.closest_object >= 0
                           ? sc.objects[static_cast<std::size_t>(tr.closest_object)].id.c_str()
                           : "null",
                       tr.closest_object >= 0 ? "\"" : "");
          for (int k = 0; k < rs.dof; ++k)
            std::fprintf(truth, "%s%.6f", k ? "," : "", rs.q[static_cast<std::size_t>(k)]);
          std::fprintf(truth, "],\"objects\":[");
          for (std::size_t k = 0; k < tr.objects.size(); ++k) {
            std::fprintf(truth, "%s{\"id\":\"%s\",\"distance_m\":%.6f}", k ? "," : "",
                         sc.objects[k].id.c_str(), tr.objects[k].distance_m);
          }
          std::fprintf(truth, "]}\n");
        } catch (const std::invalid_argument&) {
          ++truth_rejected;  // a joint state the arm cannot have: reported in the summary
        }
      }
    }

    // Faults (lockstep: at a step point, so a process is stopped or killed while it sleeps).
    for (auto& c : cams) {
      if (!step) break;
      if (c.fault.kill_at_s && !c.killed && t >= *c.fault.kill_at_s) {
        c.process->signal(SIGKILL);
        c.killed = true;
        if (master) master->free_slot(c.slot);
        std::printf("%st=%.3f fault: killed %s\n", tty ? "\r\033[K" : "", t, c.id.c_str());
      }
      if (c.fault.pause_at_s && !c.paused && t >= *c.fault.pause_at_s) {
        c.process->signal(SIGSTOP);
        c.paused = true;
        if (master) master->set_paused(c.slot, true);  // asleep forever: time goes on
        std::printf("%st=%.3f fault: paused %s\n", tty ? "\r\033[K" : "", t, c.id.c_str());
      }
      if (c.paused && !c.resumed && c.fault.pause_s > 0 &&
          t >= *c.fault.pause_at_s + c.fault.pause_s) {
        c.process->signal(SIGCONT);
        c.resumed = true;
        if (master) master->set_paused(c.slot, false);  // counted again from now
        std::printf("%st=%.3f fault: resumed %s\n", tty ? "\r\033[K" : "", t, c.id.c_str());
      }
    }
    while (step && next_level < faults.levels.size() && t >= faults.levels[next_level].at_s) {
      const hil::LevelChange& lc = faults.levels[next_level++];
      for (std::size_t i = 0; i < cams.size(); ++i) {
        if (cams[i].id == lc.camera) levels[i] = lc.level;
      }
      hil::write_gateway_config(sc, dir, board, gw_port, levels);
      gateway.signal(SIGHUP);
      std::printf("%st=%.3f fault: %s to level %d (gateway.yaml rewritten, SIGHUP)\n",
                  tty ? "\r\033[K" : "", t, lc.camera.c_str(), lc.level);
    }
    if (step && faults.link_cut_at_s && !relay.is_cut() && t >= *faults.link_cut_at_s) {
      relay.cut();
      std::printf("%st=%.3f fault: controller link cut\n", tty ? "\r\033[K" : "", t);
    }

    // Processes that ended on their own.
    for (auto& c : cams) {
      if (!c.killed && c.process->poll()) {
        failure = c.process->name() + " ended (" + c.process->describe() + ", see " +
                  c.process->log_path() + ")";
      }
    }
    if (gateway.poll()) {
      failure = "vigil-gateway ended (" + gateway.describe() + ", see " + gateway.log_path() + ")";
    }
    if (robot.poll()) {
      failure = "vigil-robot-sim ended (" + robot.describe() + ", see " + robot.log_path() + ")";
    }
    if (!failure.empty()) {
      std::printf("%svigil-hil: %s; stopping the run\n", tty ? "\r\033[K" : "", failure.c_str());
      status = 1;
      break;
    }

    const std::uint64_t wall = now_ns();
    if (wall >= next_view) {
      const std::string line =
          status_text(t, duration, tail.newest(), cams, relay.is_cut(), speedup());
      if (tty) {
        std::printf("\r\033[K%s", line.c_str());
      } else {
        std::printf("%s\n", line.c_str());
      }
      std::fflush(stdout);
      next_view = wall + (tty ? 100'000'000u : 1'000'000'000u);
    }
    if (g_stop != 0) {
      std::printf("%svigil-hil: interrupted at t=%.2f s; stopping\n", tty ? "\n" : "", t);
      status = 130;
      break;
    }
    if (step && t >= duration) break;
    if (master && step && master->all_asleep()) {
      // The next instant: the earliest wake-up, or a delayed datagram's due time.
      std::uint64_t next = master->next_wake().value_or(now + 10'000'000);
      for (const auto& c : cams)
        next = std::min(next, c.proxy->next_due_ns());
      master->advance_to(next);
    }
  }
  if (tty) std::printf("\n");
  std::fclose(truth);
  if (master) {
    const double wall = static_cast<double>(now_ns() - wall_start) * 1e-9;
    const double sim = static_cast<double>(master->now_ns() - kLockstepStart) * 1e-9;
    std::printf("lockstep: %.2f s of simulated time in %.2f s of wall-clock time (x%.2f)\n", sim,
                wall, wall > 0 ? sim / wall : 0.0);
    // Lockstep shutdown: SIGTERM, then keep time going so every process wakes, sees it and
    // exits (deterministically: at its next instant, as in realtime at its next loop); after
    // 5 s of wall-clock time time is released to the wall clock and stop_all() takes over.
    for (auto& c : cams) {
      if (c.paused) master->set_paused(c.slot, false);
    }
    std::vector<std::pair<hil::ChildProcess*, int>> procs;
    for (auto& c : cams)
      procs.emplace_back(c.process.get(), c.slot);
    procs.emplace_back(&robot, robot_slot);
    procs.emplace_back(&gateway, gateway_slot);
    for (auto& [p, slot] : procs) {
      if (p->signal(SIGTERM)) p->signal(SIGCONT);
    }
    const std::uint64_t give_up = now_ns() + 5'000'000'000ull;
    while (now_ns() < give_up) {
      bool all_gone = true;
      for (auto& [p, slot] : procs) {
        if (p->poll()) {
          master->free_slot(slot);
        } else {
          all_gone = false;
        }
      }
      if (all_gone) break;
      if (master->wait_all_asleep(10'000'000)) {
        drain(relay, cams, master->now_ns());
        if (const auto next = master->next_wake()) master->advance_to(*next);
      }
    }
    master->release();
  }

  std::vector<hil::ChildProcess*> all;
  for (auto& c : cams)
    all.push_back(c.process.get());
  all.push_back(&gateway);
  all.push_back(&robot);
  for (const std::string& k : hil::stop_all(all, 5.0)) {
    std::printf("vigil-hil: %s did not stop within 5 s of SIGTERM: killed\n", k.c_str());
    status = 1;
  }

  const std::vector<hil::TruthSample> truth_samples =
      hil::read_truth((dir / "truth.jsonl").string());
  hil::RunSummary summary = hil::summarise((dir / "cycles.jsonl").string(), truth_samples);
  for (auto& c : cams) {
    hil::CameraSummary cs;
    cs.id = c.id;
    cs.exit = c.killed ? "killed by the fault injection" : c.process->describe();
    read_camera_log(c.process->log_path(), cs);
    summary.cameras.push_back(cs);
  }
  read_camera_counters(tail.newest(), summary.cameras);
  std::ofstream(dir / "summary.json") << hil::to_json(summary);
  std::printf("%s", hil::to_text(summary).c_str());
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const hil::ProxyStats& p = cams[i].proxy->stats();
    if (p.dropped + p.corrupted + p.duplicated + p.delayed > 0) {
      std::printf(
          "datagram faults %s: %llu of %llu dropped, %llu corrupted, %llu duplicated, "
          "%llu delayed\n",
          cams[i].id.c_str(), static_cast<unsigned long long>(p.dropped),
          static_cast<unsigned long long>(p.from_camera),
          static_cast<unsigned long long>(p.corrupted),
          static_cast<unsigned long long>(p.duplicated),
          static_cast<unsigned long long>(p.delayed));
    }
  }
  if (truth_rejected > 0) {
    std::printf("truth: %llu robot states outside the joint limits were not evaluated\n",
                static_cast<unsigned long long>(truth_rejected));
  }
  std::printf("controller link: %llu bytes to the robot, %llu to the gateway%s\n",
              static_cast<unsigned long long>(relay.stats().to_robot),
              static_cast<unsigned long long>(relay.stats().to_gateway),
              relay.is_cut() ? " (cut)" : "");
  std::printf("outputs: %s/{cycles.jsonl,truth.jsonl,can.log,summary.json}\n", dir.c_str());
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vigil-hil: %s\n\n%s", e.message.c_str(), kUsage);
    return 2;
  }
  if (o.help) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vigil-hil: %s\n", e.what());
    return 1;
  }
}
