// Benchmark: A.d per PMD frame of the demo workcell (pmd1 and pmd2, 20 frames each over the run,
// every detected object), ours (the object's minimum range over its pixels, then the cone built
// from its silhouette) against the reference the paper uses: qhull (Quickhull, default options)
// of all the object's lifted points (A.c's two points per pixel, computed beforehand: A.c runs on
// both paths). Prints per-frame medians (wall and CPU time), the ratio qhull / ours, the hull
// sizes and heap allocations per frame (counted at malloc: qhull's C allocations and operator new
// alike).
#define VIGIL_DEFINE_MALLOC_COUNTER  // the only definition in this executable
#include "tests/support/malloc_counter.hpp"

#include <benchmark/benchmark.h>
#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/lift.hpp"
#include "shared/pipeline/object_summary.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"
#include "tests/support/bench_medians.hpp"

namespace {

namespace pl = vigil::pipeline;
namespace sim = vigil::sim;
namespace geo = vigil::geo;

constexpr int kMaxCorners = 64;
using Cone =
    geo::FixedPolytope<pl::cone_vertex_capacity(kMaxCorners), pl::cone_plane_capacity(kMaxCorners)>;

struct Object {
  std::vector<geo::Pixel> silhouette;
  std::vector<vigil::wire::PixelSample> pixels;
  std::vector<coordT> lifted;  // x y z per point, 2 points per pixel
};
struct Frame {
  std::size_t camera = 0;
  std::vector<Object> objects;
};

// The demo's PMD frames, segmented and labelled once.
struct Data {
  std::unique_ptr<sim::World> world;
  std::vector<std::unique_ptr<pl::ConeHullBuilder>> builders;  // per camera index
  std::vector<Frame> frames;
  long pixels = 0;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    out.world = std::make_unique<sim::World>(sim::load_scenario(pl::test::demo_scenario()));
    sim::World& world = *out.world;
    const sim::Scenario& sc = world.scenario();
    for (std::size_t ci = 0; ci < world.cameras().size(); ++ci) {
      out.builders.emplace_back();
      if (world.cameras()[ci].type != vigil::cam::SensorType::kPmd) continue;
      const vigil::cam::CameraModel& model = world.cameras()[ci];
      out.builders.back() =
          std::make_unique<pl::ConeHullBuilder>(model, sc.monitored_volume, kMaxCorners);
      pl::test::SimCamera cam(world, ci);
      pl::DepthSegmenter seg(pl::test::learn_depth(cam, sc.seed), pl::DepthSegmentParams{});
      const int w = cam.width(), h = cam.height();
      pl::Labeller lab({w, h, 32, w * h, kMaxCorners});
      const pl::RayTable rays(model, sc.monitored_volume);
      std::vector<std::uint8_t> classes(static_cast<std::size_t>(w) * h);
      const pl::ImageView<std::uint8_t> view(w, h, classes);
      for (int k = 0; k < 200; k += 10) {
        const double t = k / cam.fps();
        world.set_time(t);
        cam.render(world.scene(), sc.seed, static_cast<std::uint64_t>(k), t);
        seg.segment(cam.depth_frame(), view);
        Frame f;
        f.camera = ci;
        const pl::ImageView<const float> range(w, h, cam.range());
        for (const pl::Component& c : lab.label(view).components) {
          Object o;
          o.silhouette.assign(c.silhouette.begin(), c.silhouette.end());
          o.pixels.resize(c.pixel_count);
          const pl::ObjectSummary sum = pl::summarize(c, range);
          o.pixels.resize(pl::object_pixel_samples(c, sum, range, o.pixels).count);
          std::vector<vigil::wire::Point3f> pts(2 * o.pixels.size());
          pl::lift_surface(rays, o.pixels, pts);
          for (const vigil::wire::Point3f& p : pts)
            o.lifted.insert(o.lifted.end(), {p.x, p.y, p.z});
          out.pixels += static_cast<long>(o.pixels.size());
          f.objects.push_back(std::move(o));
        }
        out.frames.push_back(std::move(f));
      }
    }
    return out;
  }();
  return d;
}

void bench_vigil(benchmark::State& state) {
  const Data& d = data();
  Cone cone;
  std::size_t i = 0;
  long long allocs = 0;
  double vertices = 0, hulls = 0;
  for (auto _ : state) {
    const Frame& f = d.frames[i++ % d.frames.size()];
    pl::ConeHullBuilder& b = *d.builders[f.camera];
    const long long m0 = vigil::test::malloc_count().load();
    for (const Object& o : f.objects) {
      float min_range = std::numeric_limits<float>::infinity();
      for (const vigil::wire::PixelSample& p : o.pixels)
        min_range = std::min(min_range, p.range);
      const pl::ConeResult r = b.build(o.silhouette, pl::cone_start_range(min_range, 0.05), cone);
      benchmark::DoNotOptimize(r);
      vertices += static_cast<double>(cone.vertices().size());
      hulls += 1;
    }
    allocs += vigil::test::malloc_count().load() - m0;
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs) / static_cast<double>(state.iterations());
  state.counters["vertices_per_hull"] = vertices / std::max(hulls, 1.0);
}

void bench_qhull(benchmark::State& state) {
  const Data& d = data();
  std::FILE* devnull = std::fopen("/dev/null", "w");  // flat sets (a row of pixels) fail loudly
  std::size_t i = 0;
  long long allocs = 0;
  double vertices = 0, hulls = 0, failures = 0;
  char flags[] = "qhull";
  for (auto _ : state) {
    const Frame& f = d.frames[i++ % d.frames.size()];
    const long long m0 = vigil::test::malloc_count().load();
    for (const Object& o : f.objects) {
      qhT qh_qh;
      qhT* qh = &qh_qh;
      qh_zero(qh, devnull);
      std::vector<coordT>& pts = const_cast<std::vector<coordT>&>(o.lifted);  // qhull: not const
      const int rc = qh_new_qhull(qh, 3, static_cast<int>(pts.size() / 3), pts.data(), False, flags,
                                  nullptr, devnull);
      if (rc == 0) {
        vertices += qh->num_vertices;
        hulls += 1;
      } else {
        failures += 1;
      }
      benchmark::DoNotOptimize(rc);
      qh_freeqhull(qh, !qh_ALL);
      int curlong = 0, totlong = 0;
      qh_memfreeshort(qh, &curlong, &totlong);
    }
    allocs += vigil::test::malloc_count().load() - m0;
  }
  std::fclose(devnull);
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs) / static_cast<double>(state.iterations());
  state.counters["vertices_per_hull"] = vertices / std::max(hulls, 1.0);
  state.counters["failed_per_frame"] = failures / static_cast<double>(state.iterations());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("cone_hull_pmd_frame/vigil", bench_vigil)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("cone_hull_pmd_frame/qhull", bench_qhull)
      ->Unit(benchmark::kMicrosecond);
  const Data& d = data();  // render before timing
  std::size_t objects = 0;
  for (const Frame& f : d.frames)
    objects += f.objects.size();
  vigil::test::MedianCollector collector;
  if (!vigil::test::run_benchmarks(
          argc, argv,
          {"--benchmark_repetitions=11", "--benchmark_report_aggregates_only=true",
           "--benchmark_min_time=0.2"},
          collector))
    return 1;

  const auto* o = collector.find("cone_hull_pmd_frame/vigil");
  const auto* q = collector.find("cone_hull_pmd_frame/qhull");
  if (o == nullptr || q == nullptr) return 0;
  std::printf(
      "A.d per PMD frame (%zu frames, %.1f objects and %.0f pixels per frame): vigil %.1f us "
      "(CPU %.1f), qhull of the lifted points %.1f us (CPU %.1f), ratio %.1fx (CPU %.1fx); "
      "vertices per hull: vigil %.1f, qhull %.1f (%.2f qhull failures per frame: flat point "
      "sets); allocations per frame: vigil %.0f, qhull %.0f\n",
      d.frames.size(), static_cast<double>(objects) / static_cast<double>(d.frames.size()),
      static_cast<double>(d.pixels) / static_cast<double>(d.frames.size()), o->real, o->cpu,
      q->real, q->cpu, q->real / o->real, q->cpu / o->cpu, o->counter("vertices_per_hull"),
      q->counter("vertices_per_hull"), q->counter("failed_per_frame"),
      o->counter("allocs_per_frame"), q->counter("allocs_per_frame"));
  return o->counter("allocs_per_frame") == 0.0 ? 0 : 1;
}
