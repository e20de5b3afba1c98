// Benchmark of the GJK distance against fcl::distance on the same random pairs in the same run:
// capsule vs 40-vertex polytope (the pipeline's robot-link vs object-hull query), plus quick
// sphere-box and capsule-capsule cases. Prints medians, the ratio and heap allocations per call.
#define VIGIL_DEFINE_ALLOC_COUNTER  // own executable: the only definition
#include "tests/support/alloc_counter.hpp"

#include <benchmark/benchmark.h>

#include <fcl/fcl.h>
#include <array>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "shared/geometry/distance.hpp"
#include "tests/shared/geometry/geometry_test_util.hpp"
#include "tests/shared/geometry/qhull_test_util.hpp"
#include "tests/support/bench_medians.hpp"

namespace {

using namespace vigil::geo;

constexpr int kPairs = 256;
constexpr int kHullVertices = 40;
using Hull = FixedPolytope<kHullVertices, 2 * kHullVertices>;

// Our shape and FCL's copy of it.
template <typename Shape>
struct Twin {
  Shape ours;
  std::shared_ptr<fcl::CollisionGeometryd> fcl;
  fcl::Transform3d pose = fcl::Transform3d::Identity();
};

class Factory : public testutil::RandomGeometry {
 public:
  using RandomGeometry::RandomGeometry;

  void capsule(Twin<Capsule>& t, const Vec3& centre) {
    const Vec3 axis = rotation().col(0);
    const double length = uniform(0.2, 0.6);
    t.ours = {centre - 0.5 * length * axis, centre + 0.5 * length * axis, uniform(0.05, 0.15)};
    t.fcl = std::make_shared<fcl::Capsuled>(t.ours.radius, length);  // FCL: centred, along z
    t.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis).matrix();
    t.pose.translation() = centre;
  }
  void sphere(Twin<Sphere>& t, const Vec3& centre) {
    t.ours = {centre, uniform(0.05, 0.3)};
    t.fcl = std::make_shared<fcl::Sphered>(t.ours.radius);
    t.pose.translation() = centre;
  }
  void box(Twin<Box>& t) {
    t.ours.pose.linear() = rotation();
    t.ours.pose.translation() = point(0.2);
    t.ours.half_extents = {uniform(0.1, 0.4), uniform(0.1, 0.4), uniform(0.1, 0.4)};
    t.fcl = std::make_shared<fcl::Boxd>(2.0 * t.ours.half_extents);
    t.pose = t.ours.pose;
  }
  // 40 points on a random ellipsoid: all are hull vertices. Faces from qhull for FCL's Convex.
  void hull(Twin<Hull>& t) {
    const Mat3 frame = rotation();
    const Vec3 radii(uniform(0.15, 0.5), uniform(0.15, 0.5), uniform(0.15, 0.5));
    const Vec3 centre = point(0.2);
    std::normal_distribution<> g;
    std::mt19937& gen = engine();
    auto vertices = std::make_shared<std::vector<Vec3>>();
    for (int i = 0; i < kHullVertices; ++i)
      vertices->push_back(centre +
                          frame * Vec3(g(gen), g(gen), g(gen)).normalized().cwiseProduct(radii));
    const testutil::TriangulatedHull h = testutil::qhull_triangulated(*vertices);
    if (!h.ok || h.vertex_ids.size() != static_cast<std::size_t>(kHullVertices))
      throw std::runtime_error("qhull failed on the benchmark hull");
    auto faces = std::make_shared<std::vector<int>>();
    const int face_count = static_cast<int>(h.triangles.size());
    for (std::size_t f = 0; f < h.triangles.size(); ++f) {
      const std::array<int, 3>& tri = h.triangles[f];  // counter-clockwise from outside, for FCL
      faces->insert(faces->end(), {3, tri[0], tri[1], tri[2]});
      t.ours.push_plane(h.planes[f]);
    }
    for (const Vec3& p : *vertices)
      t.ours.push_vertex(p);
    t.fcl = std::make_shared<fcl::Convexd>(vertices, face_count, faces);
  }
  // A point 0.4 .. 1.5 m from the origin, so that most pairs are separated (the common case).
  Vec3 around() { return rotation().col(0) * uniform(0.4, 1.5); }
};

template <typename A, typename B>
struct PairSet {
  std::vector<Twin<A>> a{kPairs};
  std::vector<Twin<B>> b{kPairs};
};

const PairSet<Capsule, Hull>& capsule_hull_pairs() {
  static const PairSet<Capsule, Hull> set = [] {
    PairSet<Capsule, Hull> s;
    Factory f(1);
    for (int i = 0; i < kPairs; ++i) {
      f.capsule(s.a[i], f.around());
      f.hull(s.b[i]);
    }
    return s;
  }();
  return set;
}

const PairSet<Sphere, Box>& sphere_box_pairs() {
  static const PairSet<Sphere, Box> set = [] {
    PairSet<Sphere, Box> s;
    Factory f(2);
    for (int i = 0; i < kPairs; ++i) {
      f.sphere(s.a[i], f.around());
      f.box(s.b[i]);
    }
    return s;
  }();
  return set;
}

const PairSet<Capsule, Capsule>& capsule_capsule_pairs() {
  static const PairSet<Capsule, Capsule> set = [] {
    PairSet<Capsule, Capsule> s;
    Factory f(3);
    for (int i = 0; i < kPairs; ++i) {
      f.capsule(s.a[i], f.around());
      f.capsule(s.b[i], f.point(0.2));
    }
    return s;
  }();
  return set;
}

void count_allocations(benchmark::State& state, const vigil::test::AllocationScope& scope) {
  state.counters["allocs_per_call"] =
      static_cast<double>(scope.count()) / static_cast<double>(state.iterations());
}

template <typename A, typename B>
void run_ours(benchmark::State& state, const PairSet<A, B>& set) {
  std::size_t i = 0;
  const vigil::test::AllocationScope scope;
  for (auto _ : state) {
    const DistanceResult r = distance(&set.a[i].ours, &set.b[i].ours);
    benchmark::DoNotOptimize(r);
    i = (i + 1) % kPairs;
  }
  count_allocations(state, scope);
}

// FCL as the pipeline would call it: nearest points wanted, libccd solver, default tolerance.
template <typename A, typename B>
void run_fcl(benchmark::State& state, const PairSet<A, B>& set) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  std::size_t i = 0;
  const vigil::test::AllocationScope scope;
  for (auto _ : state) {
    fcl::DistanceResultd result;
    fcl::distance(set.a[i].fcl.get(), set.a[i].pose, set.b[i].fcl.get(), set.b[i].pose, request,
                  result);
    benchmark::DoNotOptimize(result);
    i = (i + 1) % kPairs;
  }
  count_allocations(state, scope);
}

void BM_Ours_CapsuleHull40(benchmark::State& s) {
  run_ours(s, capsule_hull_pairs());
}
void BM_Fcl_CapsuleHull40(benchmark::State& s) {
  run_fcl(s, capsule_hull_pairs());
}
void BM_Ours_SphereBox(benchmark::State& s) {
  run_ours(s, sphere_box_pairs());
}
void BM_Fcl_SphereBox(benchmark::State& s) {
  run_fcl(s, sphere_box_pairs());
}
void BM_Ours_CapsuleCapsule(benchmark::State& s) {
  run_ours(s, capsule_capsule_pairs());
}
void BM_Fcl_CapsuleCapsule(benchmark::State& s) {
  run_fcl(s, capsule_capsule_pairs());
}

constexpr int kRepetitions = 9;
#define VIGIL_BENCH(fn)              \
  BENCHMARK(fn)                      \
      ->Unit(benchmark::kNanosecond) \
      ->MinTime(0.1)                 \
      ->Repetitions(kRepetitions)    \
      ->ReportAggregatesOnly(true)
VIGIL_BENCH(BM_Ours_CapsuleHull40);
VIGIL_BENCH(BM_Fcl_CapsuleHull40);
VIGIL_BENCH(BM_Ours_SphereBox);
VIGIL_BENCH(BM_Fcl_SphereBox);
VIGIL_BENCH(BM_Ours_CapsuleCapsule);
VIGIL_BENCH(BM_Fcl_CapsuleCapsule);

}  // namespace

int main(int argc, char** argv) {
  vigil::test::MedianCollector reporter;
  if (!vigil::test::run_benchmarks(argc, argv, {}, reporter)) return 1;
  // Both clocks: real time suffers most when other jobs share the cores.
  std::printf("\nMedian per call over %d repetitions, same pairs, same run (real / CPU time):\n",
              kRepetitions);
  for (const char* name : {"CapsuleHull40", "SphereBox", "CapsuleCapsule"}) {
    const auto* o = reporter.find(std::string("BM_Ours_") + name);
    const auto* f = reporter.find(std::string("BM_Fcl_") + name);
    if (o == nullptr || f == nullptr) continue;
    std::printf(
        "  %-14s ours %6.0f / %6.0f ns, %.1f allocs/call | fcl::distance %6.0f / %6.0f ns, "
        "%.1f allocs/call | ratio %.2fx / %.2fx%s\n",
        name, o->real, o->cpu, o->counter("allocs_per_call"), f->real, f->cpu,
        f->counter("allocs_per_call"), f->real / o->real, f->cpu / o->cpu,
        std::string(name) == "CapsuleHull40" ? " (target >= 1.5x, 0 allocs)" : "");
  }
  return 0;
}
