// vigil-sim: runs a simulated workcell scenario, renders every camera at its own frame rate,
// prints a ground-truth summary line per frame and optionally records the frames.
// Exit codes (scripts rely on them): 0 success, 2 bad input (arguments, scenario, URDF; nothing
// is started), 1 runtime failure (e.g. the recording cannot be written).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hal/sim/recorder.hpp"
#include "hal/sim/render_colour.hpp"
#include "hal/sim/render_depth.hpp"
#include "hal/sim/rng.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/sim_frame_source.hpp"
#include "hal/sim/world.hpp"
#include "shared/config/error.hpp"
#include "shared/pipeline/colour_background.hpp"
#include "shared/pipeline/depth_background.hpp"

namespace {

using namespace vigil;
using Clock = std::chrono::steady_clock;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitBadInput = 2;

constexpr const char* kUsage =
    "usage: vigil-sim --scenario FILE [--record DIR] [--frames N] [--record-truth]\n"
    "                 [--background-frames N]\n"
    "\n"
    "Runs a simulated workcell (schema: hal/sim/SCENARIO.md): renders each camera at its own\n"
    "frame rate (frame k at t = k / fps, t < duration_s) and prints one ground-truth line per\n"
    "frame, then a summary.\n"
    "\n"
    "  --scenario FILE  scenario YAML file (required)\n"
    "  --record DIR     write frames and per-camera sidecars to DIR (hal/sim/RECORDING.md)\n"
    "  --frames N       at most N frames per camera (N >= 1)\n"
    "  --record-truth   also record the per-pixel ground-truth id images\n"
    "  --background-frames N\n"
    "                   with --record: first record N frames of the empty cell per camera, for\n"
    "                   the background to be learned from (default: what the camera pipeline's\n"
    "                   learner takes, PMD 64, colour 16; 0: none)\n"
    "  --help           show this help\n"
    "\n"
    "Exit status: 0 success, 2 bad arguments or bad scenario/URDF, 1 runtime failure.\n";

struct Options {
  std::string scenario;
  std::optional<std::string> record;
  std::optional<std::uint64_t> frames;
  bool record_truth = false;
  std::optional<std::uint64_t> background_frames;  // default: the pipeline learner's
  bool help = false;
};

struct UsageError {
  std::string message;
};

// --opt VALUE or --opt=VALUE; every option at most once.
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
    auto once = [&](bool already) {
      if (already) throw UsageError{"option " + std::string(arg) + " given twice"};
    };
    if (arg == "--help" || arg == "-h") {
      o.help = true;
    } else if (arg == "--scenario") {
      once(seen_scenario);
      seen_scenario = true;
      o.scenario = value();
      if (o.scenario.empty()) throw UsageError{"--scenario needs a file name"};
    } else if (arg == "--record") {
      once(o.record.has_value());
      o.record = value();
      if (o.record->empty()) throw UsageError{"--record needs a directory"};
    } else if (arg == "--frames") {
      once(o.frames.has_value());
      const std::string v = value();
      std::uint64_t n = 0;
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
      if (ec != std::errc() || end != v.data() + v.size() || n == 0) {
        throw UsageError{"--frames needs a positive integer, got '" + v + "'"};
      }
      o.frames = n;
    } else if (arg == "--background-frames") {
      once(o.background_frames.has_value());
      const std::string v = value();
      std::uint64_t n = 0;
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
      if (ec != std::errc() || end != v.data() + v.size() || n > 100000) {
        throw UsageError{"--background-frames needs an integer 0..100000, got '" + v + "'"};
      }
      o.background_frames = n;
    } else if (arg == "--record-truth") {
      if (inline_value) throw UsageError{"--record-truth takes no value"};
      once(o.record_truth);
      o.record_truth = true;
    } else {
      throw UsageError{"unknown argument '" + std::string(argv[i]) + "'"};
    }
  }
  if (o.help) return o;
  if (!seen_scenario) throw UsageError{"--scenario FILE is required"};
  if (o.record_truth && !o.record) throw UsageError{"--record-truth needs --record DIR"};
  if (o.background_frames && !o.record) {
    throw UsageError{"--background-frames needs --record DIR"};
  }
  return o;
}

// Per-camera run state: renderer, frame buffers (allocated once), counters and timing.
struct CameraRun {
  const sim::CameraSpec* spec = nullptr;
  std::unique_ptr<sim::DepthRenderer> depth;
  std::unique_ptr<sim::ColourRenderer> colour;
  std::vector<float> range, amplitude;
  std::vector<std::uint8_t> valid, raw;
  std::vector<std::uint16_t> truth;
  std::uint64_t next = 0;        // next frame index
  std::uint64_t limit = 0;       // frames to render
  std::uint64_t background = 0;  // empty-cell frames recorded first (recording index offset)
  double time(std::uint64_t k) const { return static_cast<double>(k) / spec->fps; }
};

struct Timing {
  double seconds = 0.0;
  std::uint64_t count = 0;
  void add(Clock::time_point start) {
    seconds += std::chrono::duration<double>(Clock::now() - start).count();
    ++count;
  }
  double ms_per() const { return count > 0 ? 1e3 * seconds / static_cast<double>(count) : 0.0; }
};

std::uint64_t frames_within(double duration_s, double fps, std::optional<std::uint64_t> cap) {
  // Frame k exists when k / fps < duration_s: evaluated as the loop does, no rounding surprises.
  std::uint64_t n = static_cast<std::uint64_t>(duration_s * fps);
  while (n > 0 && !(static_cast<double>(n - 1) / fps < duration_s))
    --n;
  while (static_cast<double>(n) / fps < duration_s)
    ++n;
  return cap ? std::min(n, *cap) : n;
}

std::string truth_text(const sim::World& world) {
  const sim::Truth& t = world.truth();
  const auto& objects = world.scenario().objects;
  std::string s;
  char buf[160];
  for (std::size_t k = 0; k < objects.size(); ++k) {
    std::snprintf(buf, sizeof buf, " d_true(%s)%s%.3f m", objects[k].id.c_str(),
                  t.objects[k].converged ? "=" : ">=", t.objects[k].distance_m);
    s += buf;
  }
  if (t.closest_object >= 0) {
    std::snprintf(buf, sizeof buf, " d_min=%.3f m (%s)", t.min_distance_m,
                  objects[static_cast<std::size_t>(t.closest_object)].id.c_str());
    s += buf;
  } else {
    s += " d_min=none (no objects)";
  }
  return s;
}

// The empty cell (the renderers' static background, as the sim frame source renders it for
// background learning: same noise seeds and colour illumination times) as each camera's first
// recorded frames 0..background-1; the scenario's frame k follows as frame background + k.
void record_empty_cell(const sim::Scenario& sc, std::span<const cam::CameraModel> models,
                       std::vector<CameraRun>& cams, sim::Recorder& recorder) {
  const sim::Scene empty;
  for (std::size_t ci = 0; ci < cams.size(); ++ci) {
    CameraRun& c = cams[ci];
    const int w = models[ci].intrinsics.width;
    const int h = models[ci].intrinsics.height;
    for (std::uint64_t k = 0; k < c.background; ++k) {
      const std::uint64_t seed =
          sim::frame_seed(sc.seed, static_cast<std::uint32_t>(ci), sim::kBackgroundSeedBase + k);
      if (c.depth) {
        const sim::DepthFrameView view{w, h, c.range, c.amplitude, c.valid, c.truth};
        c.depth->render(empty, seed, view);
        recorder.write_depth(ci, k, c.time(k), view);
      } else {
        const sim::BayerFrameView view{w, h, c.raw, c.truth};
        c.colour->render(empty, seed, c.time(k), view);
        recorder.write_colour(ci, k, c.time(k), view);
      }
    }
  }
}

int run(const Options& opt, sim::Scenario scenario) {
  sim::World world(std::move(scenario));
  const sim::Scenario& sc = world.scenario();
  const auto models = world.cameras();

  std::vector<CameraRun> cams(sc.cameras.size());
  for (std::size_t i = 0; i < cams.size(); ++i) {
    CameraRun& c = cams[i];
    c.spec = &sc.cameras[i];
    const cam::CameraModel& m = models[i];
    const std::size_t n = static_cast<std::size_t>(m.intrinsics.width) *
                          static_cast<std::size_t>(m.intrinsics.height);
    c.truth.resize(n);
    if (m.type == cam::SensorType::kPmd) {
      c.depth = std::make_unique<sim::DepthRenderer>(m, world.scene(), sim::PmdNoise{});
      c.range.resize(n);
      c.amplitude.resize(n);
      c.valid.resize(n);
    } else {
      c.colour = std::make_unique<sim::ColourRenderer>(m, world.scene(), sim::ColourNoise{});
      c.raw.resize(n);
    }
    c.limit = frames_within(sc.duration_s, c.spec->fps, opt.frames);
  }

  std::unique_ptr<sim::Recorder> recorder;
  if (opt.record) {
    std::vector<sim::RecordedCamera> rc;
    for (std::size_t i = 0; i < cams.size(); ++i) {
      // As many empty-cell frames as the camera's pipeline learns its background from.
      const bool pmd = models[i].type == cam::SensorType::kPmd;
      cams[i].background = opt.background_frames.value_or(static_cast<std::uint64_t>(
          pmd ? pipeline::DepthLearnParams{}.frames : pipeline::ColourLearnParams{}.frames));
      rc.push_back({sc.cameras[i].id, models[i], sc.cameras[i].level,
                    static_cast<std::uint16_t>(i + 1), cams[i].background});
    }
    sim::RecorderOptions ro;
    ro.truth = opt.record_truth;
    ro.scenario = opt.scenario;
    ro.seed = sc.seed;
    for (const auto& o : sc.objects)
      ro.object_ids.push_back(o.id);
    ro.workcell = sim::RecordedWorkcell{sc.monitored_volume, sc.robot.urdf, sc.robot.base_to_world,
                                        sc.guarded_volumes};
    recorder = std::make_unique<sim::Recorder>(*opt.record, std::move(rc), std::move(ro));
  }

  if (recorder) record_empty_cell(sc, models, cams, *recorder);

  Timing t_world, t_pmd, t_colour, t_record;
  double world_t = std::numeric_limits<double>::quiet_NaN();
  std::string truth_line;
  double min_d = std::numeric_limits<double>::infinity();
  double min_t = 0.0;
  int min_object = -1;

  for (;;) {
    // Next frame over all cameras: earliest time, ties in camera order.
    std::size_t ci = cams.size();
    for (std::size_t i = 0; i < cams.size(); ++i) {
      if (cams[i].next >= cams[i].limit) continue;
      if (ci == cams.size() || cams[i].time(cams[i].next) < cams[ci].time(cams[ci].next)) ci = i;
    }
    if (ci == cams.size()) break;
    CameraRun& c = cams[ci];
    const std::uint64_t k = c.next++;
    const double t = c.time(k);

    if (!(t == world_t)) {  // cameras sharing an instant share one world update
      const auto start = Clock::now();
      world.set_time(t);
      t_world.add(start);
      world_t = t;
      truth_line = truth_text(world);
      const sim::Truth& truth = world.truth();
      if (truth.min_distance_m < min_d) {
        min_d = truth.min_distance_m;
        min_t = t;
        min_object = truth.closest_object;
      }
    }

    const std::uint64_t seed = sim::frame_seed(sc.seed, static_cast<std::uint32_t>(ci), k);
    const int w = models[ci].intrinsics.width;
    const int h = models[ci].intrinsics.height;
    long invalid = -1;
    if (c.depth) {
      const sim::DepthFrameView view{w, h, c.range, c.amplitude, c.valid, c.truth};
      const auto start = Clock::now();
      c.depth->render(world.scene(), seed, view);
      t_pmd.add(start);
      invalid = static_cast<long>(std::count(c.valid.begin(), c.valid.end(), std::uint8_t{0}));
      if (recorder) {
        const auto rs = Clock::now();
        recorder->write_depth(ci, c.background + k, c.time(c.background + k), view);
        t_record.add(rs);
      }
    } else {
      const sim::BayerFrameView view{w, h, c.raw, c.truth};
      const auto start = Clock::now();
      c.colour->render(world.scene(), seed, t, view);
      t_colour.add(start);
      if (recorder) {
        const auto rs = Clock::now();
        recorder->write_colour(ci, c.background + k, c.time(c.background + k), view);
        t_record.add(rs);
      }
    }
    long px_object = 0;
    long px_robot = 0;
    for (const std::uint16_t id : c.truth) {
      px_object += id >= sim::kTruthFirstObject ? 1 : 0;
      px_robot += id == sim::kTruthRobot ? 1 : 0;
    }
    std::printf("t=%.3f cam=%s frame=%llu px_object=%ld px_robot=%ld", t, c.spec->id.c_str(),
                static_cast<unsigned long long>(k), px_object, px_robot);
    if (invalid >= 0) std::printf(" invalid=%ld", invalid);
    std::printf(" |%s\n", truth_line.c_str());
  }
  if (recorder) recorder->finish();

  std::printf("summary: frames");
  for (const CameraRun& c : cams) {
    std::printf(" %s=%llu", c.spec->id.c_str(), static_cast<unsigned long long>(c.next));
  }
  std::printf("\n");
  if (min_object >= 0) {
    std::printf("summary: minimum true distance %.3f m (%s) at t=%.3f s\n", min_d,
                sc.objects[static_cast<std::size_t>(min_object)].id.c_str(), min_t);
  } else {
    std::printf("summary: no objects, no distance\n");
  }
  std::printf(
      "summary: wall time per frame: pmd %.3f ms (%llu), colour %.3f ms (%llu), world update "
      "%.3f ms (%llu)",
      t_pmd.ms_per(), static_cast<unsigned long long>(t_pmd.count), t_colour.ms_per(),
      static_cast<unsigned long long>(t_colour.count), t_world.ms_per(),
      static_cast<unsigned long long>(t_world.count));
  if (recorder) {
    std::printf(", recording %.3f ms (%llu)", t_record.ms_per(),
                static_cast<unsigned long long>(t_record.count));
  }
  std::printf("\n");
  if (recorder) {
    std::printf("summary: empty-cell frames recorded first");
    for (const CameraRun& c : cams) {
      std::printf(" %s=%llu", c.spec->id.c_str(), static_cast<unsigned long long>(c.background));
    }
    std::printf("\nsummary: recorded to %s\n", recorder->dir().c_str());
  }
  if (std::fflush(stdout) != 0) {
    std::fprintf(stderr, "vigil-sim: cannot write to standard output\n");
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  try {
    opt = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vigil-sim: %s\n%s", e.message.c_str(), kUsage);
    return kExitBadInput;
  }
  if (opt.help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }

  sim::Scenario scenario;
  try {
    scenario = sim::load_scenario(opt.scenario);
  } catch (const config::Error& e) {
    std::fprintf(stderr, "vigil-sim: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vigil-sim: cannot load scenario '%s': %s\n", opt.scenario.c_str(),
                 e.what());
    return kExitRuntime;
  }

  try {
    return run(opt, std::move(scenario));
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "vigil-sim: error: %s\n", e.what());
    return kExitRuntime;
  }
}
