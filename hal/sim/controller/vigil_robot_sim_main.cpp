// vigil-robot-sim: a simulated 6-axis robot controller on the controller link
// (shared/controller/CONTROLLER_LINK.md). It follows the robot trajectory of a scenario file,
// publishes joint state every cycle, obeys the gateway's SpeedLimit frames and stops on its own
// watchdog (RobotController); this file adds the transport, the real-time cycle and the log.
// Exit codes: 0 success (duration reached, SIGTERM/SIGINT), 2 bad arguments or scenario
// (nothing started), 1 runtime failure (transport cannot be opened, link error).
#include <signal.h>

#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "hal/can/candump_log.hpp"
#include "hal/can/slcan_transport.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/posix/lockstep_clock.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/sim/controller/robot_controller.hpp"
#include "hal/sim/controller/robot_sim_loop.hpp"
#include "hal/sim/hil/world_bus.hpp"
#include "hal/sim/scenario.hpp"
#include "shared/config/error.hpp"

namespace {

using namespace vigil;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitBadInput = 2;

constexpr const char* kUsage =
    "usage: vigil-robot-sim --scenario FILE (--slcan TTY | --socketcan IFACE | --can-fd N)\n"
    "                       [--candump FILE] [--duration S] [--cycle-ms MS] [--link-id N]\n"
    "                       [--bitrate BPS] [--tty-baud BAUD] [--log-every S]\n"
    "                       [--world-bus FILE] [--lockstep FILE:SLOT]\n"
    "\n"
    "Simulated 6-axis robot controller on the Vigil controller link (CAN message set\n"
    "shared/controller/vigil.dbc). Follows the scenario's robot trajectory, sends JointStateA/B\n"
    "every cycle, ControllerStatus and Heartbeat; scales its program speed by the gateway's\n"
    "SpeedLimit override (bounded deceleration); no valid SpeedLimit for more than 3 cycles ->\n"
    "protective stop. Logs one line per state change and a periodic line.\n"
    "\n"
    "  --scenario FILE   scenario YAML (hal/sim/SCENARIO.md); its robot.trajectory is the program\n"
    "  --slcan TTY       SLCAN (Lawicel) adapter or pty at TTY\n"
    "  --socketcan IFACE SocketCAN raw socket on IFACE (e.g. can0)\n"
    "  --can-fd N        inherited socket fd N carrying struct can_frame (tests)\n"
    "  --candump FILE    log all frames in candump -l format\n"
    "  --duration S      stop after S seconds (default: run until SIGTERM/SIGINT)\n"
    "  --cycle-ms MS     control cycle, 1..1000 ms (default 10)\n"
    "  --link-id N       E2E link id 0..255 (default 86 = 0x56)\n"
    "  --bitrate BPS     SLCAN CAN bit rate (default 500000)\n"
    "  --tty-baud BAUD   SLCAN serial baud (default 115200)\n"
    "  --log-every S     periodic log line every S seconds (default 1; 0: none)\n"
    "  --world-bus FILE  HIL: write the true joint state every cycle to this world bus\n"
    "                    (hal/sim/hil/world_bus.hpp), so the simulated cameras see this robot\n"
    "  --lockstep FILE:SLOT  HIL: run on the lockstep clock of a vigil-hil run (simulated time,\n"
    "                    hal/posix/lockstep_clock.hpp) instead of CLOCK_MONOTONIC; the link is\n"
    "                    then read once per cycle, without waiting\n"
    "  --help            show this help\n"
    "\n"
    "Exit status: 0 success, 2 bad arguments or scenario, 1 runtime failure.\n";

struct Options {
  std::string scenario;
  std::optional<std::string> slcan, socketcan, candump, world_bus;
  std::optional<posix::LockstepSpec> lockstep;
  std::optional<int> can_fd;
  std::optional<double> duration_s;
  int cycle_ms = 10;
  int link_id = ctl::kDefaultLinkId;
  int bitrate = 500000;
  int tty_baud = 115200;
  double log_every_s = 1.0;
  bool help = false;
};

struct UsageError {
  std::string message;
};

template <typename T>
T number(std::string_view opt, const std::string& v, T lo, T hi, const char* what) {
  T x{};
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size() || !(x >= lo && x <= hi)) {
    throw UsageError{std::string(opt) + " needs " + what + ", got '" + v + "'"};
  }
  return x;
}

Options parse_args(int argc, char** argv) {
  Options o;
  bool seen_scenario = false;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    std::optional<std::string> inline_value;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      inline_value = std::string(arg.substr(eq + 1));
      arg = arg.substr(0, eq);
    }
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= argc) throw UsageError{"option " + std::string(arg) + " needs a value"};
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      o.help = true;
    } else if (arg == "--scenario") {
      o.scenario = value();
      seen_scenario = true;
    } else if (arg == "--slcan") {
      o.slcan = value();
    } else if (arg == "--socketcan") {
      o.socketcan = value();
    } else if (arg == "--can-fd") {
      o.can_fd = number<int>(arg, value(), 0, 1 << 20, "a file descriptor number");
    } else if (arg == "--candump") {
      o.candump = value();
    } else if (arg == "--world-bus") {
      o.world_bus = value();
    } else if (arg == "--lockstep") {
      std::string error;
      o.lockstep = posix::parse_lockstep_spec(value(), error);
      if (!o.lockstep) throw UsageError{"--lockstep " + error};
    } else if (arg == "--duration") {
      o.duration_s = number<double>(arg, value(), 1e-3, 1e7, "a positive number of seconds");
    } else if (arg == "--cycle-ms") {
      o.cycle_ms = number<int>(arg, value(), 1, 1000, "an integer 1..1000");
    } else if (arg == "--link-id") {
      o.link_id = number<int>(arg, value(), 0, 255, "an integer 0..255");
    } else if (arg == "--bitrate") {
      o.bitrate = number<int>(arg, value(), 1, 1000000, "a bit rate in bit/s");
    } else if (arg == "--tty-baud") {
      o.tty_baud = number<int>(arg, value(), 1, 4000000, "a baud rate");
    } else if (arg == "--log-every") {
      o.log_every_s = number<double>(arg, value(), 0.0, 1e6, "a number of seconds >= 0");
    } else {
      throw UsageError{"unknown argument '" + std::string(argv[i]) + "'"};
    }
  }
  if (o.help) return o;
  if (!seen_scenario || o.scenario.empty()) throw UsageError{"--scenario FILE is required"};
  const int transports = (o.slcan ? 1 : 0) + (o.socketcan ? 1 : 0) + (o.can_fd ? 1 : 0);
  if (transports != 1) {
    throw UsageError{"exactly one of --slcan TTY, --socketcan IFACE, --can-fd N is required"};
  }
  return o;
}

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

void log_state(double t, const sim::RobotController& c) {
  std::printf("t=%.3f state mode=%s reason=%s watchdog=%s override=%.3f limit=%.3f\n", t,
              ctl::to_string(c.mode()).data(), ctl::to_string(c.stop_reason()).data(),
              ctl::to_string(c.watchdog()).data(), c.applied_override(),
              c.last_limit().override_fraction);
  std::fflush(stdout);
}

void log_periodic(double t, const sim::RobotController& c, const hal::CanTransport& link,
                  std::uint64_t overruns) {
  const ctl::E2EStats& s = c.receiver().stats(ctl::MessageId::kSpeedLimit);
  const auto& q = c.joints();
  std::printf(
      "t=%.3f mode=%s override=%.3f program_t=%.3f q=[%.3f %.3f %.3f %.3f %.3f %.3f] "
      "limits accepted=%llu corrupted=%llu masquerade=%llu repeated=%llu wrong_order=%llu "
      "loss=%llu invalid=%llu length=%llu timeouts=%llu insertions=%llu sent=%llu "
      "send_dropped=%llu overruns=%llu\n",
      t, ctl::to_string(c.mode()).data(), c.applied_override(), c.program_time(), q[0], q[1], q[2],
      q[3], q[4], q[5], static_cast<unsigned long long>(s.accepted),
      static_cast<unsigned long long>(s.corrupted), static_cast<unsigned long long>(s.masquerades),
      static_cast<unsigned long long>(s.repetitions),
      static_cast<unsigned long long>(s.wrong_order), static_cast<unsigned long long>(s.loss_jumps),
      static_cast<unsigned long long>(s.invalid_values),
      static_cast<unsigned long long>(s.length_errors), static_cast<unsigned long long>(s.timeouts),
      static_cast<unsigned long long>(c.receiver().insertions()),
      static_cast<unsigned long long>(link.stats().sent),
      static_cast<unsigned long long>(link.stats().send_dropped),
      static_cast<unsigned long long>(overruns));
  std::fflush(stdout);
}

int run(const Options& o) {
  sim::Scenario scenario;
  try {
    scenario = sim::load_scenario(o.scenario);
  } catch (const config::Error& e) {
    std::fprintf(stderr, "vigil-robot-sim: %s\n", e.what());
    return kExitBadInput;
  }
  if (scenario.robot.model.dof != static_cast<int>(ctl::kJoints)) {
    std::fprintf(stderr, "vigil-robot-sim: %s: robot: %d joints, the controller link carries %zu\n",
                 o.scenario.c_str(), scenario.robot.model.dof, ctl::kJoints);
    return kExitBadInput;
  }
  const sim::JointTrajectory program(scenario.robot.trajectory);

  std::string error;
  std::unique_ptr<hal::CanTransport> transport;
  std::string link_text;
  if (o.slcan) {
    hal::SlcanOptions so;
    so.bitrate = o.bitrate;
    so.tty_baud = o.tty_baud;
    transport = hal::SlcanTransport::open(*o.slcan, so, error);
    link_text = "slcan " + *o.slcan;
  } else if (o.socketcan) {
    transport = hal::SocketCanTransport::open(*o.socketcan, error);
    link_text = "socketcan " + *o.socketcan;
  } else {
    transport = hal::SocketCanTransport::from_fd(*o.can_fd, "fd" + std::to_string(*o.can_fd));
    link_text = "fd " + std::to_string(*o.can_fd);
  }
  if (!transport) {
    std::fprintf(stderr, "vigil-robot-sim: %s\n", error.c_str());
    return kExitRuntime;
  }
  std::unique_ptr<hal::CandumpLog> dump;
  std::unique_ptr<hal::LoggingTransport> logged;
  if (o.candump) {
    dump = hal::CandumpLog::open(*o.candump, error);
    if (!dump) {
      std::fprintf(stderr, "vigil-robot-sim: %s\n", error.c_str());
      return kExitRuntime;
    }
    logged = std::make_unique<hal::LoggingTransport>(*transport, *dump);
  }
  hal::CanTransport& link = logged ? static_cast<hal::CanTransport&>(*logged) : *transport;
  std::unique_ptr<hil::WorldBus> bus;
  if (o.world_bus) {
    bus = hil::WorldBus::open(*o.world_bus, error);
    if (!bus) {
      std::fprintf(stderr, "vigil-robot-sim: --world-bus %s\n", error.c_str());
      return kExitRuntime;
    }
    if (bus->dof() != static_cast<int>(ctl::kJoints)) {
      std::fprintf(stderr, "vigil-robot-sim: --world-bus %s: %d joints, the robot has %zu\n",
                   o.world_bus->c_str(), bus->dof(), ctl::kJoints);
      return kExitBadInput;
    }
  }

  sim::RobotSimConfig cfg;
  cfg.cycle_ns = static_cast<std::uint64_t>(o.cycle_ms) * 1'000'000u;
  cfg.link_id = static_cast<std::uint8_t>(o.link_id);
  posix::MonotonicClock monotonic;
  std::unique_ptr<posix::LockstepClock> lockstep;
  if (o.lockstep) {
    lockstep = posix::LockstepClock::open(o.lockstep->path, o.lockstep->slot, error);
    if (!lockstep) {
      std::fprintf(stderr, "vigil-robot-sim: --lockstep %s\n", error.c_str());
      return kExitBadInput;
    }
  }
  hal::Clock& clock = lockstep ? static_cast<hal::Clock&>(*lockstep) : monotonic;
  const std::uint64_t start = clock.now_ns();
  sim::RobotController controller(cfg, program, start);
  if (bus) bus->write_robot(start, controller.joints());

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  std::printf(
      "vigil-robot-sim: scenario %s, %zu joints, program %.2f s, link %s, cycle %d ms, "
      "watchdog %d cycles, link id 0x%02X\n",
      o.scenario.c_str(), ctl::kJoints, program.period(), link_text.c_str(), o.cycle_ms,
      cfg.watchdog_cycles, o.link_id);
  log_state(0.0, controller);

  const std::uint64_t end =
      o.duration_s ? start + static_cast<std::uint64_t>(std::llround(*o.duration_s * 1e9)) : 0;
  const std::uint64_t log_every = static_cast<std::uint64_t>(std::llround(o.log_every_s * 1e9));
  std::uint64_t next_log = start + log_every;
  sim::RobotSimLoop loop(controller, link, clock, cfg.cycle_ns, lockstep != nullptr);
  int status = kExitOk;
  while (!g_stop && (end == 0 || clock.now_ns() < end)) {
    const sim::CycleReport r = loop.run_cycle();
    if (bus) bus->write_robot(r.now_ns, controller.joints());
    const double t = static_cast<double>(r.now_ns - start) * 1e-9;
    if (r.link_closed) {
      std::printf("t=%.3f link closed by the other end (%s): no more limits\n", t,
                  std::string(link.last_error()).c_str());
    }
    if (r.link_error) {
      std::fprintf(stderr, "vigil-robot-sim: %s\n", std::string(link.last_error()).c_str());
      status = kExitRuntime;
      break;
    }
    if (r.step.state_changed) log_state(t, controller);
    if (log_every != 0 && r.now_ns >= next_log) {
      log_periodic(t, controller, link, loop.overruns());
      next_log += log_every;
    }
  }
  const double t = static_cast<double>(clock.now_ns() - start) * 1e-9;
  log_periodic(t, controller, link, loop.overruns());
  std::printf("vigil-robot-sim: stopped after %llu cycles, %.3f s\n",
              static_cast<unsigned long long>(controller.cycles()), t);
  if (dump) dump->flush();
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vigil-robot-sim: %s\n\n%s", e.message.c_str(), kUsage);
    return kExitBadInput;
  }
  if (o.help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vigil-robot-sim: %s\n", e.what());
    return kExitRuntime;
  }
}
