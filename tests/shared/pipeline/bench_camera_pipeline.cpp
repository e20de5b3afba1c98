// Issue 3's speed proof for the whole per-camera pipeline: CameraPipeline at level 5 (A.a
// segment, B.a robot, A.b label, A.d cone hulls, C.a/C.b distance; FrameResult::stage_ns) against
// the reference built from OpenCV, qhull and FCL (reference_pipeline.hpp) on the same frames in
// the same run, one thread pinned to one core (sched_setaffinity to the core main() starts on;
// cv::setNumThreads(1)).
//
// Frame sets, rendered and stored before any timing (the simulator is not measured), 40 frames
// spread over each scenario's 20 s, both pipelines fed the true robot state:
//   pmd2 / col2 of the demo (hal/sim/scenarios/demo.yaml): the demo's level-5 cameras;
//   pmd2 / col2 of scenarios/bench_six_objects.yaml: robot + 6 unknown objects in view, the
//   case issue 3 states its targets for; only frames that show all six (>= 20 pixels each).
// Both pipelines learn their background from the same frames of the empty cell.
//
// One benchmark iteration is one pass over a set; figures are medians over every frame of every
// pass: per stage (wall), per frame (wall, and this thread's CPU time), heap allocations per frame
// (every malloc-level allocation: operator new, malloc/calloc/realloc as qhull uses them,
// posix_memalign as OpenCV uses it; and of those, operator new alone), and what each found. The
// table at the end holds the ratios reference / ours and issue 3's targets (PMD <= 0.3 ms, colour
// <= 3 ms median per frame, >= 2x faster than the reference). Exit status 1 when our pipeline
// allocates per frame; timings are informational (the machine is shared).
#define VIGIL_DEFINE_ALLOC_COUNTER  // own executable: the only definition
// GCC 12 cannot see that the counter's operator new/delete pair malloc with free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop
#define VIGIL_DEFINE_MALLOC_COUNTER  // malloc level too: qhull calls malloc, OpenCV posix_memalign
#include "tests/support/malloc_counter.hpp"

#include <benchmark/benchmark.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/robot_render.hpp"
#include "tests/shared/pipeline/reference_pipeline.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace {

namespace pl = vigil::pipeline;
namespace sim = vigil::sim;
using Clock = std::chrono::steady_clock;

constexpr int kFramesPerSet = 40;
constexpr int kMinObjectPixels = 20;  // an object "in view" of the six-object frames
constexpr std::size_t kStages = static_cast<std::size_t>(pl::Stage::kCount);

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// One camera's frames of one scenario, rendered once.
struct FrameSet {
  std::string name;
  std::unique_ptr<sim::World> world;
  std::size_t camera = 0;
  bool depth = false;
  int width = 0, height = 0;
  int rendered = 0;  // frames rendered before the all-objects filter
  int objects = 0;   // unknown objects of the scenario
  // The empty cell, for both pipelines' background learning.
  std::vector<std::vector<float>> train_range, train_amplitude;
  std::vector<std::vector<std::uint8_t>> train_valid, train_raw;
  // The measured frames with the true robot state.
  std::vector<std::vector<float>> range, amplitude;
  std::vector<std::vector<std::uint8_t>> valid, raw;
  std::vector<pl::RobotJoints> joints;
  std::vector<pl::FrameMeta> meta;
  std::vector<double> truth_m;  // true minimum distance robot <-> objects

  std::size_t size() const { return joints.size(); }
  pl::DepthFrame depth_frame(std::size_t k) const {
    return {width, height, range[k], valid[k], amplitude[k]};
  }
  pl::BayerFrame bayer_frame(std::size_t k) const { return {width, height, raw[k]}; }
  pl::DepthFrame train_depth(std::size_t k) const {
    return {width, height, train_range[k], train_valid[k], train_amplitude[k]};
  }
  pl::BayerFrame train_bayer(std::size_t k) const { return {width, height, train_raw[k]}; }
  std::size_t training_frames() const { return depth ? train_range.size() : train_raw.size(); }
};

// Renders the training frames (as test_camera_pipeline.cpp's Rig does) and kFramesPerSet frames
// over the run; with all_objects, keeps only frames in which every object shows >= 20 pixels.
std::unique_ptr<FrameSet> make_set(const std::string& name, const std::filesystem::path& scenario,
                                   std::size_t camera, bool all_objects) {
  auto s = std::make_unique<FrameSet>();
  s->name = name;
  s->world = std::make_unique<sim::World>(sim::load_scenario(scenario));
  sim::World& w = *s->world;
  const std::uint64_t seed = w.scenario().seed;
  pl::test::SimCamera cam(w, camera);
  s->camera = camera;
  s->depth = cam.depth();
  s->width = cam.width();
  s->height = cam.height();
  s->objects = static_cast<int>(w.scenario().objects.size());
  const sim::Scene empty;
  const int training = s->depth ? pl::DepthLearnParams{}.frames : pl::ColourLearnParams{}.frames;
  for (int k = 0; k < training; ++k) {
    cam.render(empty, seed, pl::test::kTrainingFrameBase + static_cast<std::uint64_t>(k),
               k / cam.fps());
    if (s->depth) {
      s->train_range.emplace_back(cam.range().begin(), cam.range().end());
      s->train_amplitude.emplace_back(cam.amplitude().begin(), cam.amplitude().end());
      s->train_valid.emplace_back(cam.valid().begin(), cam.valid().end());
    } else {
      s->train_raw.emplace_back(cam.raw().begin(), cam.raw().end());
    }
  }
  for (int j = 0; j < kFramesPerSet; ++j) {
    const auto k =
        static_cast<std::uint64_t>(w.scenario().duration_s * j / kFramesPerSet * cam.fps());
    const double t = static_cast<double>(k) / cam.fps();
    w.set_time(t);
    cam.render(w.scene(), seed, k, t);
    ++s->rendered;
    if (all_objects) {
      std::vector<int> pixels(static_cast<std::size_t>(s->objects), 0);
      for (const std::uint16_t id : cam.truth())
        if (id >= sim::kTruthFirstObject) ++pixels[id - sim::kTruthFirstObject];
      if (std::any_of(pixels.begin(), pixels.end(), [](int p) { return p < kMinObjectPixels; }))
        continue;
    }
    if (s->depth) {
      s->range.emplace_back(cam.range().begin(), cam.range().end());
      s->amplitude.emplace_back(cam.amplitude().begin(), cam.amplitude().end());
      s->valid.emplace_back(cam.valid().begin(), cam.valid().end());
    } else {
      s->raw.emplace_back(cam.raw().begin(), cam.raw().end());
    }
    pl::RobotJoints q;
    q.sequence = static_cast<std::uint32_t>(k);
    q.measured_ns = static_cast<std::uint64_t>(t * 1e9);
    q.dof = w.robot_model().dof;
    std::copy(w.joint_state().begin(), w.joint_state().end(), q.q.begin());
    s->joints.push_back(q);
    pl::FrameMeta m;
    m.frame_number = static_cast<std::uint32_t>(k);
    m.capture_ns = q.measured_ns;
    s->meta.push_back(m);
    s->truth_m.push_back(w.truth().min_distance_m);
  }
  return s;
}

const std::filesystem::path six_objects() {
  return std::filesystem::path(VIGIL_SOURCE_DIR) /
         "tests/shared/pipeline/scenarios/bench_six_objects.yaml";
}

// The sets by name, made on first use (before the timed loop).
const FrameSet& frame_set(const std::string& name) {
  static std::map<std::string, std::unique_ptr<FrameSet>> sets;
  auto& s = sets[name];
  if (!s) {
    if (name == "pmd2_demo") s = make_set(name, pl::test::demo_scenario(), 1, false);
    if (name == "pmd2_six_objects") s = make_set(name, six_objects(), 1, true);
    if (name == "col2_demo") s = make_set(name, pl::test::demo_scenario(), 3, false);
    if (name == "col2_six_objects") s = make_set(name, six_objects(), 3, true);
    if (!s || s->size() == 0) throw std::runtime_error("no frames for set " + name);
  }
  return *s;
}

// Per frame of the timed passes.
struct Sample {
  std::array<double, kStages> stage_ms{};
  double wall_ms = 0.0, cpu_ms = 0.0;
  // Reference sub-stages: CCL default, CCL BBDT (outside the frame), qhull, fcl::Convex.
  std::array<double, 4> extra_ms{};
};

// Medians of one pipeline on one set, and what it found (means per frame unless named).
struct Figures {
  std::size_t frames = 0;
  std::array<double, kStages> stage_ms{};
  double wall_ms = 0.0, cpu_ms = 0.0;
  std::array<double, 4> extra_ms{};
  double heap_per_frame = 0.0, new_per_frame = 0.0;
  std::map<std::string, double> found;
};
std::map<std::string, Figures>& figures() {
  static std::map<std::string, Figures> f;
  return f;
}

// What a pipeline found in one frame (read after the frame's timing).
struct Found {
  std::vector<std::pair<std::string, std::vector<double>>> series;
  void add(const char* name, double v) {
    for (auto& [n, s] : series)
      if (n == name) {
        s.push_back(v);
        return;
      }
    series.emplace_back(name, std::vector<double>{v});
  }
  void reserve(std::size_t n) {
    for (auto& [name, s] : series)
      s.reserve(n);
  }
};

// One warm-up pass, then passes while the benchmark runs. frame(k, sample) is the timed work,
// observe(k, sample, found) reads the results afterwards (not timed, allocations not counted).
template <class FrameFn, class ObserveFn>
void run_passes(benchmark::State& state, const FrameSet& set, const std::string& key,
                FrameFn&& frame, ObserveFn&& observe) {
  const std::size_t n = set.size();
  const std::size_t capacity = n * (static_cast<std::size_t>(state.max_iterations) + 1);
  std::vector<Sample> samples;
  samples.reserve(capacity);
  Found found;
  for (std::size_t k = 0; k < n; ++k) {
    Sample s;
    frame(k, s);
    observe(k, s, found);  // names every series
  }
  for (auto& [name, series] : found.series)
    series.clear();
  found.reserve(capacity);
  long long heap = 0, news = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) {
      Sample s;
      const long long h0 = vigil::test::malloc_count().load(),
                      n0 = vigil::test::allocation_count().load();
      const double c0 = thread_cpu_ms();
      const auto w0 = Clock::now();
      frame(k, s);
      s.wall_ms = ms(w0, Clock::now());
      s.cpu_ms = thread_cpu_ms() - c0;
      heap += vigil::test::malloc_count().load() - h0;
      news += vigil::test::allocation_count().load() - n0;
      observe(k, s, found);
      samples.push_back(s);
    }
  }
  Figures f;
  f.frames = samples.size();
  const auto med = [&](auto get) {
    std::vector<double> v;
    v.reserve(samples.size());
    for (const Sample& s : samples)
      v.push_back(get(s));
    return median(std::move(v));
  };
  for (std::size_t i = 0; i < kStages; ++i)
    f.stage_ms[i] = med([i](const Sample& s) { return s.stage_ms[i]; });
  for (std::size_t i = 0; i < f.extra_ms.size(); ++i)
    f.extra_ms[i] = med([i](const Sample& s) { return s.extra_ms[i]; });
  f.wall_ms = med([](const Sample& s) { return s.wall_ms; });
  f.cpu_ms = med([](const Sample& s) { return s.cpu_ms; });
  const double frames = static_cast<double>(std::max<std::size_t>(f.frames, 1));
  f.heap_per_frame = static_cast<double>(heap) / frames;
  f.new_per_frame = static_cast<double>(news) / frames;
  for (const auto& [name, series] : found.series) {
    double sum = 0.0;
    for (const double v : series)
      sum += v;
    f.found[name] = series.empty() ? 0.0 : sum / static_cast<double>(series.size());
    f.found[name + "_median"] = median(series);
  }
  state.counters["frame_ms"] = f.wall_ms;
  state.counters["frame_cpu_ms"] = f.cpu_ms;
  state.counters["heap_per_frame"] = f.heap_per_frame;
  state.counters["frames"] = static_cast<double>(n);
  state.SetItemsProcessed(static_cast<std::int64_t>(samples.size()));
  figures()[key] = f;
}

pl::PipelineCapacity capacity_for(const FrameSet& s) {  // as test_camera_pipeline.cpp
  pl::PipelineCapacity c;
  c.max_objects = 32;
  c.max_unseen_objects = 32;
  c.max_pixels_per_object = s.depth ? 19200 : 65536;
  c.max_hull_vertices = 64;
  return c;
}

// A guarded pedestal round the demo robot's base (gateway/fusion/FUSION.md): what level 5
// costs when the guard must be clipped.
const vigil::geo::Aabb kPedestal{{-0.8, -0.8, 0.0}, {0.8, 0.8, 0.5}};

// Ours, learned once per set (and per guard use).
pl::CameraPipeline& our_pipeline(const FrameSet& s, bool guarded = false) {
  static std::map<std::string, std::unique_ptr<pl::CameraPipeline>> pipes;
  auto& p = pipes[s.name + (guarded ? "/guarded" : "")];
  if (!p) {
    const sim::World& w = *s.world;
    p = std::make_unique<pl::CameraPipeline>(
        w.cameras()[s.camera], w.robot_model(), w.scenario().monitored_volume, capacity_for(s),
        pl::PipelineSettings{},
        guarded ? std::span<const vigil::geo::Aabb>(&kPedestal, 1)
                : std::span<const vigil::geo::Aabb>());
    for (std::size_t k = 0; !p->learning_done() && k < s.training_frames(); ++k) {
      if (s.depth) {
        p->learn(s.train_depth(k));
      } else {
        p->learn(s.train_bayer(k));
      }
    }
    p->finish_learning();
  }
  return *p;
}

void bench_ours(benchmark::State& state, const std::string& set_name, bool guarded = false) {
  const FrameSet& s = frame_set(set_name);
  pl::CameraPipeline& pipe = our_pipeline(s, guarded);
  const pl::FrameResult* last = nullptr;
  run_passes(
      state, s, set_name + (guarded ? "/ours_guarded" : "/ours"),
      [&](std::size_t k, Sample& out) {
        last = s.depth ? &pipe.process(s.depth_frame(k), s.meta[k], &s.joints[k])
                       : &pipe.process(s.bayer_frame(k), s.meta[k], &s.joints[k]);
        for (std::size_t i = 0; i < kStages; ++i)
          out.stage_ms[i] = static_cast<double>(last->stage_ns[i]) * 1e-6;
      },
      [&](std::size_t k, const Sample&, Found& found) {
        long unknown = 0;
        for (const std::uint8_t c : last->classes.pixels)
          unknown += c == pl::kForeground;
        found.add("unknown_px", static_cast<double>(unknown));
        found.add("cones", static_cast<double>(last->hulls.size()));
        found.add("distance", static_cast<double>(last->distance.distance));
        found.add("truth", s.truth_m[k]);
        found.add("flagged", last->info.flags != 0 ? 1.0 : 0.0);
        found.add("zero", last->distance.distance == 0.0f ? 1.0 : 0.0);
        found.add("unseen_closest",
                  (last->distance.flags & vigil::wire::distance_flag::kUnseenSpaceClosest) != 0
                      ? 1.0
                      : 0.0);
      });
}

// The reference, set up once per set from the same training frames (same learners as ours).
pl::test::ReferencePipeline& reference_pipeline(const FrameSet& s) {
  static std::map<std::string, std::unique_ptr<pl::test::ReferencePipeline>> refs;
  auto& r = refs[s.name];
  if (!r) {
    const sim::World& w = *s.world;
    const auto& model = w.cameras()[s.camera];
    const auto& volume = w.scenario().monitored_volume;
    // The cover our pipeline grows the rendered robot by (camera_pipeline.cpp).
    const double cover_px = s.depth ? 1.5 : 2.5;
    if (s.depth) {
      pl::DepthBackgroundLearner learner(s.width, s.height);
      for (std::size_t k = 0; k < s.training_frames(); ++k)
        learner.add(s.train_depth(k));
      r = std::make_unique<pl::test::ReferencePipeline>(model, w.robot_model(), volume,
                                                        learner.finish(), cover_px);
    } else {
      pl::ColourBackgroundLearner learner(s.width, s.height);
      for (std::size_t k = 0; k < s.training_frames(); ++k)
        learner.add(s.train_bayer(k));
      r = std::make_unique<pl::test::ReferencePipeline>(model, w.robot_model(), volume,
                                                        learner.finish(), cover_px);
    }
  }
  return *r;
}

void bench_reference(benchmark::State& state, const std::string& set_name) {
  const FrameSet& s = frame_set(set_name);
  pl::test::ReferencePipeline& ref = reference_pipeline(s);
  pl::test::ReferenceResult last;
  cv::Mat labels, stats, centroids;
  run_passes(
      state, s, set_name + "/reference",
      [&](std::size_t k, Sample& out) {
        const std::span<const double> q(s.joints[k].q.data(),
                                        static_cast<std::size_t>(s.joints[k].dof));
        pl::test::ReferenceTimes t;
        const pl::DepthFrame df = s.depth ? s.depth_frame(k) : pl::DepthFrame{};
        const pl::BayerFrame bf = s.depth ? pl::BayerFrame{} : s.bayer_frame(k);
        last = ref.process(s.depth ? &df : nullptr, s.depth ? nullptr : &bf, q, t);
        out.stage_ms = t.stage_ms;
        out.extra_ms = {t.ccl_ms, 0.0, t.qhull_ms, t.convex_ms};
      },
      [&](std::size_t k, Sample& sample, Found& found) {
        // A.b's second figure: BBDT on the same mask, outside the frame's timing.
        const auto b0 = Clock::now();
        cv::connectedComponentsWithStats(ref.unknown_mask(), labels, stats, centroids, 8, CV_32S,
                                         cv::CCL_BBDT);
        sample.extra_ms[1] = ms(b0, Clock::now());
        found.add("unknown_px", static_cast<double>(last.foreground_pixels));
        found.add("components", last.components);
        found.add("lifted_points", static_cast<double>(last.lifted_points));
        found.add("hulls", last.hulls);
        found.add("qhull_failures", last.qhull_failures);
        found.add("fcl_pairs", last.fcl_pairs);
        found.add("distance", last.distance);
        found.add("truth", s.truth_m[k]);
      });
}

// Where ours' B.a goes: the renderer alone (as camera_pipeline.cpp builds it) on the set's robot
// states, 5 passes; the rest of the stage is the classification and the robot mask.
struct RenderLoad {
  double render_ms = 0.0;  // median per frame
  double rays = 0.0;       // ray tests per frame (the primitives' rectangles)
  double robot_px = 0.0;   // rendered robot pixels per frame
};
RenderLoad render_load(const FrameSet& s) {
  const sim::World& w = *s.world;
  const pl::RobotRenderer renderer(w.cameras()[s.camera], s.depth ? 1.5 : 2.5);
  std::vector<float> range(static_cast<std::size_t>(s.width) * s.height);
  std::vector<double> times;
  RenderLoad load;
  for (int pass = 0; pass < 5; ++pass) {
    for (std::size_t k = 0; k < s.size(); ++k) {
      const auto t0 = Clock::now();
      vigil::robot::LinkPoses poses;
      vigil::robot::RobotGeometry g;
      const std::span<const double> q(s.joints[k].q.data(),
                                      static_cast<std::size_t>(s.joints[k].dof));
      if (!vigil::robot::forward_kinematics(w.robot_model(), q, poses) ||
          !vigil::robot::world_geometry(w.robot_model(), poses, g))
        return load;
      const pl::RobotRenderStats st = renderer.render(g, 0.0f, {s.width, s.height, range});
      times.push_back(ms(t0, Clock::now()));
      if (pass == 0) {
        load.rays += static_cast<double>(st.pixels_tested);
        load.robot_px += st.robot_pixels;
      }
    }
  }
  load.render_ms = median(times);
  load.rays /= static_cast<double>(s.size());
  load.robot_px /= static_cast<double>(s.size());
  return load;
}

const char* verdict(bool ok) {
  return ok ? "met" : "MISSED";
}

void print_set(const std::string& name) {
  const auto o = figures().find(name + "/ours");
  const auto r = figures().find(name + "/reference");
  if (o == figures().end() || r == figures().end()) return;
  const Figures& a = o->second;
  const Figures& b = r->second;
  const FrameSet& s = frame_set(name);
  const double budget_ms = s.depth ? 0.3 : 3.0;  // issue 3
  std::printf(
      "\n%s: %s %dx%d, %zu frames (of %d rendered; %d unknown objects in the scenario), "
      "%zu / %zu frames timed (ours / reference)\n",
      name.c_str(), s.depth ? "PMD" : "colour", s.width, s.height, s.size(), s.rendered, s.objects,
      a.frames, b.frames);
  std::printf("  %-14s %10s %10s %7s\n", "median ms", "ours", "reference", "ratio");
  const pl::Stage order[] = {pl::Stage::kSegment, pl::Stage::kVirtualRobot, pl::Stage::kLabel,
                             pl::Stage::kLift,    pl::Stage::kHull,         pl::Stage::kDistance};
  for (const pl::Stage st : order) {
    const auto i = static_cast<std::size_t>(st);
    const double x = a.stage_ms[i], y = b.stage_ms[i];
    std::printf("  %-14s %10.4f %10.4f", pl::kStageNames[i], x, y);
    if (x > 0.0) {
      std::printf(" %6.1fx", y / x);
    } else {
      std::printf(" %7s", "-");
    }
    switch (st) {
      case pl::Stage::kVirtualRobot: {
        const RenderLoad load = render_load(s);
        std::printf(
            "   ours: render %.4f (%.0f ray tests for %.0f robot px), the rest classify + mask",
            load.render_ms, load.rays, load.robot_px);
        break;
      }
      case pl::Stage::kLabel:
        std::printf("   reference: CCL default %.4f (BBDT %.4f, not in the sum) + pixel lists",
                    b.extra_ms[0], b.extra_ms[1]);
        break;
      case pl::Stage::kLift:
        std::printf("   ours: not needed at level 5 (cones from silhouettes + min range)");
        break;
      case pl::Stage::kHull:
        std::printf("   reference: qhull %.4f + cv::convexHull", b.extra_ms[2]);
        break;
      case pl::Stage::kDistance:
        std::printf("   reference: fcl::Convex %.4f + fcl::distance", b.extra_ms[3]);
        break;
      default:
        break;
    }
    std::printf("\n");
  }
  std::printf("  %-14s %10.4f %10.4f %6.1fx   target <= %.1f ms: %s; >= 2x: %s\n", "frame (wall)",
              a.wall_ms, b.wall_ms, b.wall_ms / a.wall_ms, budget_ms,
              verdict(a.wall_ms <= budget_ms), verdict(b.wall_ms >= 2.0 * a.wall_ms));
  std::printf("  %-14s %10.4f %10.4f %6.1fx   target <= %.1f ms: %s; >= 2x: %s\n", "frame (CPU)",
              a.cpu_ms, b.cpu_ms, b.cpu_ms / a.cpu_ms, budget_ms, verdict(a.cpu_ms <= budget_ms),
              verdict(b.cpu_ms >= 2.0 * a.cpu_ms));
  std::printf("  %-14s %10.1f %10.1f          (of which operator new: %.1f | %.1f)\n",
              "heap / frame", a.heap_per_frame, b.heap_per_frame, a.new_per_frame, b.new_per_frame);
  auto fa = a.found;
  auto fb = b.found;
  std::printf(
      "  found per frame: unknown foreground px ours %.0f | reference %.0f; ours %.1f cones "
      "(object, unseen and robot shadow pieces), %.0f %% of frames flagged; reference %.1f "
      "components -> %.1f qhull hulls (%.1f rejected: flat), %.0f lifted points, %.0f fcl "
      "pairs\n",
      fa["unknown_px"], fb["unknown_px"], fa["cones"], 100.0 * fa["flagged"], fb["components"],
      fb["hulls"], fb["qhull_failures"], fb["lifted_points"], fb["fcl_pairs"]);
  std::printf(
      "  distance (median): ours %.3f m, reference %.3f m, true %.3f m; ours 0 in %.0f %% of "
      "frames, closest occupied point unseen space in %.0f %%\n",
      fa["distance_median"], fb["distance_median"], fa["truth_median"], 100.0 * fa["zero"],
      100.0 * fa["unseen_closest"]);
  const auto g = figures().find(name + "/ours_guarded");
  if (g != figures().end()) {
    const Figures& c = g->second;
    const auto d = static_cast<std::size_t>(pl::Stage::kDistance);
    auto fc = c.found;
    std::printf(
        "  with a guarded pedestal |x|,|y| <= 0.8 m, z <= 0.5 m: frame %.4f ms wall (%.2fx of "
        "unguarded), C.b distance %.4f ms (%.2fx), heap / frame %.1f; distance median %.3f m, "
        "mean %.3f m (unguarded mean %.3f m)\n",
        c.wall_ms, c.wall_ms / a.wall_ms, c.stage_ms[d],
        a.stage_ms[d] > 0 ? c.stage_ms[d] / a.stage_ms[d] : 0.0, c.heap_per_frame,
        fc["distance_median"], fc["distance"], fa["distance"]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  // One core: the one this process starts on.
  const int cpu = sched_getcpu();
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  CPU_SET(static_cast<std::size_t>(cpu), &cpus);
  const bool pinned = cpu >= 0 && sched_setaffinity(0, sizeof(cpus), &cpus) == 0;
  cv::setNumThreads(1);

  const char* sets[] = {"pmd2_six_objects", "pmd2_demo", "col2_six_objects", "col2_demo"};
  for (const char* set : sets) {
    const std::string name(set);
    benchmark::RegisterBenchmark(("camera_pipeline/" + name + "/ours").c_str(),
                                 [name](benchmark::State& st) { bench_ours(st, name); })
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("camera_pipeline/" + name + "/reference").c_str(),
                                 [name](benchmark::State& st) { bench_reference(st, name); })
        ->Unit(benchmark::kMillisecond);
    if (name.ends_with("_demo")) {
      benchmark::RegisterBenchmark(("camera_pipeline/" + name + "/ours_guarded").c_str(),
                                   [name](benchmark::State& st) { bench_ours(st, name, true); })
          ->Unit(benchmark::kMillisecond);
    }
  }
  // Defaults first: a --benchmark_min_time given on the command line comes later and wins.
  std::vector<char*> args = {argv[0]};
  static char min_time[] = "--benchmark_min_time=0.5";
  args.push_back(min_time);
  for (int i = 1; i < argc; ++i)
    args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  const std::string where = pinned ? "pinned to CPU " + std::to_string(cpu) : "NOT pinned";
  std::printf(
      "\nPer-camera pipeline at level 5 against the OpenCV + qhull + FCL reference, same frames, "
      "one thread %s (cv::setNumThreads(1)); ratio = reference / ours; stage rows are medians "
      "over frames of each stage (their sum is not the frame median)\n",
      where.c_str());
  for (const char* set : sets)
    print_set(set);
  int status = 0;
  for (const auto& [key, f] : figures()) {
    if ((key.ends_with("/ours") || key.ends_with("/ours_guarded")) && f.heap_per_frame != 0.0) {
      std::printf("FAIL: %s allocates %.2f times per frame\n", key.c_str(), f.heap_per_frame);
      status = 1;
    }
  }
  return status;
}
