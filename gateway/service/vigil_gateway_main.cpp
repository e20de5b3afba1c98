// vigil-gateway: the master service. Reads its configuration (errors name file, key, reason;
// nothing starts on an error), opens the camera port and the controller link, then runs the
// cycle every cycle_s until SIGTERM/SIGINT, when it sends a last zero-speed frame and exits 0.
// Logs with spdlog: key=value lines, a status line every status_period_s, every state change.
//
//   vigil-gateway --config FILE [--can-fd N] [--cycles N] [--duration S] [--cycles-jsonl FILE]
//
// --cycles-jsonl writes one JSON object per cycle (cycle_log.hpp) for tools and plots.
// --can-fd adopts an open descriptor as the controller link (an SLCAN pty or a socketpair
// carrying struct can_frame, per the configured transport): for tests and the HIL runner.
#include <signal.h>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>

#include "gateway/service/cycle_log.hpp"
#include "gateway/service/gateway.hpp"
#include "gateway/service/status_line.hpp"
#include "hal/can/candump_log.hpp"
#include "hal/can/slcan_transport.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "shared/config/error.hpp"

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) {
  g_stop.store(true);
}

constexpr const char* kUsage =
    "usage: vigil-gateway --config FILE [--can-fd N] [--cycles N] [--duration S]\n"
    "                     [--cycles-jsonl FILE]\n";

struct Args {
  std::string config;
  std::optional<int> can_fd;
  std::optional<long> cycles;
  std::optional<double> duration_s;
  std::string cycles_jsonl;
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
    if (k != "--config" && k != "--can-fd" && k != "--cycles" && k != "--duration" &&
        k != "--cycles-jsonl") {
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
    cycle_log = vigil::gateway::CycleLog::open(args->cycles_jsonl, error);
    if (!cycle_log) {
      std::fprintf(stderr, "vigil-gateway: --cycles-jsonl: %s\n", error.c_str());
      return 2;
    }
  }
  vigil::posix::MonotonicClock clock;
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
  log->info("event=start config={} listen_port={} cameras={} controller={} cycle_s={}", config.path,
            gw->local_port(), config.cameras.size(), can->name(), config.cycle_s);

  const auto period = static_cast<std::uint64_t>(std::llround(config.cycle_s * 1e9));
  const auto status_period = static_cast<std::uint64_t>(std::llround(config.status_period_s * 1e9));
  const std::uint64_t start = clock.now_ns();
  std::uint64_t next = start;
  std::uint64_t next_status = start;
  long cycles = 0;
  vigil::gateway::SafetyState last_state = vigil::gateway::SafetyState::kProtectiveStop;
  std::uint32_t last_faults = ~0u;
  while (!g_stop.load()) {
    const vigil::gateway::CycleReport& r = gw->cycle();
    ++cycles;
    if (cycle_log) cycle_log->write(r);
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
    const std::uint64_t now = clock.now_ns();
    if (next < now) next = now;  // late: the next cycle starts at once (overrun is detected)
    clock.sleep_until(next);
  }
  gw->send_stop();
  if (candump) candump->flush();
  if (cycle_log) cycle_log->flush();
  log->info("event=stop cycles={} reason={}", cycles, g_stop.load() ? "signal" : "done");
  return 0;
}
