// Renderer benchmarks: a 160x120 PMD depth frame and a 640x480 colour frame of a 4 m x 4 m cell
// with an RX160-like robot (12 capsules/spheres) and 6 objects (3 humans, 3 boxes), side by side
// with a naive renderer that tests every primitive at every pixel (ideal range/colour and truth
// only, no noise, no flying pixels: a lower bound on what brute force costs). Targets: depth
// <= 1 ms, colour <= 10 ms per frame on one core, 0 allocations per frame.
#define VIGIL_DEFINE_ALLOC_COUNTER  // own executable: the only definition
#include "tests/support/alloc_counter.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "hal/sim/raycast.hpp"
#include "hal/sim/render_colour.hpp"
#include "hal/sim/render_depth.hpp"
#include "hal/sim/rng.hpp"
#include "shared/camera/camera_model.hpp"

namespace {

using vigil::geo::Pose;
using vigil::geo::Vec3;
namespace sim = vigil::sim;
namespace cam = vigil::cam;

sim::ScenePrimitive box(const Vec3& c, const Vec3& half, std::uint16_t id, double yaw = 0) {
  sim::ScenePrimitive p;
  p.kind = sim::ShapeKind::kBox;
  p.box.pose = Pose::Identity();
  p.box.pose.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  p.box.pose.translation() = c;
  p.box.half_extents = half;
  p.truth_id = id;
  return p;
}

sim::ScenePrimitive capsule(const Vec3& a, const Vec3& b, double r) {
  sim::ScenePrimitive p;
  p.kind = sim::ShapeKind::kCapsule;
  p.capsule = {a, b, r};
  p.truth_id = sim::kTruthRobot;
  p.albedo = {230, 160, 40};
  return p;
}

sim::ScenePrimitive sphere(const Vec3& c, double r) {
  sim::ScenePrimitive p;
  p.kind = sim::ShapeKind::kSphere;
  p.sphere = {c, r};
  p.truth_id = sim::kTruthRobot;
  p.albedo = {230, 160, 40};
  return p;
}

sim::ScenePrimitive human(double x, double y, std::uint16_t id) {
  sim::ScenePrimitive p;
  p.kind = sim::ShapeKind::kCylinder;
  p.cylinder.pose = Pose::Identity();
  p.cylinder.pose.translation() = Vec3(x, y, 0.9);
  p.cylinder.radius = 0.25;
  p.cylinder.half_height = 0.9;
  p.truth_id = id;
  p.albedo = {60, 90, 160};
  return p;
}

// 4 m x 4 m cell, 3 m high walls; the RX160 at the centre with joint 2 at 30 degrees.
sim::Scene workcell() {
  sim::Scene s;
  auto textured = [](sim::ScenePrimitive p) {
    p.textured = true;
    p.albedo = {170, 170, 160};
    return p;
  };
  s.static_primitives.push_back(textured(box({0, 0, -0.05}, {2.1, 2.1, 0.05}, 1)));
  s.static_primitives.push_back(textured(box({2.05, 0, 1.5}, {0.05, 2.1, 1.5}, 1)));
  s.static_primitives.push_back(textured(box({-2.05, 0, 1.5}, {0.05, 2.1, 1.5}, 1)));
  s.static_primitives.push_back(textured(box({0, 2.05, 1.5}, {2.1, 0.05, 1.5}, 1)));
  s.static_primitives.push_back(textured(box({0, -2.05, 1.5}, {2.1, 0.05, 1.5}, 1)));
  s.static_primitives.push_back(box({-1.4, 1.5, 0.4}, {0.5, 0.35, 0.4}, 1));  // table

  const Vec3 shoulder(0.15, 0, 0.55);
  const Vec3 elbow = shoulder + 0.825 * Vec3(std::sin(0.5), 0, std::cos(0.5));
  const Vec3 wrist = elbow + Vec3(0.625, 0, -0.1);
  auto& d = s.dynamic_primitives;
  d.push_back(capsule({0, 0, 0.05}, {0, 0, 0.45}, 0.32));              // base
  d.push_back(sphere({0.05, 0, 0.55}, 0.3));                           // joint 1 housing
  d.push_back(capsule({0.15, -0.22, 0.55}, {0.15, 0.22, 0.55}, 0.2));  // joint 2 motors
  d.push_back(capsule(shoulder, elbow, 0.18));                         // upper arm
  d.push_back(capsule(shoulder + Vec3(0.1, 0.2, 0.05), elbow + Vec3(0, 0.2, -0.05), 0.08));
  d.push_back(sphere(elbow, 0.22));  // elbow
  d.push_back(capsule(elbow + Vec3(0, -0.15, 0), elbow + Vec3(0, 0.15, 0), 0.16));
  d.push_back(capsule(elbow, wrist, 0.13));                                         // forearm
  d.push_back(sphere(wrist, 0.12));                                                 // wrist
  d.push_back(capsule(wrist, wrist + Vec3(0, 0, -0.11), 0.09));                     // flange
  d.push_back(capsule(wrist + Vec3(0, 0, -0.11), wrist + Vec3(0, 0, -0.3), 0.06));  // tool
  d.push_back(sphere({-0.05, 0.25, 0.3}, 0.15));                                    // cable box
  d.push_back(human(-1.2, 0.6, sim::kTruthFirstObject));
  d.push_back(human(1.0, -1.3, sim::kTruthFirstObject + 1));
  d.push_back(human(0.9, 1.1, sim::kTruthFirstObject + 2));
  d.push_back(box({-0.8, -1.0, 0.25}, {0.25, 0.25, 0.25}, sim::kTruthFirstObject + 3, 0.3));
  d.push_back(box({1.5, 0.3, 0.3}, {0.3, 0.2, 0.3}, sim::kTruthFirstObject + 4, -0.5));
  d.push_back(box({-0.3, 1.4, 0.15}, {0.4, 0.3, 0.15}, sim::kTruthFirstObject + 5, 1.0));
  return s;
}

const Vec3 kTarget(0, 0, 0.8);
cam::CameraModel pmd(int i) {
  const Vec3 corner = i == 0 ? Vec3(1.9, 1.9, 2.8) : Vec3(-1.9, -1.9, 2.8);
  return cam::pmd_vision_19k(cam::look_at(corner, kTarget));
}
cam::CameraModel colour() {
  return cam::colour_firewire(cam::look_at(Vec3(1.9, -1.9, 2.8), kTarget));
}

double median(std::vector<double>& v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Results by name, for the summary lines printed after the run.
std::map<std::string, double>& medians_ms() {
  static std::map<std::string, double> m;
  return m;
}
std::map<std::string, double>& allocs_per_frame() {
  static std::map<std::string, double> m;
  return m;
}

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// Times each frame of the benchmark loop (wall and this thread's CPU time: the machine may be
// shared, the CPU time is what one core spends); reports medians and allocations per frame.
template <class Frame>
void run_frames(benchmark::State& state, const std::string& name, Frame&& frame) {
  std::vector<double> wall, cpu;
  wall.reserve(static_cast<std::size_t>(state.max_iterations));
  cpu.reserve(static_cast<std::size_t>(state.max_iterations));
  std::uint64_t index = 0;
  vigil::test::AllocationScope allocs;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_ms();
    frame(index++);
    const double c1 = thread_cpu_ms();
    const auto t1 = std::chrono::steady_clock::now();
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    cpu.push_back(c1 - c0);
  }
  const long long n = allocs.count();
  state.counters["allocs_per_frame"] =
      static_cast<double>(n) / static_cast<double>(std::max<std::uint64_t>(index, 1));
  const double med_cpu = median(cpu);
  state.counters["median_cpu_ms"] = med_cpu;
  state.counters["median_wall_ms"] = median(wall);
  medians_ms()[name] = med_cpu;
  allocs_per_frame()[name] = state.counters["allocs_per_frame"];
}

struct DepthBuffers {
  DepthBuffers() : range(160 * 120), amp(160 * 120), valid(160 * 120), truth(160 * 120) {}
  sim::DepthFrameView view() { return {160, 120, range, amp, valid, truth}; }
  std::vector<float> range, amp;
  std::vector<std::uint8_t> valid;
  std::vector<std::uint16_t> truth;
};

void BM_Depth(benchmark::State& state) {
  const int c = static_cast<int>(state.range(0));
  const sim::Scene scene = workcell();
  const sim::DepthRenderer r(pmd(c), scene, sim::PmdNoise{});
  DepthBuffers out;
  int valid = 0;
  run_frames(state, "depth" + std::to_string(c), [&](std::uint64_t f) {
    r.render(scene, sim::frame_seed(1, static_cast<std::uint32_t>(c), f), out.view());
    benchmark::DoNotOptimize(out.range.data());
  });
  for (auto v : out.valid)
    valid += v;
  state.counters["valid_pixels"] = valid;
}

// Naive reference: every primitive at every pixel, ideal range and truth only.
struct Naive {
  Naive(const cam::CameraModel& cm, const sim::Scene& scene) : origin(cm.focal_point()) {
    for (int y = 0; y < cm.intrinsics.height; ++y)
      for (int x = 0; x < cm.intrinsics.width; ++x)
        rays.push_back(cm.ray_world(vigil::geo::Vec2(x, y)).normalized());
    all = scene.static_primitives;
    all.insert(all.end(), scene.dynamic_primitives.begin(), scene.dynamic_primitives.end());
    prepared.resize(all.size());
  }
  // Closest hit per pixel; calls shade(i, prepared, dir, t) for the pixel's winner.
  template <class Shade>
  void render(Shade&& shade) {
    for (std::size_t k = 0; k < all.size(); ++k)
      prepared[k] = sim::prepare(all[k], origin);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      const sim::PreparedPrimitive* hit = nullptr;
      for (const auto& p : prepared) {
        const double t = sim::hit_distance(p, rays[i]);
        if (t < best) {
          best = t;
          hit = &p;
        }
      }
      shade(i, hit, rays[i], best);
    }
  }
  Vec3 origin;
  std::vector<Vec3> rays;
  std::vector<sim::ScenePrimitive> all;
  std::vector<sim::PreparedPrimitive> prepared;
};

void BM_DepthNaive(benchmark::State& state) {
  const int c = static_cast<int>(state.range(0));
  Naive naive(pmd(c), workcell());
  DepthBuffers out;
  run_frames(state, "depth_naive" + std::to_string(c), [&](std::uint64_t) {
    naive.render([&](std::size_t i, const sim::PreparedPrimitive* hit, const Vec3& d, double t) {
      if (hit == nullptr) {
        out.range[i] = 0;
        out.truth[i] = sim::kTruthNone;
        return;
      }
      const double cos_inc = -sim::surface_normal(*hit, d, t).dot(d);
      out.range[i] = static_cast<float>(t);
      out.amp[i] = static_cast<float>(hit->reflectivity * cos_inc * 4.0 / (t * t));
      out.truth[i] = hit->truth_id;
    });
    benchmark::DoNotOptimize(out.range.data());
  });
}

struct BayerBuffers {
  BayerBuffers() : raw(640 * 480), truth(640 * 480) {}
  sim::BayerFrameView view() { return {640, 480, raw, truth}; }
  std::vector<std::uint8_t> raw;
  std::vector<std::uint16_t> truth;
};

void BM_Colour(benchmark::State& state) {
  const sim::Scene scene = workcell();
  const sim::ColourRenderer r(colour(), scene, sim::ColourNoise{});
  BayerBuffers out;
  run_frames(state, "colour", [&](std::uint64_t f) {
    r.render(scene, sim::frame_seed(1, 2, f), static_cast<double>(f) / 30.0, out.view());
    benchmark::DoNotOptimize(out.raw.data());
  });
}

void BM_ColourNaive(benchmark::State& state) {
  Naive naive(colour(), workcell());
  BayerBuffers out;
  const Vec3 light = Vec3(0.3, 0.2, 1.0).normalized();
  run_frames(state, "colour_naive", [&](std::uint64_t) {
    naive.render([&](std::size_t i, const sim::PreparedPrimitive* hit, const Vec3& d, double t) {
      if (hit == nullptr) {
        out.raw[i] = 0;
        out.truth[i] = sim::kTruthNone;
        return;
      }
      const int x = static_cast<int>(i % 640), y = static_cast<int>(i / 640);
      const int ch = (y & 1) == 0 ? ((x & 1) == 0 ? 0 : 1) : ((x & 1) == 0 ? 1 : 2);
      const double lambert = std::max(0.0, sim::surface_normal(*hit, d, t).dot(light));
      out.raw[i] = static_cast<std::uint8_t>(0.85 * hit->albedo[ch] * (0.3 + 0.7 * lambert));
      out.truth[i] = hit->truth_id;
    });
    benchmark::DoNotOptimize(out.raw.data());
  });
}

BENCHMARK(BM_Depth)->Arg(0)->Arg(1)->Iterations(400)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthNaive)->Arg(0)->Arg(1)->Iterations(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Colour)->Iterations(60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ColourNaive)->Iterations(10)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  auto& m = medians_ms();
  auto& a = allocs_per_frame();
  auto line = [&m, &a](const char* what, const std::string& ours, const std::string& naive,
                       double target_ms) {
    if (!m.count(ours)) return;
    std::printf("%-26s median CPU %7.3f ms/frame (target <= %.0f ms), %.0f allocs/frame", what,
                m[ours], target_ms, a[ours]);
    if (m.count(naive))
      std::printf("; naive %8.3f ms, ratio naive/ours %.1fx", m[naive], m[naive] / m[ours]);
    std::printf("\n");
  };
  line("depth 160x120, camera 0:", "depth0", "depth_naive0", 1);
  line("depth 160x120, camera 1:", "depth1", "depth_naive1", 1);
  line("colour 640x480:", "colour", "colour_naive", 10);
  return 0;
}
