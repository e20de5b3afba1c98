// Benchmark: hull3d against qhull on the same 2,000 points in the same run (a ball: many hull
// vertices; a depth camera's object cone: a coplanar far face on a pixel grid). Prints medians,
// the ratio (target: ours >= 1.5x faster) and heap allocations per call (target: ours 0).
// Allocations are counted at malloc, so qhull's C allocations count too (operator new of the
// allocation counter goes through malloc as well).
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definitions in this executable
#define VIGIL_DEFINE_MALLOC_COUNTER
#include "tests/support/alloc_counter.hpp"
#include "tests/support/malloc_counter.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <libqhull_r/qhull_ra.h>

#include "shared/geometry/hull3d.hpp"
#include "tests/support/bench_medians.hpp"

namespace vigil::geo {
namespace {

using Cloud = std::vector<Vec3>;
constexpr std::size_t kPoints = 2000;

Cloud ball_cloud() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Cloud c;
  while (c.size() < kPoints) {
    const Vec3 p(u(rng), u(rng), u(rng));
    if (p.norm() <= 1.0) c.push_back(0.5 * p + Vec3(1.0, 2.0, 1.5));
  }
  return c;
}

// A PMD-like camera (160x120, f = 200 px) sees a blob of 1,000 pixels on a wavy noisy surface
// about 2 m away; the object is the cone behind it to the 7.5 m far bound: per pixel the
// surface point and the far point (all far points lie in the plane z = 7.5).
Cloud cone_cloud() {
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::uniform_int_distribution<int> px(40, 120), py(30, 90);
  Cloud c;
  std::vector<bool> used(160 * 120, false);
  while (c.size() < kPoints) {
    const int u = px(rng), v = py(rng);
    const double du = (u - 80) / 40.0, dv = (v - 60) / 30.0;
    if (du * du + dv * dv > 1.0 || used[static_cast<std::size_t>(v * 160 + u)]) continue;
    used[static_cast<std::size_t>(v * 160 + u)] = true;
    const Vec3 ray((u - 80.0) / 200.0, (v - 60.0) / 200.0, 1.0);
    c.push_back(ray * (2.0 + 0.1 * std::sin(0.2 * u) + noise(rng)));
    c.push_back(ray * 7.5);
  }
  return c;
}

void bench_vigil(benchmark::State& state, const Cloud& pts) {
  Hull3dScratch scratch(pts.size());
  static FixedPolytope<kPoints, 2 * kPoints> out;
  long long allocs = 0, news = 0;
  for (auto _ : state) {
    const long long m0 = test::malloc_count().load(), n0 = test::allocation_count().load();
    const HullStatus s = hull3d(pts, scratch, out);
    benchmark::DoNotOptimize(s);
    allocs += test::malloc_count().load() - m0;
    news += test::allocation_count().load() - n0;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["allocs_per_call"] = static_cast<double>(allocs) / n;
  state.counters["new_per_call"] = static_cast<double>(news) / n;
  state.counters["vertices"] = static_cast<double>(out.vertices().size());
  state.counters["faces"] = static_cast<double>(out.planes().size());
}

// qhull as a caller would use it: default options (merged coplanar facets, as ours), then free.
void bench_qhull(benchmark::State& state, const Cloud& pts) {
  std::vector<coordT> coords;
  for (const Vec3& p : pts)
    coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  long long allocs = 0, news = 0;
  int vertices = 0, facets = 0;
  char flags[] = "qhull";
  for (auto _ : state) {
    const long long m0 = test::malloc_count().load(), n0 = test::allocation_count().load();
    qhT qh_qh;
    qhT* qh = &qh_qh;
    qh_zero(qh, stderr);
    const int rc = qh_new_qhull(qh, 3, static_cast<int>(pts.size()), coords.data(), False, flags,
                                nullptr, stderr);
    if (rc == 0) {
      vertices = qh->num_vertices;
      facets = qh->num_facets;
    }
    benchmark::DoNotOptimize(rc);
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    allocs += test::malloc_count().load() - m0;
    news += test::allocation_count().load() - n0;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["allocs_per_call"] = static_cast<double>(allocs) / n;
  state.counters["new_per_call"] = static_cast<double>(news) / n;
  state.counters["vertices"] = vertices;
  state.counters["faces"] = facets;
}

}  // namespace
}  // namespace vigil::geo

int main(int argc, char** argv) {
  using namespace vigil::geo;
  static const Cloud ball = ball_cloud();
  static const Cloud cone = cone_cloud();
  const std::pair<const char*, const Cloud*> clouds[] = {{"ball", &ball}, {"cone", &cone}};
  for (const auto& [name, cloud] : clouds) {
    const Cloud* c = cloud;
    benchmark::RegisterBenchmark((std::string("hull3d_") + name + "/vigil").c_str(),
                                 [c](benchmark::State& s) { bench_vigil(s, *c); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((std::string("hull3d_") + name + "/qhull").c_str(),
                                 [c](benchmark::State& s) { bench_qhull(s, *c); })
        ->Unit(benchmark::kMicrosecond);
  }
  vigil::test::MedianCollector collector;
  if (!vigil::test::run_benchmarks(
          argc, argv,
          {"--benchmark_repetitions=11", "--benchmark_report_aggregates_only=true",
           "--benchmark_min_time=0.1"},
          collector))
    return 1;

  int rc = 0;
  for (const auto& [name, cloud] : clouds) {
    const std::string base = std::string("hull3d_") + name;
    const auto* ours = collector.find(base + "/vigil");
    const auto* ref = collector.find(base + "/qhull");
    if (ours == nullptr || ref == nullptr) continue;
    const double ours_allocs = ours->counter("allocs_per_call");
    std::printf(
        "%s (%zu points): vigil %.1f us, qhull %.1f us, ratio %.2fx (target >= 1.5x); "
        "allocations per call: vigil %.0f, qhull %.0f\n",
        base.c_str(), cloud->size(), ours->real, ref->real, ref->real / ours->real, ours_allocs,
        ref->counter("allocs_per_call"));
    if (ours_allocs != 0.0) rc = 1;  // the hot path must not allocate
  }
  return rc;
}
