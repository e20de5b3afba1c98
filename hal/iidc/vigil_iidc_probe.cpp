// vigil-iidc-probe: bring-up tool for an IIDC (FireWire) colour camera on a board. Lists the
// cameras on the bus, opens one the way the firmware does (IidcFrameSource with the camera
// file's `iidc:` block), captures frames and prints per frame its sequence number, flags and
// age, then the source's statistics; optionally saves the last frame's raw Bayer mosaic as a PGM
// (cv2.imread(f, cv2.IMREAD_GRAYSCALE) + cv2.cvtColor(..., cv2.COLOR_Bayer*2BGR) shows whether
// the pattern is right). See hal/iidc/README.md.
// Exit codes: 0 success, 2 bad arguments or configuration (nothing opened), 1 runtime failure
// (no camera, a libdc1394 call failed, a capture error or timeout).
#include <time.h>

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hal/iidc/dc1394_device.hpp"
#include "hal/iidc/iidc_frame_source.hpp"
#include "shared/config/error.hpp"

namespace {

using namespace vigil;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitBadInput = 2;

constexpr const char* kUsage =
    "usage: vigil-iidc-probe [--list] [--config FILE] [--guid 0xGUID] [--mode NAME] [--fps F]\n"
    "                        [--bayer P] [--size WxH] [--ring N] [--frames N] [--timeout-ms T]\n"
    "                        [--save FILE.pgm]\n"
    "\n"
    "Opens an IIDC camera as the firmware's colour source does and captures frames.\n"
    "\n"
    "  --list           list the cameras on the bus and exit\n"
    "  --config FILE    YAML file whose top-level `iidc:` block configures the camera (a camera\n"
    "                   file); the options below override its keys\n"
    "  --guid 0xGUID    camera to open (default: the only one on the bus)\n"
    "  --mode NAME      e.g. format7_0_raw8, 640x480_mono8 (default: automatic)\n"
    "  --fps F          frame rate (default 30)\n"
    "  --bayer P        rggb, grbg, gbrg or bggr (default: as the camera reports)\n"
    "  --size WxH       image size the pipeline expects (default 640x480)\n"
    "  --ring N         DMA ring buffers, 2..64 (default 4)\n"
    "  --frames N       frames to capture, >= 1 (default 30)\n"
    "  --timeout-ms T   per-frame timeout (default 1000)\n"
    "  --save FILE.pgm  write the last frame's raw mosaic as an 8-bit PGM\n"
    "  --help           show this help\n"
    "\n"
    "Exit status: 0 success, 2 bad arguments or configuration, 1 runtime failure.\n";

struct UsageError {
  std::string message;
};

// CLOCK_MONOTONIC, the HAL time base of a Linux board.
class MonotonicClock final : public hal::Clock {
 public:
  std::uint64_t now_ns() const override {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u +
           static_cast<std::uint64_t>(ts.tv_nsec);
  }
  void sleep_until(std::uint64_t t_ns) override {
    timespec ts{static_cast<time_t>(t_ns / 1'000'000'000u),
                static_cast<long>(t_ns % 1'000'000'000u)};
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
  }
};

template <class T>
T parse_number(std::string_view flag, std::string_view text, T min) {
  T v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < min) {
    throw UsageError{std::string(flag) + ": expected a number >= " + std::to_string(min) +
                     ", got '" + std::string(text) + "'"};
  }
  return v;
}

struct Options {
  bool list = false;
  bool help = false;
  std::optional<std::string> config;
  std::optional<std::string> guid, mode, bayer;
  std::optional<double> fps;
  int width = 640, height = 480, ring = 4;
  std::uint64_t frames = 30, timeout_ms = 1000;
  std::optional<std::string> save;
};

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&]() -> std::string_view {
      if (i + 1 >= argc) throw UsageError{std::string(a) + ": missing value"};
      return argv[++i];
    };
    if (a == "--help") {
      o.help = true;
    } else if (a == "--list") {
      o.list = true;
    } else if (a == "--config") {
      o.config = std::string(value());
    } else if (a == "--guid") {
      o.guid = std::string(value());
    } else if (a == "--mode") {
      o.mode = std::string(value());
    } else if (a == "--bayer") {
      o.bayer = std::string(value());
    } else if (a == "--fps") {
      const std::string v(value());
      char* end = nullptr;
      const double f = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(f > 0.0) || f > 240.0) {
        throw UsageError{"--fps: expected a number in (0, 240], got '" + v + "'"};
      }
      o.fps = f;
    } else if (a == "--size") {
      const std::string_view v = value();
      const std::size_t x = v.find('x');
      if (x == std::string_view::npos) throw UsageError{"--size: expected WxH, e.g. 640x480"};
      o.width = parse_number<int>("--size", v.substr(0, x), 2);
      o.height = parse_number<int>("--size", v.substr(x + 1), 2);
    } else if (a == "--ring") {
      o.ring = parse_number<int>("--ring", value(), 2);
    } else if (a == "--frames") {
      o.frames = parse_number<std::uint64_t>("--frames", value(), 1);
    } else if (a == "--timeout-ms") {
      o.timeout_ms = parse_number<std::uint64_t>("--timeout-ms", value(), 1);
    } else if (a == "--save") {
      o.save = std::string(value());
    } else {
      throw UsageError{"unknown argument '" + std::string(a) + "'"};
    }
  }
  return o;
}

// The `iidc:` block as the options give it: a camera file's block, overridden by flags (the
// flags go through the same reader, so they are checked the same way).
hal::IidcConfig make_config(const Options& o) {
  std::string block;
  auto add = [&](const char* key, const std::optional<std::string>& v, bool quote) {
    if (!v) return;
    block += std::string(block.empty() ? "" : ", ") + key + ": " + (quote ? "\"" : "") + *v +
             (quote ? "\"" : "");
  };
  add("guid", o.guid, true);
  add("mode", o.mode, false);
  add("bayer", o.bayer, false);
  if (o.fps) add("fps", config::format_number(*o.fps), false);
  hal::IidcConfig flags = hal::parse_iidc_config(
      config::YamlNode::parse("iidc: {" + block + "}\n", "arguments").get("iidc"), 30.0);
  if (!o.config) return flags;
  const auto root = config::YamlNode::load_file(*o.config);
  hal::IidcConfig c = hal::parse_iidc_config(root.get("iidc"), 30.0);
  if (o.guid) c.guid = flags.guid, c.where_guid = flags.where_guid;
  if (o.mode) c.mode = flags.mode, c.where_mode = flags.where_mode;
  if (o.bayer) c.bayer = flags.bayer, c.where_bayer = flags.where_bayer;
  if (o.fps) c.fps = flags.fps, c.where_fps = flags.where_fps;
  return c;
}

bool save_pgm(const std::string& path, const hal::Frame& f) {
  std::ofstream out(path, std::ios::binary);
  out << "P5\n" << f.width << " " << f.height << "\n255\n";
  out.write(reinterpret_cast<const char*>(f.bayer.data()),
            static_cast<std::streamsize>(f.bayer.size()));
  return static_cast<bool>(out);
}

int run(const Options& o) {
  hal::IidcConfig cfg;
  try {
    cfg = make_config(o);
  } catch (const config::Error& e) {
    std::fprintf(stderr, "vigil-iidc-probe: %s\n", e.what());
    return kExitBadInput;
  }
  std::string error;
  auto device = hal::open_dc1394_device(error);
  if (!device) {
    std::fprintf(stderr, "vigil-iidc-probe: %s\n", error.c_str());
    return kExitRuntime;
  }
  if (o.list) {
    std::vector<hal::IidcCameraId> cameras;
    if (const dc1394error_t err = device->enumerate(cameras); err != DC1394_SUCCESS) {
      std::fprintf(stderr, "vigil-iidc-probe: dc1394_camera_enumerate: %s\n",
                   dc1394_error_get_string(err));
      return kExitRuntime;
    }
    std::printf("%zu IIDC camera(s)\n", cameras.size());
    for (const auto& c : cameras)
      std::printf("  %s\n", hal::describe(c).c_str());
    return kExitOk;
  }
  MonotonicClock clock;
  hal::IidcOptions opts;
  opts.width = o.width;
  opts.height = o.height;
  opts.ring_size = o.ring;
  auto source = hal::IidcFrameSource::open(std::move(device), cfg, opts, clock, error);
  if (!source) {
    std::fprintf(stderr, "vigil-iidc-probe: %s\n", error.c_str());
    return kExitRuntime;
  }
  std::printf("camera %s mode %s pattern %s fps %s ring %d\n",
              hal::describe(source->camera()).c_str(), source->mode().name.c_str(),
              std::string(hal::bayer_name(source->mode().pattern)).c_str(),
              config::format_number(source->info().fps).c_str(), source->info().ring_size);
  int status = kExitOk;
  for (std::uint64_t k = 0; k < o.frames; ++k) {
    const hal::CaptureResult r = source->dequeue(o.timeout_ms * 1'000'000u);
    if (r.status != hal::CaptureStatus::kOk) {
      std::fprintf(stderr, "vigil-iidc-probe: frame %llu: %s: %.*s\n",
                   static_cast<unsigned long long>(k),
                   r.status == hal::CaptureStatus::kTimeout ? "timeout" : "error",
                   static_cast<int>(source->last_error().size()), source->last_error().data());
      status = kExitRuntime;
      break;
    }
    const hal::Frame& f = *r.frame;
    const std::uint64_t now = clock.now_ns();
    std::printf("frame seq=%llu age_ms=%.2f%s%s\n", static_cast<unsigned long long>(f.sequence),
                static_cast<double>(now - f.capture_ns) * 1e-6,
                (f.flags & hal::frame_flag::kAfterDrop) ? " after-drop" : "",
                (f.flags & hal::frame_flag::kCorrupt) ? " corrupt" : "");
    if (o.save && k + 1 == o.frames && !save_pgm(*o.save, f)) {
      std::fprintf(stderr, "vigil-iidc-probe: cannot write '%s'\n", o.save->c_str());
      status = kExitRuntime;
    }
    source->enqueue(*r.frame);
  }
  const hal::SourceStats st = source->stats();
  std::printf("captured=%llu dropped=%llu corrupt=%llu usage_errors=%llu\n",
              static_cast<unsigned long long>(st.captured),
              static_cast<unsigned long long>(st.dropped),
              static_cast<unsigned long long>(st.corrupt),
              static_cast<unsigned long long>(source->usage_errors()));
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vigil-iidc-probe: %s\n%s", e.message.c_str(), kUsage);
    return kExitBadInput;
  }
  if (o.help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  return run(o);
}
