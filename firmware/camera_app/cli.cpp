#include "firmware/camera_app/cli.hpp"

#include <charconv>
#include <stdexcept>

#include "hal/posix/lockstep_clock.hpp"

namespace vigil::firmware {

namespace {

template <class T>
T parse_number(const std::string& option, const std::string& text, T lo, T hi) {
  T v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) {
    throw std::invalid_argument(option + " '" + text + "': expected an integer in " +
                                std::to_string(lo) + ".." + std::to_string(hi));
  }
  return v;
}

}  // namespace

const char* usage() {
  return "usage: vigil-cam --board FILE (--camera FILE | --scenario FILE --camera-id ID)\n"
         "                 --gateway HOST:PORT [--level L] [--frames N] [--no-pacing]\n"
         "                 [--node-id N] [--gateway-id N] [--world-bus FILE]\n"
         "                 [--lockstep FILE:SLOT]\n"
         "  --lockstep FILE:SLOT  simulated time: the lockstep clock of a vigil-hil run (its file\n"
         "                        and this process's slot) instead of CLOCK_MONOTONIC\n";
}

CliOptions parse_cli(const std::vector<std::string>& args) {
  CliOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + ": missing value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--board") {
      o.board = value();
    } else if (a == "--camera") {
      o.camera_file = value();
    } else if (a == "--scenario") {
      o.scenario = value();
    } else if (a == "--camera-id") {
      o.camera_id = value();
    } else if (a == "--gateway") {
      o.gateway = value();
    } else if (a == "--level") {
      o.level = parse_number<int>(a, value(), 0, 5);
    } else if (a == "--frames") {
      o.frames = parse_number<std::uint64_t>(a, value(), 1, std::uint64_t{1} << 40);
    } else if (a == "--no-pacing") {
      o.pacing = false;
    } else if (a == "--node-id") {
      o.node_id = parse_number<std::uint16_t>(a, value(), 1, 0xFFFE);
    } else if (a == "--world-bus") {
      o.world_bus = value();
    } else if (a == "--lockstep") {
      std::string error;
      const auto spec = posix::parse_lockstep_spec(value(), error);
      if (!spec) throw std::invalid_argument("--lockstep " + error);
      o.lockstep_file = spec->path;
      o.lockstep_slot = spec->slot;
    } else if (a == "--gateway-id") {
      o.gateway_id = parse_number<std::uint16_t>(a, value(), 0, 0xFFFE);
    } else {
      throw std::invalid_argument("unknown option '" + a + "'");
    }
  }
  if (o.help) return o;
  if (o.board.empty()) throw std::invalid_argument("--board FILE is required");
  if (o.camera_file.empty() == o.scenario.empty()) {
    throw std::invalid_argument("give exactly one of --camera FILE and --scenario FILE");
  }
  if (!o.scenario.empty() && o.camera_id.empty()) {
    throw std::invalid_argument("--scenario needs --camera-id ID");
  }
  if (o.scenario.empty() && !o.camera_id.empty()) {
    throw std::invalid_argument(
        "--camera-id goes with --scenario (a camera file names its camera)");
  }
  if (!o.world_bus.empty() && o.scenario.empty()) {
    throw std::invalid_argument("--world-bus goes with --scenario (the simulated world)");
  }
  if (o.gateway.empty()) throw std::invalid_argument("--gateway HOST:PORT is required");
  if (o.node_id && *o.node_id == o.gateway_id) {
    throw std::invalid_argument("--node-id equals --gateway-id");
  }
  return o;
}

}  // namespace vigil::firmware
