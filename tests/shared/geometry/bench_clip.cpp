// Benchmark of polytope intersection against qhull's half-space intersection ('H') on the same
// pairs in the same run: two 40-face polytopes (tangent planes of two overlapping spheres, randomly
// rotated). qhull gets the interior point for free; it then returns the intersection's vertices,
// ours returns vertices and planes. Prints medians, the ratio and heap allocations per call
// (operator new, and malloc, which is what qhull uses).
#define VIGIL_DEFINE_ALLOC_COUNTER  // own executable: the only definitions
#define VIGIL_DEFINE_MALLOC_COUNTER
#include "tests/support/alloc_counter.hpp"
#include "tests/support/malloc_counter.hpp"

#include <benchmark/benchmark.h>
#include <libqhull_r/qhull_ra.h>  // C API: libqhullcpp's headers do not compile as C++20

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "shared/geometry/clip.hpp"
#include "tests/support/bench_medians.hpp"

namespace {

using namespace vigil::geo;

constexpr int kPairs = 16;
constexpr int kFaces = 40;
using Poly = FixedPolytope<256, 128>;

struct Pair {
  Poly a;
  Poly b;
  std::vector<coordT> halfspaces;  // qhull's input: a's and b's planes as (n, -offset)
  std::string feasible;            // qhull's option string with the interior point
};

// kFaces tangent planes of the sphere (centre, radius) at Fibonacci points, randomly rotated.
Poly tangent_polytope(const Vec3& centre, double radius, const Mat3& rotation) {
  std::vector<Plane> planes;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kFaces; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / kFaces;
    const double r = std::sqrt(1.0 - z * z);
    const Vec3 n = rotation * Vec3(r * std::cos(golden * i), r * std::sin(golden * i), z);
    planes.push_back({n, n.dot(centre) + radius});
  }
  Aabb bound;
  bound.min = centre - Vec3::Constant(3.0 * radius);
  bound.max = centre + Vec3::Constant(3.0 * radius);
  ClipScratch scratch(256, 128);
  Poly p;
  if (polytope_from_planes(planes, bound, scratch, p) != ClipStatus::kNonEmpty ||
      p.planes().size() != kFaces) {
    throw std::runtime_error("benchmark polytope is not a 40-face polytope");
  }
  return p;
}

const std::vector<Pair>& pairs() {
  static const std::vector<Pair> set = [] {
    std::mt19937 gen(42);
    std::normal_distribution<> g;
    const auto rotation = [&] {
      return Eigen::Quaterniond(g(gen), g(gen), g(gen), g(gen)).normalized().matrix();
    };
    std::vector<Pair> s(kPairs);
    for (Pair& p : s) {
      const Vec3 offset = Vec3(g(gen), g(gen), g(gen)).normalized() * 0.8;  // spheres overlap
      p.a = tangent_polytope(Vec3::Zero(), 1.0, rotation());
      p.b = tangent_polytope(offset, 0.9, rotation());
      for (const Poly* q : {&p.a, &p.b}) {
        for (const Plane& h : q->planes()) {
          p.halfspaces.insert(p.halfspaces.end(),
                              {h.normal.x(), h.normal.y(), h.normal.z(), -h.offset});
        }
      }
      const Vec3 inside = 0.5 * offset;  // 0.4 from both centres: inside both spheres
      char buf[128];
      std::snprintf(buf, sizeof buf, "qhull H%.17g,%.17g,%.17g", inside.x(), inside.y(),
                    inside.z());
      p.feasible = buf;
    }
    return s;
  }();
  return set;
}

// qhull 'H' as a caller would run it: the dual hull, the vertices read off its facets (as qhull's
// 'Fp' prints them), then qhull's memory released.
struct QhullCall {
  qhT qh;
  std::vector<char> options[kPairs];
  std::vector<coordT> coords[kPairs];
  std::vector<Vec3> vertices = std::vector<Vec3>(512);

  QhullCall() {
    for (int i = 0; i < kPairs; ++i) {
      const Pair& p = pairs()[static_cast<std::size_t>(i)];
      options[i].assign(p.feasible.begin(), p.feasible.end());
      options[i].push_back('\0');
      coords[i] = p.halfspaces;
    }
  }
  // Returns the number of intersection vertices (-1 on failure).
  int run(int i) {
    qh_zero(&qh, stderr);
    int n = -1;
    if (qh_new_qhull(&qh, 4, static_cast<int>(coords[i].size() / 4), coords[i].data(), False,
                     options[i].data(), nullptr, stderr) == 0) {
      n = 0;
      for (facetT* f = qh.facet_list; f != nullptr && f->next != nullptr; f = f->next) {
        Vec3& v = vertices[static_cast<std::size_t>(n++) % vertices.size()];
        for (int k = 0; k < 3; ++k)
          v[k] = f->normal[k] / -f->offset + qh.feasible_point[k];
      }
    }
    qh_freeqhull(&qh, !qh_ALL);
    int curlong = 0;
    int totlong = 0;
    qh_memfreeshort(&qh, &curlong, &totlong);
    return n;
  }
};

void count_allocations(benchmark::State& state, const vigil::test::AllocationScope& scope,
                       long long mallocs_before) {
  const auto calls = static_cast<double>(state.iterations());
  state.counters["allocs_per_call"] = static_cast<double>(scope.count()) / calls;
  state.counters["mallocs_per_call"] =
      vigil::test::kMallocCounted
          ? static_cast<double>(vigil::test::malloc_count().load() - mallocs_before) / calls
          : -1.0;
}

void BM_Ours_Intersect40(benchmark::State& state) {
  const std::vector<Pair>& set = pairs();
  ClipScratch scratch(256, 128);  // start-up, not per call
  Poly out;
  std::size_t i = 0;
  const long long mallocs = vigil::test::malloc_count().load();
  const vigil::test::AllocationScope scope;
  for (auto _ : state) {
    const ClipStatus s = intersect_polytopes(set[i].a, set[i].b, scratch, out);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(out.vertices().data());
    i = (i + 1) % kPairs;
  }
  count_allocations(state, scope, mallocs);
}

void BM_Qhull_Intersect40(benchmark::State& state) {
  static QhullCall call;  // qhT and inputs prepared once
  int i = 0;
  const long long mallocs = vigil::test::malloc_count().load();
  const vigil::test::AllocationScope scope;
  for (auto _ : state) {
    const int n = call.run(i);
    if (n <= 0) state.SkipWithError("qhull failed");
    benchmark::DoNotOptimize(n);
    i = (i + 1) % kPairs;
  }
  count_allocations(state, scope, mallocs);
}

constexpr int kRepetitions = 9;
#define VIGIL_BENCH(fn)               \
  BENCHMARK(fn)                       \
      ->Unit(benchmark::kMicrosecond) \
      ->MinTime(0.1)                  \
      ->Repetitions(kRepetitions)     \
      ->ReportAggregatesOnly(true)
VIGIL_BENCH(BM_Ours_Intersect40);
VIGIL_BENCH(BM_Qhull_Intersect40);

// Same answers before timing anything: vertex counts of ours and qhull's agree on every pair.
void check_agreement() {
  ClipScratch scratch(256, 128);
  Poly out;
  QhullCall call;
  for (int i = 0; i < kPairs; ++i) {
    const Pair& p = pairs()[static_cast<std::size_t>(i)];
    if (intersect_polytopes(p.a, p.b, scratch, out) != ClipStatus::kNonEmpty ||
        static_cast<int>(out.vertices().size()) != call.run(i)) {
      throw std::runtime_error("ours and qhull disagree on pair " + std::to_string(i));
    }
    if (i == 0) {
      std::printf("pair 0: a %zu vertices / %zu planes, b %zu / %zu, a ∩ b %zu / %zu\n",
                  p.a.vertices().size(), p.a.planes().size(), p.b.vertices().size(),
                  p.b.planes().size(), out.vertices().size(), out.planes().size());
    }
  }
  // Exact allocation count of ours outside the benchmark loop (whose own bookkeeping may
  // allocate now and then while the counters run).
  const long long mallocs = vigil::test::malloc_count().load();
  const vigil::test::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    const Pair& p = pairs()[static_cast<std::size_t>(k % kPairs)];
    benchmark::DoNotOptimize(intersect_polytopes(p.a, p.b, scratch, out));
  }
  std::printf("ours, 1000 calls: %lld operator new, %lld malloc%s\n", scope.count(),
              vigil::test::malloc_count().load() - mallocs,
              vigil::test::kMallocCounted ? "" : " (not counted here)");
}

}  // namespace

int main(int argc, char** argv) {
  check_agreement();
  vigil::test::MedianCollector reporter;
  if (!vigil::test::run_benchmarks(argc, argv, {}, reporter)) return 1;
  const auto* o = reporter.find("BM_Ours_Intersect40");
  const auto* q = reporter.find("BM_Qhull_Intersect40");
  if (o == nullptr || q == nullptr) return 0;
  // Both clocks: real time suffers most when other jobs share the cores.
  std::printf(
      "\nMedian per call over %d repetitions, same pairs, same run (real / CPU time):\n"
      "  40 x 40 faces  ours %.1f / %.1f us, %.3f allocs + %.3f mallocs/call | qhull 'H' %.1f / "
      "%.1f us, %.1f allocs + %.1f mallocs/call | ratio %.2fx / %.2fx (target >= 1.5x, 0 "
      "allocs)\n",
      kRepetitions, o->real, o->cpu, o->counter("allocs_per_call"), o->counter("mallocs_per_call"),
      q->real, q->cpu, q->counter("allocs_per_call"), q->counter("mallocs_per_call"),
      q->real / o->real, q->cpu / o->cpu);
  return 0;
}
