// vigil-gateway: the master service. Reads its configuration (errors name file, key, reason;
// nothing starts on an error), opens the camera port and the controller link, then runs the
// cycle every cycle_s until SIGTERM/SIGINT, when it sends a last zero-speed frame and exits 0.
// SIGHUP re-reads the file: changed camera levels take effect at once (sent to the camera).
// Logs with spdlog: key=value lines, a status line every status_period_s, every state change.
//
//   vigil-gateway --config FILE [--can-fd N] [--cycles N] [--duration S] [--cycles-jsonl FILE]
//                 [--time-origin-ns NS] [--snapshots-jsonl FILE] [--snapshot-every N]
//                 [--web HOST:PORT] [--web-allow-remote] [--lockstep FILE:SLOT]
//
// --cycles-jsonl writes one JSON object per cycle (cycle_log.hpp) for tools and plots, flushed
// every cycle so a runner can follow it; --time-origin-ns makes its times seconds since that
// CLOCK_MONOTONIC time (the HIL runner's scenario origin, the time base of its truth.jsonl).
// --snapshots-jsonl writes the 3D scene (snapshot.hpp) of every Nth cycle (--snapshot-every,
// default 100) and of each new distance minimum and state change. --web serves the live view
// (gateway/web/WEB.md) in the loop's idle time, loopback only unless --web-allow-remote.
// --can-fd adopts an open descriptor as the controller link (an SLCAN pty or a socketpair
// carrying struct can_frame, per the configured transport): for tests and the HIL runner.
// --lockstep runs on the simulated time of a vigil-hil run (hal/posix/lockstep_clock.hpp) instead
// of CLOCK_MONOTONIC; the web view is then served once per cycle without waiting (a wait on the
// wall clock would hold simulated time).
#include <signal.h>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "gateway/service/cycle_log.hpp"
#include "gateway/service/gateway.hpp"
#include "gateway/service/snapshot.hpp"
#include "gateway/service/status_line.hpp"
#include "gateway/web/web_server.hpp"
#include "hal/can/candump_log.hpp"
#include "hal/can/slcan_transport.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/posix/lockstep_clock.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "shared/config/error.hpp"

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) {
  g_stop.store(true);
}

// SIGHUP: re-read the configuration file; changed camera levels take effect (the camera is sent
// the new level), other changes need a restart and are ignored.
std::atomic<bool> g_reload{false};
void on_hangup(int) {
  g_reload.store(true);
}

constexpr const char* kUsage =
    "usage: vigil-gateway --config FILE [--can-fd N] [--cycles N] [--duration S]\n"
    "                     [--cycles-jsonl FILE] [--time-origin-ns NS]\n"
    "                     [--snapshots-jsonl FILE] [--snapshot-every N]\n"
    "                     [--web HOST:PORT] [--web-allow-remote] [--lockstep FILE:SLOT]\n";

struct Args {
  std::string config;
  std::optional<int> can_fd;
  std::optional<long> cycles;
  std::optional<double> duration_s;
  std::string cycles_jsonl;
  std::uint64_t time_origin_ns = 0;
  std::string snapshots_jsonl;
  long snapshot_every = 100;
  std::string web;
  bool web_allow_remote = false;
  std::optional<vigil::posix::LockstepSpec> lockstep;
};

int usage_error(const std::string& what) {
  std::fprintf(stderr, "vigil-gateway: %s\n%s", what.c_str(), kUsage);
  return 2;
}

template <class T>
bool parse_number(std::string_view s, T& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::optional<Args> parse_args(int argc, char** argv, int& code) {
  Args a;
  code = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string_view k = argv[i];
    if (k == "--help" || k == "-h") {
      std::fputs(kUsage, stdout);
      return std::nullopt;
    }
    if (k == "--web-allow-remote") {
      a.web_allow_remote = true;
      continue;
    }
    if (k != "--config" && k != "--can-fd" && k != "--cycles" && k != "--duration" &&
        k != "--cycles-jsonl" && k != "--time-origin-ns" && k != "--snapshots-jsonl" &&
        k != "--snapshot-every" && k != "--web" && k != "--lockstep") {
      code = usage_error("unknown option " + std::string(k));
      return std::nullopt;
    }
    if (i + 1 >= argc) {
      code = usage_error("missing value after " + std::string(k));
      return std::nullopt;
    }
    const std::string_view v = argv[++i];
    if (k == "--config") {
      a.config = v;
    } else if (k == "--cycles-jsonl") {
      a.cycles_jsonl = v;
    } else if (k == "--snapshots-jsonl") {
      a.snapshots_jsonl = v;
    } else if (k == "--web") {
      a.web = v;
    } else if (k == "--lockstep") {
      std::string error;
      a.lockstep = vigil::posix::parse_lockstep_spec(v, error);
      if (!a.lockstep) {
        code = usage_error("--lockstep " + error);
        return std::nullopt;
      }
    } else if (k == "--snapshot-every") {
      long n = 0;
      if (!parse_number(v, n) || n <= 0) {
        code = usage_error("--snapshot-every: expected a positive integer, got '" + std::string(v) +
                           "'");
        return std::nullopt;
      }
      a.snapshot_every = n;
    } else if (k == "--time-origin-ns") {
      if (!parse_number(v, a.time_origin_ns)) {
        code = usage_error("--time-origin-ns: expected nanoseconds >= 0, got '" + std::string(v) +
                           "'");
        return std::nullopt;
      }
    } else if (k == "--can-fd") {
      int fd = -1;
      if (!parse_number(v, fd) || fd < 0) {
        code = usage_error("--can-fd: expected a file descriptor number, got '" + std::string(v) +
                           "'");
        return std::nullopt;
      }
      a.can_fd = fd;
    } else if (k == "--cycles") {
      long n = 0;
      if (!parse_number(v, n) || n <= 0) {
        code = usage_error("--cycles: expected a positive integer, got '" + std::string(v) + "'");
        return std::nullopt;
      }
      a.cycles = n;
    } else {  // --duration
      double d = 0;
      if (!parse_number(v, d) || !(d > 0) || !std::isfinite(d)) {
        code = usage_error("--duration: expected seconds > 0, got '" + std::string(v) + "'");
        return std::nullopt;
      }
      a.duration_s = d;
    }
  }
  if (a.config.empty()) {
    code = usage_error("--config FILE is required");
    return std::nullopt;
  }
  if (a.web_allow_remote && a.web.empty()) {
    code = usage_error("--web-allow-remote needs --web HOST:PORT");
    return std::nullopt;
  }
  return a;
}

std::unique_ptr<vigil::hal::CanTransport> open_controller(const vigil::gateway::ControllerConfig& c,
                                                          std::optional<int> fd,
                                                          std::string& error) {
  using vigil::gateway::Transport;
  if (c.transport == Transport::kSlcan) {
    vigil::hal::SlcanOptions o;
    o.bitrate = static_cast<int>(c.bitrate);
    if (fd) return vigil::hal::SlcanTransport::from_fd(*fd, c.device, o, error);
    return vigil::hal::SlcanTransport::open(c.device, o, error);
  }
  if (fd) return vigil::hal::SocketCanTransport::from_fd(*fd, c.device);
  return vigil::hal::SocketCanTransport::open(c.device, error);
}

}  // namespace

int main(int argc, char** argv) {
  int code = 0;
  const auto args = parse_args(argc, argv, code);
  if (!args) return code;
  auto log = spdlog::stdout_logger_st("vigil-gateway");
  log->set_pattern("%Y-%m-%dT%H:%M:%S.%e %l %v");
  log->flush_on(spdlog::level::info);

  vigil::gateway::GatewayConfig config;
  try {
    config = vigil::gateway::load_gateway_config(args->config);
  } catch (const vigil::config::Error& e) {
    std::fprintf(stderr, "vigil-gateway: %s\n", e.what());
    return 2;
  }
  std::string error;
  vigil::posix::MonotonicClock monotonic;
  std::unique_ptr<vigil::posix::LockstepClock> lockstep;
  if (args->lockstep) {
    lockstep = vigil::posix::LockstepClock::open(args->lockstep->path, args->lockstep->slot, error);
    if (!lockstep) {
      std::fprintf(stderr, "vigil-gateway: --lockstep %s\n", error.c_str());
      return 2;
    }
  }
  vigil::hal::Clock& clock = lockstep ? static_cast<vigil::hal::Clock&>(*lockstep) : monotonic;
  std::unique_ptr<vigil::gateway::SnapshotLog> snapshots;
  if (!args->snapshots_jsonl.empty()) {
    snapshots = vigil::gateway::SnapshotLog::open(args->snapshots_jsonl, config,
                                                  static_cast<std::uint64_t>(args->snapshot_every),
                                                  args->time_origin_ns, error);
    if (!snapshots) {
      std::fprintf(stderr, "vigil-gateway: --snapshots-jsonl: %s\n", error.c_str());
      return 2;
    }
  }
  std::unique_ptr<vigil::web::WebServer> web;
  std::unique_ptr<vigil::gateway::SnapshotBuilder> web_scene;
  std::vector<char> web_cycle(16384);
  if (!args->web.empty()) {
    vigil::web::WebOptions wo;
    wo.allow_remote = args->web_allow_remote;
    web = vigil::web::WebServer::open(args->web, wo, error);
    if (!web) {
      std::fprintf(stderr, "vigil-gateway: %s\n", error.c_str());
      return 2;
    }
    web_scene = std::make_unique<vigil::gateway::SnapshotBuilder>(config);
  }
  auto link = open_controller(config.controller, args->can_fd, error);
  if (!link) {
    std::fprintf(stderr, "vigil-gateway: %s: controller: %s\n", config.path.c_str(), error.c_str());
    return 2;
  }
  std::unique_ptr<vigil::hal::CandumpLog> candump;
  std::unique_ptr<vigil::hal::LoggingTransport> logged;
  vigil::hal::CanTransport* can = link.get();
  if (!config.controller.candump.empty()) {
    candump = vigil::hal::CandumpLog::open(config.controller.candump, error);
    if (!candump) {
      std::fprintf(stderr, "vigil-gateway: %s: controller.candump: %s\n", config.path.c_str(),
                   error.c_str());
      return 2;
    }
    logged = std::make_unique<vigil::hal::LoggingTransport>(*link, *candump);
    can = logged.get();
  }
  std::unique_ptr<vigil::gateway::CycleLog> cycle_log;
  if (!args->cycles_jsonl.empty()) {
    cycle_log = vigil::gateway::CycleLog::open(args->cycles_jsonl, error, config.cameras.size(),
                                               args->time_origin_ns);
    if (!cycle_log) {
      std::fprintf(stderr, "vigil-gateway: --cycles-jsonl: %s\n", error.c_str());
      return 2;
    }
  }
  std::unique_ptr<vigil::gateway::Gateway> gw;
  try {
    // A new session id at every start (PROTOCOL.md 3): non-zero, unpredictable.
    std::random_device rd;
    const std::uint32_t session = rd() | 1u;
    gw = std::make_unique<vigil::gateway::Gateway>(config, *can, clock, session);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vigil-gateway: %s: %s\n", config.path.c_str(), e.what());
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  struct sigaction hup {};
  hup.sa_handler = on_hangup;
  sigaction(SIGHUP, &hup, nullptr);
  log->info("event=start config={} listen_port={} cameras={} controller={} cycle_s={}", config.path,
            gw->local_port(), config.cameras.size(), can->name(), config.cycle_s);
  if (web) {
    log->info("event=web url=http://{}:{}/", args->web.substr(0, args->web.rfind(':')),
              web->port());
  }

  const auto period = static_cast<std::uint64_t>(std::llround(config.cycle_s * 1e9));
  const auto status_period = static_cast<std::uint64_t>(std::llround(config.status_period_s * 1e9));
  const std::uint64_t start = clock.now_ns();
  std::uint64_t next = start;
  std::uint64_t next_status = start;
  long cycles = 0;
  vigil::gateway::SafetyState last_state = vigil::gateway::SafetyState::kProtectiveStop;
  std::uint32_t last_faults = ~0u;
  std::vector<std::uint32_t> logged_digest(config.cameras.size(), 0);  // per camera
  std::vector<std::uint32_t> logged_calibration(config.cameras.size(), 0);
  while (!g_stop.load()) {
    if (g_reload.exchange(false)) {
      try {
        const vigil::gateway::GatewayConfig fresh =
            vigil::gateway::load_gateway_config(args->config);
        for (std::size_t i = 0; i < fresh.cameras.size() && i < config.cameras.size(); ++i) {
          const int level = fresh.cameras[i].level;
          if (level == gw->config().cameras[i].level) continue;
          gw->set_camera_level(i, level);
          log->info("event=reload camera={} level={}", fresh.cameras[i].file.id, level);
        }
      } catch (const std::exception& e) {
        log->error("event=reload_failed error=\"{}\" (configuration unchanged)", e.what());
      }
    }
    const vigil::gateway::CycleReport& r = gw->cycle();
    ++cycles;
    if (cycle_log) {
      cycle_log->write(r);
      cycle_log->flush();
    }
    if (snapshots) snapshots->offer(*gw, r);
    if (web) {
      const double t =
          static_cast<double>(static_cast<std::int64_t>(r.t_ns - args->time_origin_ns));
      web->add_history({t * 1e-9,
                        r.has_distance ? r.distance_m : std::numeric_limits<double>::quiet_NaN(),
                        r.speed_limit, to_string(r.state)});
    }
    // A camera's digest that is not the gateway's, once per new value (PROTOCOL.md 5.5.1, 5.5.2).
    for (std::size_t i = 0; i < r.cameras.size() && i < logged_digest.size(); ++i) {
      const vigil::gateway::CameraCycleStatus& c = r.cameras[i];
      const auto report = [&](const char* what, std::uint32_t digest, bool same,
                              std::uint32_t& last, std::uint32_t expected,
                              const std::string& file) {
        if (digest == 0 || digest == last) return;
        last = digest;
        if (same) return;
        log->error(
            "event=camera_{} camera={} digest={:08x} expected={:08x} (the board runs another {} "
            "than {}: protective stop until it runs this one)",
            what, config.cameras[i].file.id, digest, expected, what, file);
      };
      report("workcell", c.workcell_digest, c.workcell_same, logged_digest[i],
             config.workcell_digest, config.path);
      report("calibration", c.calibration_digest, c.calibration_same, logged_calibration[i],
             gw->expected_calibration_digest(i), config.cameras[i].file.path);
    }
    if (r.state != last_state || r.faults != last_faults) {
      log->info("event=state state={} faults={} latched={} limit={:.2f}", to_string(r.state),
                r.faults ? vigil::gateway::fault_names(r.faults) : "-",
                vigil::gateway::fault_names(r.latched), r.speed_limit);
      last_state = r.state;
      last_faults = r.faults;
    }
    if (r.t_ns >= next_status) {
      log->info("status {}", vigil::gateway::status_line(r));
      next_status += status_period;
    }
    if (args->cycles && cycles >= *args->cycles) break;
    if (args->duration_s && static_cast<double>(r.t_ns - start) * 1e-9 >= *args->duration_s) break;
    next += period;
    std::uint64_t now = clock.now_ns();
    if (next < now) next = now;  // late: the next cycle starts at once (overrun is detected)
    // The web view only in the idle time before the next cycle, never blocking on a browser.
    while (web) {
      web->poll(now);
      if (web->state_wanted()) {
        const std::size_t n = vigil::gateway::format_cycle_json(r, web_cycle, args->time_origin_ns);
        // The scene (up to SnapshotOptions::max_clips intersections) only with time to spare
        // before the next cycle; otherwise the cycle alone ("scene": null), which is cheap.
        const std::string_view scene = now + period / 3 < next
                                           ? web_scene->build(*gw, r, "web", args->time_origin_ns)
                                           : std::string_view{};
        const std::string_view parts[] = {"{\"cycle\":",
                                          {web_cycle.data(), n},
                                          ",\"scene\":",
                                          scene.empty() ? std::string_view("null") : scene,
                                          "}"};
        if (n > 0) web->set_state(parts);
        web->poll(clock.now_ns());
      }
      now = clock.now_ns();
      if (lockstep || now + 1'000'000 >= next) break;
      web->wait(next - now - 1'000'000);
      now = clock.now_ns();
    }
    clock.sleep_until(next);
  }
  gw->send_stop();
  if (candump) candump->flush();
  if (cycle_log) {
    cycle_log->flush();
    log->info("event=cycle_log lines={} errors={}", cycle_log->lines(), cycle_log->errors());
  }
  if (snapshots) {
    snapshots->flush();
    log->info("event=snapshots lines={} errors={} incomplete={}", snapshots->lines(),
              snapshots->errors(), snapshots->builder().incomplete());
  }
  if (web) {
    const vigil::web::WebCounters& c = web->counters();
    log->info("event=web_stats accepted={} answered={} refused={} busy={} timed_out={}", c.accepted,
              c.answered, c.refused, c.busy, c.timed_out);
  }
  log->info("event=stop cycles={} reason={}", cycles, g_stop.load() ? "signal" : "done");
  return 0;
}
